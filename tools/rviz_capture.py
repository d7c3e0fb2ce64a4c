#!/usr/bin/env python3
"""`make rviz-capture`: real rviz with the project's config under Xvfb, saved as PNG.

Starts a private roscore, the simulator, navigation and perception on a world,
optionally drives the robot a little so the particle cloud and markers have
something to show, opens rviz with config/rviz/erazem.rviz on a virtual screen
and captures the screen with ImageMagick's `import`.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "bench"), str(ROOT / "tests")]

from launcher import RosMaster  # noqa: E402  (bench/launcher.py: a private roscore and roslaunch)

from support import wait_until  # noqa: E402

SCREEN = "1280x800x24"


def free_display() -> int:
    """The first X display number with no lock file."""
    for number in range(99, 140):
        if not Path(f"/tmp/.X{number}-lock").exists():
            return number
    raise RuntimeError("no free X display between :99 and :139")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--world", default="default")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "rviz.png")
    parser.add_argument("--settle", type=float, default=25.0, help="wall seconds to let rviz draw")
    args = parser.parse_args()

    from erazem_world import load_world

    world = load_world(args.world)
    master = RosMaster(sim_time=True).start()
    display = free_display()
    xvfb = master.run_node(["Xvfb", f":{display}", "-screen", "0", SCREEN, "-nolisten", "tcp"], "xvfb")
    try:
        master.roslaunch("launch/sim.launch", world=str(world.path), real_time_factor=1.0)
        master.roslaunch(
            "launch/navigation.launch",
            initial_x=world.robot.x,
            initial_y=world.robot.y,
            initial_yaw=world.robot.yaw,
        )
        if (ROOT / "launch" / "perception.launch").exists():
            master.roslaunch("launch/perception.launch", world=str(world.path))
        env = dict(master.env, DISPLAY=f":{display}", LIBGL_ALWAYS_SOFTWARE="1")
        rviz = subprocess.Popen(
            ["rviz", "-d", str(ROOT / "config" / "rviz" / "erazem.rviz")],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        if not wait_until(lambda: rviz.poll() is None, 5.0):
            print("rviz-capture: rviz exited at start", file=sys.stderr)
            return 1
        print(f"[rviz-capture] rviz on :{display}, letting it draw for {args.settle:.0f} s", flush=True)
        time.sleep(args.settle)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(
            ["import", "-display", f":{display}", "-window", "root", str(args.out)], check=True, env=env
        )
        print(f"[rviz-capture] wrote {args.out}")
        os.killpg(rviz.pid, 9)
        return 0
    finally:
        master.stop()
        xvfb.stop()


if __name__ == "__main__":
    sys.exit(main())
