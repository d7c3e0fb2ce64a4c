#!/usr/bin/env python3
"""Simulator benchmark: real-time factor with every sensor subscribed, render time
per frame and publish latency, at 640 x 480 and 320 x 240 (Kinect at 10 Hz).

Real-time factor: sim seconds per wall second of the running bridge (sim.launch,
real_time_factor 0 = as fast as it can) while this process subscribes to RGB,
depth, both camera_infos, the point cloud and /scan; and sim seconds per CPU
second of the bridge process, which is what it reaches on a core of its own
(the machine is shared, so the wall figure depends on everyone else's load).
Render time: the PyBullet render plus depth/lighting post-processing of one
frame, in-process, wall and CPU. Publish latency: wall time from receiving
/clock at a frame's sim time to receiving that frame's RGB image (render,
conversion and transport). Writes bench/results/sim.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from launcher import RosMaster  # noqa: E402

from support import wait_until  # noqa: E402

WORLD = "default"
RESOLUTIONS = ((640, 480), (320, 240))


def render_times(width: int, height: int, frames: int) -> dict:
    """Mean and median wall time of Simulator.render (ms), robot turning in place."""
    from erazem_world.loader import load_world
    from pybullet_bridge.simulator import SimConfig, Simulator

    values = yaml.safe_load((ROOT / "catkin_ws/src/pybullet_bridge/config/bridge.yaml").read_text())["sim"]
    values["kinect"] = {**values["kinect"], "width": width, "height": height}
    sim = Simulator(load_world(WORLD), SimConfig.from_dict(values), noise=True, seed=1)
    try:
        sim.render()
        times, cpu_times = [], []
        for _ in range(frames):
            sim.command_velocity(0.0, 1.0)
            for _ in range(12):
                sim.step()
            start, cpu_start = time.perf_counter(), time.process_time()
            sim.render()
            times.append(1000.0 * (time.perf_counter() - start))
            cpu_times.append(1000.0 * (time.process_time() - cpu_start))
    finally:
        sim.close()
    return {
        "mean_ms": statistics.mean(times),
        "median_ms": statistics.median(times),
        "cpu_median_ms": statistics.median(cpu_times),
        "frames": frames,
    }


def process_cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bridge_pid(master_uri: str) -> int:
    """The pybullet_bridge node's process id, asked through its own XML-RPC API."""
    import xmlrpc.client

    code, _, uri = xmlrpc.client.ServerProxy(master_uri).lookupNode("/bench", "/pybullet_bridge")
    if code != 1:
        raise RuntimeError("pybullet_bridge is not registered with the master")
    return int(xmlrpc.client.ServerProxy(uri).getPid("/bench")[2])


