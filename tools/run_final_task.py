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
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from launcher import RosMaster, final_task_args  # noqa: E402  (bench/launcher.py: a private roscore and roslaunch)

BAG_TOPICS = [
    "/brain/state",
    "/sim/events",
    "/sim/ground_truth",
    "/amcl_pose",
    "/greeter/say",
    "/speech/heard",
    "/speech/manual",
    "/speech/audio",
    "/brain/shown_image",
    "/face_detections",
    "/ring_detections",
    "/cylinder_detections",
    "/move_base/global_plan",
    "/move_base/global_costmap/costmap",
    "/odom",
    "/tf",
    "/tf_static",
]
FINAL_STATES = ("DONE", "FAILED")
RUN_LIMIT_MARGIN_S = 60.0  # sim s the run waits past the brain's own time limit before stopping it
BAG_CLOSE_S = 60.0  # wall s rosbag gets to write out its queue and index after SIGINT (a sweep's
# loaded machine took over 8 s for a 170 MB bag and left run.bag.active, unindexed)


def close_bag(bag: Path) -> None:
    """Index a bag rosbag could not close (killed: `<bag>.active` is left) and give it its name."""
    active = bag.with_name(bag.name + ".active")
    if not active.exists():
        return
    print(f"[run] rosbag did not close {bag.name}; indexing it (rosbag reindex)", flush=True)
    done = subprocess.run(["rosbag", "reindex", str(active)], capture_output=True, text=True)
    if done.returncode == 0:
        active.rename(bag)
        bag.with_name(bag.name + ".orig.active").unlink(missing_ok=True)  # reindex's copy of the original
    else:
        print(f"[run] rosbag reindex failed: {done.stderr.strip()[-300:]}", flush=True)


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
        self.truth_path: list[tuple[float, float, float]] = []  # a sample every 2 cm: the plot, the distance
        self.truth_samples: list[tuple[float, float, float]] = []  # every one: the localiser's error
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

    def on_prompt(self, msg) -> None:
        where = "type the answer here and press Enter" if sys.stdin.isatty() else "headless: answer with"
        self.say(
            f"operator wanted: {msg.data} ({where} rostopic pub -1 /speech/manual std_msgs/String 'ANSWER')"
        )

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
        self.truth_samples.append((msg.header.stamp.to_sec(), p.x, p.y))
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
    """Distance between each estimate (t, x, y) and the truth interpolated to its stamp.

    `truth` must be every ground-truth sample: against a path thinned to one sample per 2 cm,
    the sample after the estimate's stamp lay up to 2 cm from where the robot was, and the
    mission's mean error read 1.8 cm where it was 0.8 (gen_1036's bag)."""
    if not truth or not estimate:
        return []
    import numpy as np

    truth_array = np.asarray(sorted(truth), dtype=float)
    est = np.asarray(estimate, dtype=float)
    x = np.interp(est[:, 0], truth_array[:, 0], truth_array[:, 1])
    y = np.interp(est[:, 0], truth_array[:, 0], truth_array[:, 2])
    return [float(e) for e in np.hypot(x - est[:, 1], y - est[:, 2])]


LOCALISATION_MEASURE = "each /amcl_pose against the truth interpolated to its stamp"


def localisation_figures(errors: list[float]) -> dict:
    """The summary's `localisation_error_m`: mean, largest, how many, and how they were measured."""
    return {
        "mean": round(sum(errors) / len(errors), 3) if errors else None,
        "max": round(max(errors), 3) if errors else None,
        "samples": len(errors),
        "measure": LOCALISATION_MEASURE,
    }


def distance_driven(truth) -> float:
    """Length of the true path (metres)."""
    return sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(truth, truth[1:]))


def pose_at(truth, t: float) -> tuple[float, float] | None:
    """True position at sim time t (the last sample before it)."""
    before = [p for p in truth if p[0] <= t]
    return (before[-1][1], before[-1][2]) if before else (truth[0][1], truth[0][2]) if truth else None


