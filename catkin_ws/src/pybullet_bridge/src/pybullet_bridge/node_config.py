"""The simulator node's parameters (config/bridge.yaml and launch/sim.launch document each),
read by erazem_ros.params.load_config, and what the node derives from them."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal

from pybullet_bridge import runtime
from pybullet_bridge.faults import FaultConfig
from pybullet_bridge.ros_messages import diagonal_covariance
from pybullet_bridge.simulator import SimConfig, Simulator


@dataclass(frozen=True)
class BridgeConfig:
    """Everything in the bridge's ~ namespace; the fields without a default come from bridge.yaml."""

    sim: dict
    seed: int
    render_processes: int
    clock_rate_hz: float
    state_rate_hz: float
    ground_truth_rate_hz: float
    camera_latency_s: float
    cloud_stride: int
    depth_stamp_offset: float
    answer_delay_s: float
    odom_pose_covariance: tuple[float, ...]
    odom_twist_covariance: tuple[float, ...]
    depth_noise_scale: float
    frame_drop_probability: float
    odometry_drift_scale: float
    world: str = "default"
    noise: bool = True
    gui: bool = False
    real_time_factor: float = 0.0
    start_pose: str | dict | None = ""  # '' (the world's start), 'x y [yaw]' or {x:, y:, yaw:}
    # speech: "text" puts answers on /speech/heard; "audio" only in the `answered` event, which
    # the people_voice node (this package) speaks onto /speech/audio
    speech: Literal["text", "audio"] = "text"
    mumble_probability: float | None = None
    camera_width: int | None = None  # launch overrides of ~sim/kinect
    camera_height: int | None = None
    camera_rate: float | None = None

    def faults(self) -> FaultConfig:
        return FaultConfig(**{f.name: getattr(self, f.name) for f in fields(FaultConfig)})

    def sim_params(self) -> dict:
        """`~sim` with the launch file's camera and mumble overrides."""
        camera = {"width": self.camera_width, "height": self.camera_height, "rate_hz": self.camera_rate}
        camera = {key: value for key, value in camera.items() if value is not None}
        return runtime.sim_params_with_overrides(self.sim, camera, self.mumble_probability)

    def odometry_covariances(self) -> tuple[list[float], list[float]]:
        """The 6 x 6 (pose, twist) covariances /odom carries, from their diagonals."""
        return diagonal_covariance(list(self.odom_pose_covariance)), diagonal_covariance(
            list(self.odom_twist_covariance)
        )

    def effective_depth_offset(self) -> float:
        """The depth image's stamp offset: only a noisy simulation has one."""
        return self.depth_stamp_offset if self.noise else 0.0

    def simulator(self, world, config: SimConfig) -> Simulator:
        """The simulator of `world` these parameters ask for, with the sim config `config`."""
        return Simulator(
            world,
            config,
            noise=self.noise,
            seed=self.seed,
            start=runtime.parse_start_pose(self.start_pose),
            gui=self.gui,
            render_processes=self.render_processes,
        )

    def schedules(self, camera_rate_hz: float) -> tuple[runtime.Schedule, ...]:
        """The loop's output schedules: clock, robot state, ground truth, camera."""
        rates = (self.clock_rate_hz, self.state_rate_hz, self.ground_truth_rate_hz, camera_rate_hz)
        return tuple(runtime.Schedule(rate) for rate in rates)


def start_line(sim: Simulator, noise: bool) -> str:
    """The log line the node starts with: world, renderer, noise and camera."""
    kinect = sim.config.kinect
    return (
        f"world {sim.world.name} ({sim.world.path}), renderer {sim.renderer}, noise {noise}, "
        f"{kinect.width}x{kinect.height} at {kinect.rate_hz:.1f} Hz"
    )