def ros_run(width: int, height: int, wall_s: float) -> dict:
    """Real-time factor, sensor rates (sim time) and latency of a running sim.launch."""
    master = RosMaster().start()
    os.environ.update(ROS_MASTER_URI=master.uri, ROS_IP="127.0.0.1")
    try:
        launch = master.roslaunch("launch/sim.launch", world=WORLD, camera_width=width, camera_height=height)
        import rospy
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import CameraInfo, Image, LaserScan, PointCloud2

        rospy.init_node("bench_sim", anonymous=True, disable_signals=True)
        clock_wall: dict[float, float] = {}
        received: dict[str, list] = {}
        latencies: list[float] = []

        def on_clock(msg):
            clock_wall[round(msg.clock.to_sec(), 4)] = time.monotonic()

        def on_image(msg):
            stamp = round(msg.header.stamp.to_sec(), 4)
            if stamp in clock_wall:
                latencies.append(1000.0 * (time.monotonic() - clock_wall[stamp]))

        def keep(topic):
            received[topic] = []
            return lambda msg: received[topic].append(msg.header.stamp.to_sec())

        subs = [rospy.Subscriber("/clock", Clock, on_clock, queue_size=1000)]
        subs.append(rospy.Subscriber("/camera/rgb/image_raw", Image, on_image, queue_size=5, buff_size=2**25))
        for topic, kind in (
            ("/camera/rgb/image_raw", Image),
            ("/camera/depth/image_raw", Image),
            ("/camera/rgb/camera_info", CameraInfo),
            ("/camera/depth/camera_info", CameraInfo),
            ("/camera/depth/points", PointCloud2),
            ("/scan", LaserScan),
        ):
            subs.append(rospy.Subscriber(topic, kind, keep(topic), queue_size=5, buff_size=2**26))
        if not wait_until(lambda: rospy.get_time() > 2.0, 120.0):
            raise RuntimeError(f"the bridge did not start:\n{launch.log_tail()}")
        for stamps in received.values():
            stamps.clear()
        latencies.clear()
        pid = bridge_pid(master.uri)
        sim0, wall0, cpu0 = rospy.get_time(), time.monotonic(), process_cpu_seconds(pid)
        time.sleep(wall_s)
        sim1, wall1, cpu1 = rospy.get_time(), time.monotonic(), process_cpu_seconds(pid)
        rates = {
            topic: (len(stamps) - 1) / (stamps[-1] - stamps[0]) if len(stamps) > 1 else 0.0
            for topic, stamps in received.items()
        }
        for sub in subs:
            sub.unregister()
        rospy.signal_shutdown("bench done")
        return {
            "real_time_factor": (sim1 - sim0) / (wall1 - wall0),
            "real_time_factor_per_cpu_second": (sim1 - sim0) / (cpu1 - cpu0),
            "sim_seconds": sim1 - sim0,
            "rates_hz_sim_time": rates,
            "latency_ms_median": statistics.median(latencies) if latencies else None,
            "latency_ms_p90": sorted(latencies)[int(0.9 * (len(latencies) - 1))] if latencies else None,
        }
    finally:
        master.stop()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--wall-seconds", type=float, default=20.0)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--ros-only", default=None, help="internal: WIDTHxHEIGHT, print one ROS run as JSON")
    args = parser.parse_args()
    if args.ros_only:
        width, height = (int(v) for v in args.ros_only.split("x"))
        print(json.dumps(ros_run(width, height, args.wall_seconds)))
        return 0
    results = {}
    for width, height in RESOLUTIONS:
        key = f"{width}x{height}"
        results[key] = {
            "render": render_times(width, height, args.frames),
            **_ros_in_subprocess(key, args.wall_seconds),
        }
    print(f"load average (1 min) {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    header = (
        "resolution",
        "RTF wall",
        "RTF/CPU s",
        "render ms",
        "render CPU ms",
        "latency ms",
        "rgb Hz",
        "points Hz",
    )
    print(" ".join(f"{h:>13}" for h in header))
    for key, r in results.items():
        rates = r["rates_hz_sim_time"]
        row = (
            key,
            f"{r['real_time_factor']:.2f}",
            f"{r['real_time_factor_per_cpu_second']:.2f}",
            f"{r['render']['median_ms']:.1f}",
            f"{r['render']['cpu_median_ms']:.1f}",
            f"{r['latency_ms_median'] or float('nan'):.1f}",
            f"{rates['/camera/rgb/image_raw']:.2f}",
            f"{rates['/camera/depth/points']:.2f}",
        )
        print(" ".join(f"{v:>13}" for v in row))
    out = ROOT / "bench/results/sim.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    report = {
        "world": WORLD,
        "kinect_rate_hz": 10.0,
        "machine": {
            "cpus": os.cpu_count(),
            "load_average_1min": os.getloadavg()[0],
            "python": platform.python_version(),
        },
        "results": results,
    }
    out.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {out.relative_to(ROOT)}")
    return 0


def _ros_in_subprocess(resolution: str, wall_s: float) -> dict:
    """rospy allows one node per process: each resolution's ROS run gets its own."""
    argv = [sys.executable, __file__, "--ros-only", resolution, "--wall-seconds", str(wall_s)]
    out = subprocess.run(argv, check=True, cwd=ROOT, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


if __name__ == "__main__":
    sys.exit(main())
