"""The face detector node's parameters (config/face_detector.yaml documents each), read by
erazem_ros.params.load_config, and the library settings they make."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import yaml

from erazem_geometry.views import ViewGateConfig
from erazem_ros.params import load_config
from erazem_world.gallery import face_gallery
from erazem_world.world import World
from face_detector.detection import HaarFaceDetector, HaarParams
from face_detector.embed_server import choose_recogniser, make_embedder
from face_detector.embedding import DEFAULT_MODEL_PATH
from face_detector.pipeline import FacePipeline, PipelineParams
from face_detector.recognition import RecogniserSettings, load_or_train
from face_detector.throttle import EmbeddingQueue, FaceTracks, RemoteEmbedder

DEFAULT_CONFIG_PATH = Path(__file__).resolve().parents[2] / "config" / "face_detector.yaml"


@dataclass(frozen=True)
class FaceDetectorConfig:
    """Everything in the node's ~ namespace; the fields without a default come from the YAML."""

    world: str
    rgb_topic: str
    depth_topic: str
    camera_info_topic: str
    map_topic: str
    output_topic: str
    target_frame: str
    tf_timeout: float
    sync: Literal["exact", "approximate"]
    sync_queue_size: int
    sync_slop: float
    haar_scale_factor: float
    haar_min_neighbours: int
    haar_min_size: int
    haar_max_size: int
    haar_downscale: float
    haar_min_image_width: int
    haar_equalise: bool
    depth_centre_fraction: float
    min_valid_depth_fraction: float
    max_distance: float
    min_height: float
    max_height: float
    approach_distance: float
    wall_search_radius: float
    wall_patch_radius: float
    image_padding: float
    recogniser: str
    model_path: str
    svm_cache_dir: str
    torch_threads: int
    embed_period: float
    track_radius: float
    track_timeout: float
    view_gate: dict = field(default_factory=dict)

    def haar(self) -> HaarParams:
        return HaarParams(
            scale_factor=self.haar_scale_factor,
            min_neighbours=self.haar_min_neighbours,
            min_size_px=self.haar_min_size,
            max_size_px=self.haar_max_size,
            downscale=self.haar_downscale,
            min_image_width=self.haar_min_image_width,
            equalise=self.haar_equalise,
        )

    def pipeline(self) -> PipelineParams:
        return PipelineParams(
            depth_centre_fraction=self.depth_centre_fraction,
            min_valid_depth_fraction=self.min_valid_depth_fraction,
            max_distance_m=self.max_distance,
            min_height_m=self.min_height,
            max_height_m=self.max_height,
            approach_distance_m=self.approach_distance,
            wall_search_radius_m=self.wall_search_radius,
            wall_patch_radius_m=self.wall_patch_radius,
            image_padding=self.image_padding,
        )

    def model(self) -> Path:
        """The CNN weights: ~model_path, or the package's own when it is empty."""
        return Path(self.model_path or DEFAULT_MODEL_PATH)

    def cache_dir(self) -> Path | None:
        """Where the recogniser's cache lives; None: the default (face_detector.recognition)."""
        return Path(self.svm_cache_dir) if self.svm_cache_dir else None

    def tracks(self) -> FaceTracks:
        return FaceTracks(self.track_radius, self.embed_period, self.track_timeout)

    def view_gate_config(self) -> ViewGateConfig:
        return ViewGateConfig(**self.view_gate)


def recogniser_line(
    kind: str, world: str, people: int, cached: bool, seconds: float, threshold: float
) -> str:
    """The start-up log line about the recogniser."""
    return (
        f"face_detector: {kind} recogniser (the gallery views of world {world!r}, nearest view names a face; "
        f"{people} people) {'loaded from cache' if cached else 'trained'} in {seconds:.1f} s; "
        f"unknown threshold {threshold:.3f}"
    )


@dataclass
class Recognition:
    """The pipeline and recogniser a world's faces need. `remote` is the embedding worker process
    and `queue` takes the faces to it (both None with the `cnn` recogniser, which classifies
    every crop in the pipeline itself)."""

    pipeline: FacePipeline
    recogniser: object
    remote: RemoteEmbedder | None
    log_line: str
    queue: EmbeddingQueue | None = None


@dataclass
class WorldRecogniser:
    """A world's recogniser, the embedder it was built with, and the start-up line saying how."""

    kind: str
    embedder: object
    recogniser: object
    log_line: str


def world_recogniser(config: FaceDetectorConfig, world: World) -> WorldRecogniser:
    """Load the world's recogniser from its cache, or train (and cache) it from the gallery."""
    kind = choose_recogniser(config.recogniser, world.people)
    embedder = make_embedder(kind, str(config.model()), config.torch_threads)
    started = time.monotonic()
    gallery = face_gallery(world, size_px=RecogniserSettings().picture_px)
    recogniser, cached = load_or_train(gallery, embedder, config.cache_dir())
    seconds = time.monotonic() - started
    line = recogniser_line(kind, world.name, len(recogniser.labels), cached, seconds, recogniser.threshold)
    return WorldRecogniser(kind, embedder, recogniser, line)


def prepare_recogniser(world: World, config_path: Path = DEFAULT_CONFIG_PATH) -> str:
    """Build and cache the recogniser the node will load for `world` (with the node's own
    config/face_detector.yaml), so a launcher can train before the simulator's clock starts and a
    mission's time is not spent waiting for it; the start-up line, as the node would log it."""
    params = {**yaml.safe_load(Path(config_path).read_text()), "world": str(world.path)}
    return world_recogniser(load_config(FaceDetectorConfig, params), world).log_line


def recognition(config: FaceDetectorConfig, world: World) -> Recognition:
    """Load the world's recogniser from its cache or train it, and build the pipeline around it."""
    found = world_recogniser(config, world)
    kind, embedder, recogniser, line = found.kind, found.embedder, found.recogniser, found.log_line
    detector, params = HaarFaceDetector(config.haar()), config.pipeline()
    if kind == "cnn":
        return Recognition(FacePipeline(detector, params, embedder, recogniser), recogniser, None, line)
    remote = RemoteEmbedder(kind, str(config.model()), embedder.input_px, embedder.digest)
    pipeline = FacePipeline(detector, params, None, None, remote.input_px, recogniser.crop_scales)
    queue = EmbeddingQueue(config.tracks(), remote.embed, recogniser.classify, len(pipeline.crop_scales))
    return Recognition(pipeline, recogniser, remote, line, queue)
