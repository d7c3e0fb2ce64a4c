"""Save the Kinect's RGB and depth side by side at a world's start pose (a PNG for the docs).

python3 -m pybullet_bridge.snapshot --world default --out docs/kinect_start_rgb_depth.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np
import yaml

from erazem_world.loader import load_world
from pybullet_bridge.simulator import SimConfig, Simulator

CONFIG_FILE = Path(__file__).resolve().parents[2] / "config" / "bridge.yaml"


def depth_colour(depth: np.ndarray, max_m: float) -> np.ndarray:
    """Depth as an RGB colour map (near = red, far = blue); no return (NaN) is black."""
    scaled = np.clip(np.nan_to_num(depth, nan=0.0) / max_m, 0.0, 1.0)
    colour = cv2.applyColorMap((255 * (1.0 - scaled)).astype(np.uint8), cv2.COLORMAP_JET)
    colour[~np.isfinite(depth)] = 0
    return cv2.cvtColor(colour, cv2.COLOR_BGR2RGB)


def snapshot(world_name: str, noise: bool, max_depth_m: float) -> np.ndarray:
    """RGB | depth image (RGB uint8) with captions, from the world's start pose."""
    values = yaml.safe_load(CONFIG_FILE.read_text())["sim"]
    sim = Simulator(load_world(world_name), SimConfig.from_dict(values), noise=noise, seed=1)
    try:
        frame = sim.render()
    finally:
        sim.close()
    panel = np.hstack([frame.rgb, depth_colour(frame.depth, max_depth_m)])
    caption = (
        f"rgb8 | depth 32FC1, 0-{max_depth_m:.0f} m (red near, blue far, black = NaN)  world {world_name}"
    )
    cv2.putText(panel, caption, (10, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(panel, caption, (10, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 1, cv2.LINE_AA)
    return panel


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--world", default="default")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--no-noise", action="store_true")
    parser.add_argument("--max-depth", type=float, default=5.0)
    args = parser.parse_args()
    image = snapshot(args.world, not args.no_noise, args.max_depth)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(args.out), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
