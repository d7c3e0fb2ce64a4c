#!/usr/bin/env python3
"""`make run`: the whole Erazem system on one world, headless, with a run folder.

Starts a private roscore, `launch/final_task.launch` (simulator, map server,
localiser, planner, detectors, robustifiers and, where present, the brain),
records a rosbag of the low-rate topics, prints one progress line per thing
that happens (brain state, speech, simulator events, new trusted objects) and a
summary at the end. The run folder (runs/<time>-<world>/) holds the bag, the
event log, summary.json and a top-down plot of the true and estimated paths.

The world file is read here for two things an operator would do: give the
localiser its start pose (as one gives amcl an initial pose) and score the run
against the truth afterwards. No robot node sees it.
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from harness import RosMaster  # noqa: E402

BAG_TOPICS = [
    "/brain/state",
    "/sim/events",
    "/sim/ground_truth",
    "/amcl_pose",
    "/greeter/say",
    "/speech/heard",
    "/face_detections",
    "/ring_detections",
    "/cylinder_detections",
    "/move_base/global_plan",
    "/odom",
    "/tf",
    "/tf_static",
]
FINAL_STATES = ("DONE", "FAILED")
BRAIN_NODE = ROOT / "catkin_ws" / "src" / "brain" / "nodes" / "brain.py"
NO_BRAIN_TIME_LIMIT_S = 60.0


class RunMonitor:
    """Collects what happens during a run and prints it as it happens."""

    def __init__(self, rospy_module, log_file):
        self.rospy = rospy_module
        self.log_file = log_file
        self.started_wall = time.monotonic()
        self.states: list[tuple[float, str]] = []
        self.events: list[dict] = []
        self.speech: list[tuple[float, str, str]] = []
        self.objects: dict[str, dict] = {}
        self.truth_path: list[tuple[float, float, float]] = []
        self.estimate_path: list[tuple[float, float, float]] = []

    def sim_now(self) -> float:
        return self.rospy.get_time()

    def say(self, text: str) -> None:
        line = f"[{self.sim_now():7.1f} s sim | {time.monotonic() - self.started_wall:6.1f} s wall] {text}"
        print(line, flush=True)
        self.log_file.write(line + "\n")
        self.log_file.flush()

    def on_state(self, msg) -> None:
        self.states.append((self.sim_now(), msg.data))
        self.say(f"brain: {msg.data}")

    def on_event(self, msg) -> None:
        try:
            event = json.loads(msg.data)
        except ValueError:
            event = {"event": "unparsable", "raw": msg.data}
        self.events.append(event)
        details = ", ".join(f"{k}={v}" for k, v in event.items() if k not in ("event", "time"))
        self.say(f"event: {event.get('event')} {details}")

    def on_say(self, msg) -> None:
        self.speech.append((self.sim_now(), "robot", msg.data))
        self.say(f'robot says: "{msg.data}"')

    def on_heard(self, msg) -> None:
        self.speech.append((self.sim_now(), "heard", msg.data))
        self.say(f'robot heard: "{msg.data}"')

    def on_object(self, msg) -> None:
        position = msg.object_pose.position
        known = msg.id in self.objects
        self.objects[msg.id] = {
            "type": msg.type,
            "x": position.x,
            "y": position.y,
            "z": position.z,
            "color": msg.color,
            "face_label": msg.face_label,
            "detections": msg.detection_count,
        }
        if not known:
            label = msg.face_label or msg.color
            self.say(f"new {msg.type}: {msg.id} {label} at ({position.x:.2f}, {position.y:.2f})")

    def on_truth(self, msg) -> None:
        p = msg.pose.pose.position
        if (
            not self.truth_path
            or math.hypot(p.x - self.truth_path[-1][1], p.y - self.truth_path[-1][2]) > 0.02
        ):
            self.truth_path.append((msg.header.stamp.to_sec(), p.x, p.y))

    def on_estimate(self, msg) -> None:
        p = msg.pose.pose.position
        self.estimate_path.append((msg.header.stamp.to_sec(), p.x, p.y))

    @property
    def final_state(self) -> str | None:
        return self.states[-1][1] if self.states and self.states[-1][1] in FINAL_STATES else None


def localisation_errors(truth, estimate) -> list[float]:
    """Distance between each estimate and the truth sample nearest in time."""
    if not truth or not estimate:
        return []
    import numpy as np

    t_truth = np.array([t for t, _, _ in truth])
    errors = []
    for t, x, y in estimate:
        i = int(np.clip(np.searchsorted(t_truth, t), 0, len(truth) - 1))
        errors.append(math.hypot(truth[i][1] - x, truth[i][2] - y))
    return errors


def write_plot(world, monitor: RunMonitor, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from erazem_world.draw import draw_world_on

    fig, ax = plt.subplots(figsize=(8, 7))
    draw_world_on(ax, world)
    if monitor.truth_path:
        ax.plot(
            [p[1] for p in monitor.truth_path],
            [p[2] for p in monitor.truth_path],
            "k-",
            lw=1.2,
            label="true path",
        )
    if monitor.estimate_path:
        ax.plot(
            [p[1] for p in monitor.estimate_path],
            [p[2] for p in monitor.estimate_path],
            "c--",
            lw=1.0,
            label="localiser",
        )
    for obj_id, obj in monitor.objects.items():
        ax.plot(obj["x"], obj["y"], "m+", ms=12, mew=2)
        ax.annotate(obj["face_label"] or obj["color"] or obj_id, (obj["x"], obj["y"]), fontsize=7, color="m")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Erazem run on {world.name}: {monitor.final_state or 'unfinished'}")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--world", default="default", help="world name (worlds/NAME.yaml) or path")
    parser.add_argument("--gui", action="store_true", help="open the PyBullet window")
    parser.add_argument("--time-limit", type=float, default=1200.0, help="sim seconds before giving up")
    parser.add_argument("--real-time-factor", type=float, default=1.0, help="0 = as fast as the CPU allows")
    parser.add_argument("--out", type=Path, default=None, help="run folder (default runs/<time>-<world>)")
    args = parser.parse_args()

    from erazem_world import WorldError, load_world

    try:
        world = load_world(args.world)
    except WorldError as exc:
        print(f"make run: {exc}", file=sys.stderr)
        return 2
    out = args.out or ROOT / "runs" / f"{time.strftime('%Y%m%d-%H%M%S')}-{world.name}"
    out.mkdir(parents=True, exist_ok=True)
    print(f"[run] world {world.path} -> run folder {out}", flush=True)
    if not BRAIN_NODE.exists():
        args.time_limit = min(args.time_limit, NO_BRAIN_TIME_LIMIT_S)
        print(
            "[run] this build has no brain node yet (catkin_ws/src/brain): the simulator, navigation and"
            f" perception come up and the robot waits for goals (rviz '2D Nav Goal'); stopping after"
            f" {args.time_limit:.0f} sim s",
            flush=True,
        )

    master = RosMaster(sim_time=True, log_dir=out / "ros_logs").start()
    import os

    os.environ["ROS_MASTER_URI"] = master.uri
    interrupted = False

    def on_sigint(signum, frame):
        nonlocal interrupted
        interrupted = True

    signal.signal(signal.SIGINT, on_sigint)
    signal.signal(signal.SIGTERM, on_sigint)
    launch = master.roslaunch(
        "launch/final_task.launch",
        world=str(world.path),
        initial_x=world.robot.x,
        initial_y=world.robot.y,
        initial_yaw=world.robot.yaw,
        gui=args.gui,
        real_time_factor=args.real_time_factor,
    )
    bag = master.run_node(["rosbag", "record", "-O", str(out / "run.bag"), *BAG_TOPICS], "rosbag")
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from std_msgs.msg import String

    from erazem_msgs.msg import ObjectDetection

    rospy.init_node("erazem_run_monitor", disable_signals=True)
    with open(out / "events.log", "w") as log_file:
        monitor = RunMonitor(rospy, log_file)
        subs = [
            rospy.Subscriber("/brain/state", String, monitor.on_state),
            rospy.Subscriber("/sim/events", String, monitor.on_event),
            rospy.Subscriber("/greeter/say", String, monitor.on_say),
            rospy.Subscriber("/speech/heard", String, monitor.on_heard),
            rospy.Subscriber("/sim/ground_truth", Odometry, monitor.on_truth),
            rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, monitor.on_estimate),
        ]
        for topic in ("/face_detections", "/ring_detections", "/cylinder_detections"):
            subs.append(rospy.Subscriber(topic, ObjectDetection, monitor.on_object))
        reason = "time limit"
        while True:
            time.sleep(0.2)
            if interrupted:
                reason = "interrupted"
                break
            if not launch.alive():
                reason = "the launch ended (see ros_logs)"
                break
            if monitor.final_state:
                reason = f"brain reached {monitor.final_state}"
                break
            if monitor.sim_now() > args.time_limit:
                break
        monitor.say(f"stopping: {reason}")
        sim_duration = monitor.sim_now()
        for sub in subs:
            sub.unregister()
    bag.stop()
    launch.stop()
    master.stop()

    errors = localisation_errors(monitor.truth_path, monitor.estimate_path)
    event_counts: dict[str, int] = {}
    for event in monitor.events:
        event_counts[event.get("event", "?")] = event_counts.get(event.get("event", "?"), 0) + 1
    summary = {
        "world": str(world.path),
        "result": monitor.final_state or "unfinished",
        "stop_reason": reason,
        "sim_duration_s": round(sim_duration, 1),
        "wall_duration_s": round(time.monotonic() - monitor.started_wall, 1),
        "states": monitor.states,
        "event_counts": event_counts,
        "events": monitor.events,
        "objects": monitor.objects,
        "localisation_error_m": {
            "mean": round(sum(errors) / len(errors), 3) if errors else None,
            "max": round(max(errors), 3) if errors else None,
            "samples": len(errors),
        },
        "speech": monitor.speech,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    try:
        write_plot(world, monitor, out / "topdown.png")
    except Exception as exc:  # the plot is a convenience; never lose the summary over it
        print(f"[run] could not draw the top-down plot: {exc}", file=sys.stderr)
    print("\n[run] summary")
    print(f"  result            {summary['result']} ({reason})")
    print(f"  sim / wall time   {summary['sim_duration_s']} s / {summary['wall_duration_s']} s")
    print(f"  events            {event_counts}")
    print(f"  trusted objects   {len(monitor.objects)}")
    loc = summary["localisation_error_m"]
    print(f"  localisation err  mean {loc['mean']} m, max {loc['max']} m over {loc['samples']} poses")
    print(f"  run folder        {out}")
    if not BRAIN_NODE.exists():
        return 0 if reason == "time limit" else 1
    return 0 if monitor.final_state == "DONE" else 1


if __name__ == "__main__":
    sys.exit(main())