def forward_terminal_answers(rospy_module) -> None:
    """Lines typed in the terminal go to /speech/manual (the brain's operator fallback)."""
    import threading

    from std_msgs.msg import String

    pub = rospy_module.Publisher("/speech/manual", String, queue_size=5)

    def read() -> None:
        for line in sys.stdin:
            if line.strip():
                pub.publish(String(line.strip()))

    threading.Thread(target=read, daemon=True).start()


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
    for number, (t, state) in enumerate(monitor.states):
        at = pose_at(monitor.truth_path, t)
        if at is not None:
            ax.plot(*at, "o", color="tab:orange", ms=5)
            ax.annotate(
                f"{number + 1} {state.lower()}",
                at,
                fontsize=6,
                color="tab:orange",
                xytext=(3, 3),
                textcoords="offset points",
            )
    for obj_id, obj in monitor.objects.items():
        ax.plot(obj["x"], obj["y"], "m+", ms=12, mew=2)
        ax.annotate(obj["face_label"] or obj["color"] or obj_id, (obj["x"], obj["y"]), fontsize=7, color="m")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Erazem run on {world.name}: {monitor.final_state or 'unfinished'}")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def launch_overrides(pairs: list[str]) -> dict[str, str]:
    """`NAME:=VALUE` strings as final_task.launch arguments; ValueError naming a malformed one."""
    overrides = {}
    for pair in pairs:
        name, sep, value = pair.partition(":=")
        if not sep or not name.strip():
            raise ValueError(f"--launch-arg {pair!r}: expected NAME:=VALUE")
        overrides[name.strip()] = value
    return overrides


