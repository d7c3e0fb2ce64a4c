"""Monte Carlo localisation core (amcl-like), vectorised over particles.

Particles are an N x 3 array (x, y, yaw in the map frame) with normalised
weights. The filter knows nothing of ROS or of the sensor: `predict` applies the
odometry motion model (Probabilistic Robotics, sample_motion_model_odometry,
with amcl's alpha1-4 meaning), `weigh` takes per-particle log-likelihoods from a
sensor model, `resample` draws a new set with low-variance resampling, its size
chosen by KLD sampling (Fox 2003) between min and max particles. Augmented MCL
(w_slow / w_fast) injects uniformly drawn particles when the measurement
likelihood drops, which lets a badly initialised filter recover.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.stats import norm

from erazem_geometry.transforms import normalize_angle


@dataclass(frozen=True)
class FilterConfig:
    """Filter parameters (config/localiser.yaml documents each)."""

    min_particles: int = 500
    max_particles: int = 3000
    initial_particles: int = 20000
    kld_err: float = 0.05
    kld_z: float = 0.99
    bin_size_xy: float = 0.5
    bin_size_yaw: float = math.radians(10.0)
    alpha1: float = 0.01
    alpha2: float = 0.005
    alpha3: float = 0.005
    alpha4: float = 0.005
    recovery_alpha_slow: float = 0.0
    recovery_alpha_fast: float = 0.0

    def __post_init__(self) -> None:
        if not 1 <= self.min_particles <= self.max_particles:
            raise ValueError(
                f"need 1 <= min_particles <= max_particles, got {self.min_particles}, {self.max_particles}"
            )
        if not 0.0 < self.kld_err < 1.0 or not 0.5 < self.kld_z < 1.0:
            raise ValueError(
                f"kld_err must lie in (0, 1) and kld_z in (0.5, 1): {self.kld_err}, {self.kld_z}"
            )
        if min(self.alpha1, self.alpha2, self.alpha3, self.alpha4) < 0.0:
            raise ValueError("odometry alphas must be non-negative")


def kld_sample_limit(bins: np.ndarray, err: float, z_quantile: float) -> np.ndarray:
    """Particles needed so that the KL divergence stays below `err` for `bins` occupied bins.

    Wilson-Hilferty approximation of the chi-square quantile, as in Fox (2003).
    """
    k = np.maximum(np.asarray(bins, dtype=float) - 1.0, 1.0)
    a = 2.0 / (9.0 * k)
    return np.ceil(k / (2.0 * err) * (1.0 - a + np.sqrt(a) * z_quantile) ** 3)


def sample_motion_model_odometry(
    particles: np.ndarray,
    odom_from: tuple[float, float, float],
    odom_to: tuple[float, float, float],
    alphas: tuple[float, float, float, float],
    rng: np.random.Generator,
) -> np.ndarray:
    """Move every particle by the odometry increment odom_from -> odom_to, with noise.

    The increment is decomposed into rotate (rot1), translate, rotate (rot2);
    noise on each grows with the rotation and translation (alpha1: rotation from
    rotation, alpha2: rotation from translation, alpha3: translation from
    translation, alpha4: translation from rotation). Driving backwards is not
    mistaken for a half turn (amcl's trick of taking the smaller rot1).
    """
    a1, a2, a3, a4 = alphas
    dx, dy = odom_to[0] - odom_from[0], odom_to[1] - odom_from[1]
    trans = math.hypot(dx, dy)
    rot1 = 0.0 if trans < 0.01 else float(normalize_angle(math.atan2(dy, dx) - odom_from[2]))
    rot2 = float(normalize_angle(odom_to[2] - odom_from[2] - rot1))
    rot1_noise = min(abs(rot1), abs(float(normalize_angle(rot1 - math.pi))))
    rot2_noise = min(abs(rot2), abs(float(normalize_angle(rot2 - math.pi))))
    n = len(particles)
    sd_rot1 = math.sqrt(a1 * rot1_noise**2 + a2 * trans**2)
    sd_trans = math.sqrt(a3 * trans**2 + a4 * (rot1_noise**2 + rot2_noise**2))
    sd_rot2 = math.sqrt(a1 * rot2_noise**2 + a2 * trans**2)
    noise = rng.standard_normal((n, 3))
    hat_rot1 = rot1 - sd_rot1 * noise[:, 0]
    hat_trans = trans - sd_trans * noise[:, 1]
    hat_rot2 = rot2 - sd_rot2 * noise[:, 2]
    out = particles.copy()
    heading = particles[:, 2] + hat_rot1
    out[:, 0] += hat_trans * np.cos(heading)
    out[:, 1] += hat_trans * np.sin(heading)
    out[:, 2] = normalize_angle(particles[:, 2] + hat_rot1 + hat_rot2)
    return out


def low_variance_resample(weights: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of `count` particles drawn with one random offset (systematic resampling)."""
    cumulative = np.cumsum(weights)
    cumulative[-1] = 1.0
    positions = (rng.random() + np.arange(count)) / count
    return np.minimum(np.searchsorted(cumulative, positions, side="right"), len(weights) - 1)


class ParticleFilter:
    """A particle set with weights; see the module docstring for the steps."""

    def __init__(
        self,
        config: FilterConfig,
        rng: np.random.Generator | None = None,
        uniform_sampler: Callable[[int], np.ndarray] | None = None,
    ):
        self.config = config
        self.rng = rng if rng is not None else np.random.default_rng()
        self.uniform_sampler = uniform_sampler
        self.particles = np.zeros((0, 3))
        self.weights = np.zeros(0)
        self.w_slow = 0.0
        self.w_fast = 0.0
        self._z_quantile = float(norm.ppf(config.kld_z))

    @property
    def initialised(self) -> bool:
        return len(self.particles) > 0

    def initialise_gaussian(self, x: float, y: float, yaw: float, covariance: np.ndarray) -> None:
        """initial_particles drawn around (x, y, yaw) with the 3 x 3 covariance (x, y, yaw).

        More than max_particles: a wide initial cloud is sparse near the truth, and the
        first resampling (KLD, back to at most max_particles) keeps only what fits.
        """
        covariance = np.asarray(covariance, dtype=float)
        if covariance.shape != (3, 3) or not np.all(np.isfinite(covariance)):
            raise ValueError(f"initial covariance must be a finite 3 x 3 matrix, got {covariance!r}")
        n = max(self.config.initial_particles, self.config.max_particles)
        samples = self.rng.multivariate_normal([x, y, yaw], covariance, size=n, check_valid="ignore")
        samples[:, 2] = normalize_angle(samples[:, 2])
        self.particles = samples
        self.weights = np.full(n, 1.0 / n)
        self.w_slow = self.w_fast = 0.0

    def predict(self, odom_from: tuple[float, float, float], odom_to: tuple[float, float, float]) -> None:
        """Apply the motion model for the odometry increment."""
        cfg = self.config
        alphas = (cfg.alpha1, cfg.alpha2, cfg.alpha3, cfg.alpha4)
        self.particles = sample_motion_model_odometry(self.particles, odom_from, odom_to, alphas, self.rng)

    def weigh(self, log_likelihood: np.ndarray, mean_beam_likelihood: np.ndarray | None = None) -> None:
        """Multiply the weights by exp(log_likelihood) (normalised in log space, so no underflow).

        `mean_beam_likelihood` (per particle, a scale-free measure such as the
        geometric mean of the beam likelihoods) drives the w_slow / w_fast
        averages of augmented MCL.
        """
        log_likelihood = np.asarray(log_likelihood, dtype=float)
        if log_likelihood.shape != self.weights.shape:
            raise ValueError(f"{log_likelihood.shape} log-likelihoods for {self.weights.shape} particles")
        log_w = np.log(np.maximum(self.weights, 1e-300)) + log_likelihood
        log_w -= log_w.max()
        w = np.exp(log_w)
        self.weights = w / w.sum()
        if mean_beam_likelihood is not None:
            w_avg = float(np.mean(mean_beam_likelihood))
            cfg = self.config
            self.w_slow = (
                w_avg if self.w_slow == 0.0 else self.w_slow + cfg.recovery_alpha_slow * (w_avg - self.w_slow)
            )
            self.w_fast = (
                w_avg if self.w_fast == 0.0 else self.w_fast + cfg.recovery_alpha_fast * (w_avg - self.w_fast)
            )

    def random_fraction(self) -> float:
        """Share of the next set drawn uniformly (augmented MCL), 0 when likelihood is steady."""
        if self.uniform_sampler is None or self.config.recovery_alpha_slow <= 0.0 or self.w_slow <= 0.0:
            return 0.0
        return max(0.0, 1.0 - self.w_fast / self.w_slow)

    def resample(self) -> None:
        """Low-variance resampling to a KLD-chosen size, with random injection when lost."""
        cfg = self.config
        candidates = self.particles[low_variance_resample(self.weights, cfg.max_particles, self.rng)]
        candidates = candidates[self.rng.permutation(len(candidates))]
        count = self._kld_count(candidates)
        new = candidates[:count]
        n_random = int(round(self.random_fraction() * count))
        if n_random > 0:
            new = new.copy()
            new[:n_random] = self.uniform_sampler(n_random)
            self.w_slow = self.w_fast = 0.0
        self.particles = new
        self.weights = np.full(count, 1.0 / count)

    def _kld_count(self, candidates: np.ndarray) -> int:
        """Smallest prefix length n with n >= KLD limit of the bins the first n particles occupy."""
        cfg = self.config
        keys = np.stack(
            [
                np.floor(candidates[:, 0] / cfg.bin_size_xy),
                np.floor(candidates[:, 1] / cfg.bin_size_xy),
                np.floor(candidates[:, 2] / cfg.bin_size_yaw),
            ],
            axis=1,
        ).astype(np.int64)
        _, first = np.unique(keys, axis=0, return_index=True)
        is_first = np.zeros(len(candidates), dtype=bool)
        is_first[first] = True
        bins_in_prefix = np.cumsum(is_first)
        prefix = np.arange(1, len(candidates) + 1)
        limit = kld_sample_limit(bins_in_prefix, cfg.kld_err, self._z_quantile)
        enough = np.nonzero((prefix >= limit) & (prefix >= cfg.min_particles))[0]
        return int(enough[0] + 1) if len(enough) else len(candidates)

    def estimate(self, cluster_radius: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
        """Weighted mean (x, y, yaw; circular mean for yaw) and its 3 x 3 covariance.

        Like amcl's best cluster: only particles within `cluster_radius` of the
        heaviest xy bin count, so stray (injected) particles do not drag the mean.
        """
        w, p = self.weights, self.particles
        if math.isfinite(cluster_radius):
            cells = np.floor(p[:, :2] / self.config.bin_size_xy).astype(np.int64)
            keys, inverse = np.unique(cells, axis=0, return_inverse=True)
            heaviest = keys[np.argmax(np.bincount(inverse.ravel(), weights=w))]
            centre = (heaviest + 0.5) * self.config.bin_size_xy
            near = np.hypot(p[:, 0] - centre[0], p[:, 1] - centre[1]) <= cluster_radius
            w, p = w[near] / w[near].sum(), p[near]
        mean_xy = w @ p[:, :2]
        yaw = math.atan2(float(w @ np.sin(p[:, 2])), float(w @ np.cos(p[:, 2])))
        deviations = np.column_stack([p[:, :2] - mean_xy, normalize_angle(p[:, 2] - yaw)])
        covariance = (deviations * w[:, None]).T @ deviations
        return np.array([mean_xy[0], mean_xy[1], yaw]), covariance

    def effective_sample_size(self) -> float:
        return float(1.0 / np.sum(self.weights**2))
