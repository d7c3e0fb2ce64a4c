#!/usr/bin/env python3
"""Whole-system benchmark: real-time factor and CPU per node while the robot drives.

Starts what `make run` starts for perceiving and driving (sim.launch with the
Kinect at 640 x 480, navigation.launch, perception.launch: all three detectors
and their robustifiers, movement.launch) on the default world, then drives a
fixed route (seeded goals through /move_base, the same goals every run); with
--mission it starts final_task.launch instead (the brain included) and runs the
whole match-maker mission to DONE or FAILED. It measures:

- the real-time factor: sim seconds per wall second over the drive, and how
  busy the whole machine was;
- CPU per node: utime + stime from /proc (the node's process and every process
  it started, e.g. the face detector's dlib worker), per second of sim time and
  as a share of the 2 cores, so the next bottleneck is visible;
- from the nodes' shutdown lines: the localiser's CPU per filter update, how
  long the simulator's loop waited for renders and for wall time, and the
  frames each detector received and processed.

Writes bench/results/system.json (system_mission.json with --mission) and
prints the per-node table.

    python3 bench/bench_system.py                         # 640 x 480, real time asked, 6 goals
    python3 bench/bench_system.py --camera 320x240 --real-time-factor 0 --goals 4
    python3 bench/bench_system.py --mission               # the mission, real time asked
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import sys
import time
import xmlrpc.client
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tests" / "integration"))

from launcher import RosMaster  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "system.json"
ROUTE_SEED = 2026  # the navigation test's seed: a fixed route of metre-plus drives
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")
DETECTOR_FRAMES_RE = re.compile(r"(\w+_detector): (\d+) of (\d+) frames processed")
BRIDGE_LOOP_RE = re.compile(r"loop waited (\d+)% for renders, (\d+)% for wall time")
LOCALISER_CPU_RE = re.compile(r"localiser: (\d+) updates, CPU ([\d.]+) ms mean, ([\d.]+) ms p95")


def process_cpu_s(pid: int) -> float:
    """utime + stime of one process, in seconds (0 when it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS  # fields 14 and 15 of proc(5)


def children_of() -> dict[int, list[int]]:
    """Parent pid -> child pids, for every process now running."""
    tree: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        tree.setdefault(ppid, []).append(int(stat.parent.name))
    return tree


def tree_cpu_s(pid: int, tree: dict[int, list[int]]) -> float:
    """CPU seconds of a process and all its descendants."""
    total, todo = 0.0, [pid]
    while todo:
        current = todo.pop()
        total += process_cpu_s(current)
        todo.extend(tree.get(current, []))
    return total


def node_pids(master_uri: str) -> dict[str, int]:
    """Node name -> pid, asked from the master and each node's XML-RPC API."""
    master = xmlrpc.client.ServerProxy(master_uri)
    _, _, (publishers, subscribers, services) = master.getSystemState("/bench_system")
    names = {node for _, nodes in publishers + subscribers + services for node in nodes}
    pids = {}
    for name in sorted(names):
        if name == "/bench_system":
            continue
        code, _, uri = master.lookupNode("/bench_system", name)
        if code != 1:
            continue
        try:
            code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/bench_system")
        except (OSError, xmlrpc.client.Error):
            continue
        if code == 1:
            pids[name] = int(pid)
    return pids


def machine_cpu_s() -> tuple[float, float]:
    """(busy, total) CPU seconds of the whole machine since boot, all cores (/proc/stat)."""
    fields = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = fields[3] + fields[4]  # idle + iowait
    return (sum(fields[:8]) - idle) / CLOCK_TICKS, sum(fields[:8]) / CLOCK_TICKS


def cpu_snapshot(pids: dict[str, int]) -> dict[str, float]:
    tree = children_of()
    return {name: tree_cpu_s(pid, tree) for name, pid in pids.items()}


def drive_route(rospy, client, recorder, goals) -> list[dict]:
    from actionlib_msgs.msg import GoalStatus
    from test_nav_default_world import drive_to

    results = []
    for i, goal in enumerate(goals):
        state, text, sim_s, _ = drive_to(rospy, client, recorder, goal)
        ok = state == GoalStatus.SUCCEEDED
        results.append({"goal": [round(v, 2) for v in goal], "reached": ok, "sim_s": round(sim_s, 1)})
        print(f"  goal {i + 1}/{len(goals)} {'ok ' if ok else 'FAIL'} {sim_s:5.1f} sim s  {text}", flush=True)
    return results


def launch_robot(master: RosMaster, args, world) -> list:
    """roslaunch what is measured: final_task.launch (brain included) or the robot without the brain."""
    width, height = args.camera.split("x")
    start = world.robot
    if args.mission:
        return [
            master.roslaunch(
                "launch/final_task.launch",
                world="default",
                initial_x=start.x,
                initial_y=start.y,
                initial_yaw=start.yaw,
                real_time_factor=args.real_time_factor,
                camera_width=width,
                camera_height=height,
                memory_file=str(master.log_dir / "brain.json"),  # a fresh memory, not a resumed one
                speech_dir=str(master.log_dir / "speech"),
                time_limit_s=args.time_limit,
            )
        ]
    return [
        master.roslaunch(
            "launch/sim.launch",
            world="default",
            real_time_factor=args.real_time_factor,
            camera_width=width,
            camera_height=height,
        ),
        master.roslaunch(
            "launch/navigation.launch", initial_x=start.x, initial_y=start.y, initial_yaw=start.yaw, seed=7
        ),
        master.roslaunch("launch/perception.launch", world="default"),
        master.roslaunch("launch/movement.launch"),
    ]


def wait_for_mission(rospy, time_limit_s: float) -> str:
    """The brain's final state (DONE or FAILED), or 'time-out' past the mission's time limit."""
    from std_msgs.msg import String

    states: list[str] = []
    sub = rospy.Subscriber("/brain/state", String, lambda msg: states.append(msg.data), queue_size=50)
    wall_deadline = time.monotonic() + 4.0 * time_limit_s + 120.0
    last = None
    try:
        while time.monotonic() < wall_deadline and rospy.get_time() < time_limit_s + 30.0:
            if states and states[-1] != last:
                last = states[-1]
                print(f"  {rospy.get_time():6.1f} sim s  brain: {last}", flush=True)
                if last in ("DONE", "FAILED"):
                    return last
            time.sleep(0.2)
    finally:
        sub.unregister()
    return "time-out"


def run(args) -> dict:
    from test_nav_default_world import Recorder, move_base_client, random_goals

    from erazem_world import load_world

    world = load_world("default")
    master = RosMaster(sim_time=True).start()
    os.environ.update(ROS_MASTER_URI=master.uri, ROS_IP="127.0.0.1", ROS_LOG_DIR=str(master.log_dir))
    try:
        launched = launch_robot(master, args, world)
        import rospy

        rospy.init_node("bench_system", disable_signals=True)
        recorder = None
        if not args.mission:
            recorder = Recorder(rospy)
            client = move_base_client(rospy, recorder, 90.0)
        print(
            f"[bench_system] settling {args.settle_s:.0f} wall s (models load, detectors start)", flush=True
        )
        time.sleep(args.settle_s)
        pids = node_pids(master.uri)
        machine_before = machine_cpu_s()
        cpu_before, sim_before, wall_before = cpu_snapshot(pids), rospy.get_time(), time.monotonic()
        if args.mission:
            print(f"[bench_system] the mission, {len(pids)} nodes measured", flush=True)
            outcome = {"result": wait_for_mission(rospy, args.time_limit)}
        else:
            goals = random_goals(world, args.goals, seed=ROUTE_SEED)
            print(f"[bench_system] driving {len(goals)} goals, {len(pids)} nodes measured", flush=True)
            route = drive_route(rospy, client, recorder, goals)
            outcome = {"goals": len(route), "reached": sum(r["reached"] for r in route)}
        cpu_after, sim_after, wall_after = cpu_snapshot(pids), rospy.get_time(), time.monotonic()
        machine_after = machine_cpu_s()
        sim_s, wall_s = sim_after - sim_before, wall_after - wall_before
        nodes = {
            name: {
                "cpu_s": round(cpu_after[name] - cpu_before[name], 2),
                "cpu_per_sim_s": round((cpu_after[name] - cpu_before[name]) / sim_s, 3),
                "share_of_2_cores": round((cpu_after[name] - cpu_before[name]) / wall_s / 2, 3),
            }
            for name in pids
        }
        if recorder is not None:
            recorder.running = False
        rospy.signal_shutdown("bench done")
    finally:
        master.stop()
    logs = "\n".join(proc.log_path.read_text(errors="replace") for proc in launched)
    localiser = LOCALISER_CPU_RE.search(logs)
    loop = BRIDGE_LOOP_RE.search(logs)
    frames = {
        name: {"processed": int(done), "received": int(got)}
        for name, done, got in DETECTOR_FRAMES_RE.findall(logs)
    }
    return {
        "camera": args.camera,
        "real_time_factor_asked": args.real_time_factor,
        "what": "mission (final_task.launch)" if args.mission else "fixed route, no brain",
        "drive": {"sim_s": round(sim_s, 1), "wall_s": round(wall_s, 1), **outcome},
        "real_time_factor": round(sim_s / wall_s, 3),
        # everything on the machine (the nodes, rosmaster, this benchmark's own client, anything else)
        "machine_busy_of_all_cores": round(
            (machine_after[0] - machine_before[0]) / (machine_after[1] - machine_before[1]), 3
        ),
        "cpu_total_per_sim_s": round(sum(n["cpu_per_sim_s"] for n in nodes.values()), 3),
        "localiser_update_cpu": (
            {"updates": int(localiser[1]), "mean_ms": float(localiser[2]), "p95_ms": float(localiser[3])}
            if localiser
            else None
        ),
        # the simulator's main loop over its whole run (its shutdown line): how much of its wall
        # time it waited for the render worker, and for wall time (real-time pacing); the rest it worked
        "bridge_loop": (
            {"waited_for_renders": int(loop[1]) / 100, "waited_for_wall_time": int(loop[2]) / 100}
            if loop
            else None
        ),
        # each detector's shutdown line, over its whole run: frames it got (of the Kinect's 10 a sim s)
        # and frames it processed (the others showed the same view as the last processed one)
        "detector_frames": frames,
        "nodes": dict(sorted(nodes.items(), key=lambda item: -item[1]["cpu_s"])),
    }


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--camera", default="640x480", help="Kinect resolution WxH (default 640x480)")
    parser.add_argument(
        "--real-time-factor", type=float, default=1.0, help="asked of the simulator (0 = as fast as it can)"
    )
    parser.add_argument("--goals", type=int, default=6, help="goals on the fixed route (default 6)")
    parser.add_argument("--settle-s", type=float, default=20.0, help="wall s before measuring (default 20)")
    parser.add_argument(
        "--mission", action="store_true", help="the whole mission (final_task.launch, brain included) instead"
    )
    parser.add_argument("--time-limit", type=float, default=900.0, help="--mission: sim s before it gives up")
    parser.add_argument("--out", type=Path, default=None, help="results JSON (default system[_mission].json)")
    args = parser.parse_args()
    if not re.fullmatch(r"\d+x\d+", args.camera):
        parser.error(f"--camera must be WxH, got {args.camera!r}")
    if args.out is None:
        args.out = RESULTS.with_name("system_mission.json") if args.mission else RESULTS
    result = run(args)
    result["machine"] = {"cores": os.cpu_count(), "python": platform.python_version()}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    drive = result["drive"]
    outcome = drive["result"] if args.mission else f"{drive['reached']}/{drive['goals']} goals"
    print(
        f"\n[bench_system] {drive['sim_s']} sim s in {drive['wall_s']} wall s: real-time factor "
        f"{result['real_time_factor']} (asked {args.real_time_factor}), camera {args.camera}, "
        f"{outcome}; machine {100 * result['machine_busy_of_all_cores']:.0f}% busy"
    )
    print(f"  {'node':32s} {'CPU s':>7s} {'CPU/sim s':>9s} {'of 2 cores':>10s}")
    for name, node in result["nodes"].items():
        print(
            f"  {name:32s} {node['cpu_s']:7.1f} {node['cpu_per_sim_s']:9.3f} {100 * node['share_of_2_cores']:9.1f}%"
        )
    if result["bridge_loop"]:
        loop = result["bridge_loop"]
        print(
            f"  simulator loop: waited {100 * loop['waited_for_renders']:.0f}% of its wall time for renders, "
            f"{100 * loop['waited_for_wall_time']:.0f}% for wall time"
        )
    for name, counts in result["detector_frames"].items():
        print(
            f"  {name}: {counts['processed']} of {counts['received']} frames received processed (whole run)"
        )
    if result["localiser_update_cpu"]:
        cpu = result["localiser_update_cpu"]
        print(f"  localiser: {cpu['updates']} updates, {cpu['mean_ms']} ms mean, {cpu['p95_ms']} ms p95 CPU")
    print(f"  wrote {args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