def mission_launch_args(args: argparse.Namespace) -> dict:
    """final_task.launch arguments from the command line's options, then its `--launch-arg`s: an
    override replaces the option's value (a sweep's fault `speech:=audio` over `--speech text`)."""
    options = {
        "gui": args.gui,
        "real_time_factor": args.real_time_factor,
        "mumble_probability": args.mumble,
        "seed": args.seed,
        "camera_width": args.camera_width,
        "camera_height": args.camera_height,
        "time_limit_s": args.time_limit,
        "speech": args.speech,
        "speech_snr_db": args.speech_snr,
    }
    return {**options, **launch_overrides(args.launch_arg)}


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--world", default="default", help="world name (worlds/NAME.yaml) or path")
    parser.add_argument("--gui", action="store_true", help="open the PyBullet window")
    parser.add_argument(
        "--time-limit", type=float, default=900.0, help="sim seconds before the brain gives up"
    )
    parser.add_argument("--real-time-factor", type=float, default=1.0, help="0 = as fast as the CPU allows")
    parser.add_argument("--out", type=Path, default=None, help="run folder (default runs/<time>-<world>)")
    parser.add_argument("--mumble", type=float, default=0.0, help="probability that a person mumbles")
    parser.add_argument("--seed", type=int, default=1, help="simulator seed")
    parser.add_argument("--camera-width", type=int, default=640)
    parser.add_argument("--camera-height", type=int, default=480)
    parser.add_argument(
        "--speech",
        choices=("text", "audio", "microphone"),
        default="text",
        help="audio: people speak, the robot listens; microphone: you answer at this machine's sound card",
    )
    parser.add_argument("--speech-snr", type=float, default=20.0, help="audio: dB of speech over room noise")
    parser.add_argument(
        "--launch-arg",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="one more final_task.launch argument, e.g. a sensor fault depth_noise_scale:=3 (repeatable)",
    )
    args = parser.parse_args()
    try:
        launch_overrides(args.launch_arg)
    except ValueError as exc:
        parser.error(str(exc))

    from erazem_world import WorldError, load_world

    try:
        world = load_world(args.world)
    except WorldError as exc:
        print(f"make run: {exc}", file=sys.stderr)
        return 2
    out = args.out or ROOT / "runs" / f"{time.strftime('%Y%m%d-%H%M%S')}-{world.name}"
    out.mkdir(parents=True, exist_ok=True)
    print(f"[run] world {world.path} -> run folder {out}", flush=True)
    from face_detector.node_config import prepare_recogniser

    try:  # before the simulator's clock starts: a new gallery's training is not mission time
        print(f"[run] {prepare_recogniser(world)}", flush=True)
    except (OSError, ValueError, RuntimeError) as exc:
        print(f"make run: cannot build the face recogniser for world {world.name!r}: {exc}", file=sys.stderr)
        return 2
    interactive = sys.stdin.isatty()
    print(
        f"[run] the mission ends in DONE or FAILED, or after {args.time_limit:.0f} sim s; answers the robot"
        " cannot understand are asked of the operator: "
        + ("type them here" if interactive else "headless, publish them on /speech/manual"),
        flush=True,
    )

    master = RosMaster(sim_time=True, log_dir=out / "ros_logs").start()
    import os

    # this process's own node (the monitor) talks to the private master and logs into the run folder,
    # so runs side by side (bench/sweep.py) never share topics or log files
    os.environ.update(
        ROS_MASTER_URI=master.uri,
        ROS_IP="127.0.0.1",
        ROS_HOME=str(master.log_dir),
        ROS_LOG_DIR=str(master.log_dir),
    )
    os.environ.pop("ROS_HOSTNAME", None)
    master_pid = master.master_pid()
    interrupted = False

    def on_sigint(signum, frame):
        nonlocal interrupted
        interrupted = True

    signal.signal(signal.SIGINT, on_sigint)
    signal.signal(signal.SIGTERM, on_sigint)
    launch = master.roslaunch(
        "launch/final_task.launch",
        **final_task_args(world, out, **mission_launch_args(args)),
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
            rospy.Subscriber("/brain/manual_prompt", String, monitor.on_prompt),
            rospy.Subscriber("/sim/events", String, monitor.on_event),
            rospy.Subscriber("/greeter/say", String, monitor.on_say),
            rospy.Subscriber("/speech/heard", String, monitor.on_heard),
            rospy.Subscriber("/sim/ground_truth", Odometry, monitor.on_truth),
            rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, monitor.on_estimate),
        ]
        for topic in ("/face_detections", "/ring_detections", "/cylinder_detections"):
            subs.append(rospy.Subscriber(topic, ObjectDetection, monitor.on_object))
        if interactive:
            forward_terminal_answers(rospy)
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
            if monitor.sim_now() > args.time_limit + RUN_LIMIT_MARGIN_S:
                reason = f"time limit of {args.time_limit:.0f} sim s (the brain did not stop by itself)"
                break
        monitor.say(f"stopping: {reason}")
        sim_duration = monitor.sim_now()
        for sub in subs:
            sub.unregister()
    bag.stop(grace_s=BAG_CLOSE_S)
    close_bag(out / "run.bag")
    launch.stop()
    master.stop()

    errors = localisation_errors(monitor.truth_samples, monitor.estimate_path)
    event_counts: dict[str, int] = {}
    for event in monitor.events:
        event_counts[event.get("event", "?")] = event_counts.get(event.get("event", "?"), 0) + 1
    try:
        brain = json.loads((out / "brain.json").read_text())
    except (OSError, ValueError):
        brain = {}
    questions = brain.get("questions", {})
    summary = {
        "world": str(world.path),
        "master": {"uri": master.uri, "pid": master_pid, "ros_home": str(master.log_dir)},
        "result": monitor.final_state or "unfinished",
        "why": brain.get("reason", reason),
        "stop_reason": reason,
        "distance_m": round(distance_driven(monitor.truth_path), 2),
        "questions": questions,
        "memory": brain.get("memory"),
        "sim_duration_s": round(sim_duration, 1),
        "wall_duration_s": round(time.monotonic() - monitor.started_wall, 1),
        "states": monitor.states,
        "event_counts": event_counts,
        "events": monitor.events,
        "objects": monitor.objects,
        "localisation_error_m": localisation_figures(errors),
        "speech": monitor.speech,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    try:
        write_plot(world, monitor, out / "topdown.png")
    except Exception as exc:  # the plot is a convenience; never lose the summary over it
        print(f"[run] could not draw the top-down plot: {exc}", file=sys.stderr)
    print("\n[run] summary")
    print(f"  result            {summary['result']}: {summary['why']}")
    print(f"  sim / wall time   {summary['sim_duration_s']} s / {summary['wall_duration_s']} s")
    print(f"  distance driven   {summary['distance_m']} m")
    print(
        f"  questions         {questions.get('asked', 0)} asked, {questions.get('reasked', 0)} re-asked,"
        f" {questions.get('manual', 0)} to the operator"
    )
    print("  states            " + " -> ".join(f"{state} ({t:.0f} s)" for t, state in monitor.states))
    print(f"  events            {event_counts}")
    found: dict[str, list[str]] = {}
    for obj in monitor.objects.values():
        found.setdefault(obj["type"], []).append(obj["face_label"] or obj["color"] or "?")
    print(
        f"  objects found     {len(monitor.objects)}: "
        + "; ".join(f"{kind}s {', '.join(sorted(names))}" for kind, names in sorted(found.items()))
    )
    loc = summary["localisation_error_m"]
    print(f"  localisation err  mean {loc['mean']} m, max {loc['max']} m over {loc['samples']} poses")
    print(f"  run folder        {out}")
    return 0 if monitor.final_state == "DONE" else 1


if __name__ == "__main__":
    sys.exit(main())
