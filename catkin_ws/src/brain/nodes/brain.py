#!/usr/bin/env python3
"""brain: the match-maker's automaton (brain.automaton) wired to ROS.

Trusted objects from the robustifiers fill the memory; movement tasks go to
the movement controller (/movement, erazem_msgs/MovementTask); questions go
out on /greeter/say and answers come in on /speech/heard, with /speech/manual
(prompts on /brain/manual_prompt) as the operator's fallback; the woman's
picture goes to /brain/shown_image; each state goes to /brain/state (latched)
and state and memory to ~memory_file, from which a brain respawned by roslaunch
resumes (brain.progress). Parameters: config/brain.yaml.
"""

# ruff: noqa: E402 - the package imports must follow the sys.path fix below

from __future__ import annotations

import math
import os
import queue
import sys
import time
from collections import deque
from pathlib import Path

# This script is named like its package: keep nodes/ (or catkin's relay folder) from shadowing it.
sys.path = [p for p in sys.path if not os.path.isfile(os.path.join(p or os.curdir, "brain.py"))]

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String

from brain.automaton import Mission, MissionConfig, State, TaskResult, task_time_limit
from brain.dialogue import Heard
from brain.memory import GalleryPerson, Memory, TrustedObject
from brain.progress import load_progress, progress_data, resume, save_progress
from brain.sightings import Sighting, confirmation
from brain.talk import TalkStats, converse
from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import pose2d_from_pose, pose_from_xyz_yaw
from erazem_geometry.transforms import yaw_from_quaternion
from erazem_msgs.msg import MovementTaskAction, MovementTaskGoal, ObjectDetection
from erazem_msgs.srv import ForgetObject
from erazem_ros.actions import SimpleActionClient, wait_for_goal
from erazem_world.gallery import gallery_attributes
from movement.arm_points import ArmPointError, pick_ring_point, toss_coin_point
from movement.view_points import ViewConfig, viewing_point
from navigation.params import config_from_params


def detection_to_object(msg: ObjectDetection, frame: str = "map") -> TrustedObject:
    """A robustified detection as memory keeps it; a ValueError for a non-finite one or another frame."""
    if msg.header.frame_id not in ("", frame):
        raise ValueError(f"{msg.type} {msg.id} in frame {msg.header.frame_id!r}, not {frame!r}")
    p, a = msg.object_pose.position, msg.approaching_point_pose.position
    if not all(math.isfinite(v) for v in (p.x, p.y, p.z, a.x, a.y)):
        raise ValueError(
            f"{msg.type} {msg.id} at ({p.x}, {p.y}, {p.z}), approach ({a.x}, {a.y}) is not finite"
        )
    return TrustedObject(
        id=msg.id,
        type=msg.type,
        x=p.x,
        y=p.y,
        z=p.z,
        approach=pose2d_from_pose(msg.approaching_point_pose),
        colour=msg.color,
        label=msg.face_label,
        count=msg.detection_count,
        image=msg.image if msg.image.data else None,
    )


class RosBody:
    """The automaton's Body on ROS: each call blocks until its task ends (or times out)."""

    def __init__(self, memory: Memory) -> None:
        self.memory = memory
        self.deadline = math.inf  # the mission's, set by Mission.run
        self.cfg = rospy.get_param("~")
        self.stats = TalkStats()
        self.grid: OccupancyGrid | None = None
        self.view_config: ViewConfig | None = None
        self.replies: queue.Queue[Heard] = queue.Queue()
        self.typed: queue.Queue[str] = queue.Queue()
        self.tf = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf)
        self.say_pub = rospy.Publisher("/greeter/say", String, queue_size=10)
        self.image_pub = rospy.Publisher("/brain/shown_image", Image, queue_size=1, latch=True)
        self.prompt_pub = rospy.Publisher("/brain/manual_prompt", String, queue_size=1, latch=True)
        for topic in ("/face_detections", "/ring_detections", "/cylinder_detections"):
            rospy.Subscriber(topic, ObjectDetection, self.on_detection, queue_size=50)
        for topic in self.cfg["glimpse_topics"]:
            rospy.Subscriber(topic, ObjectDetection, self.on_glimpse, queue_size=50)
        rospy.Subscriber("/speech/heard", String, lambda m: self.replies.put(Heard(m.data)), queue_size=10)
        rospy.Subscriber(  # what the listener heard with low confidence (speech:=audio)
            "/speech/heard_unsure", String, lambda m: self.replies.put(Heard(m.data, False)), queue_size=10
        )
        rospy.Subscriber("/speech/manual", String, lambda m: self.typed.put(m.data), queue_size=10)
        rospy.Subscriber("/map", OccupancyGridMsg, self.on_map, queue_size=1)
        self.sightings: deque[Sighting] = deque(maxlen=3000)  # raw wells and rings, to confirm them
        for topic in self.cfg["confirm_topics"]:
            rospy.Subscriber(topic, ObjectDetection, self.on_raw_detection, queue_size=50)
        self.movement = SimpleActionClient("/movement", MovementTaskAction)
        if not self.movement.wait_for_server(rospy.Duration(self.cfg["server_timeout_s"])):
            raise RuntimeError("brain: the movement controller (/movement) did not come up")
        # A brain that roslaunch respawned finds its predecessor's tasks still queued, ahead of its own
        # (on gen_2 a 15-goal wander ran 240 s before the approach to the woman): cancel them.
        self.movement.cancel_goals_at_and_before_time(rospy.Time.now())

    # ---- callbacks ---------------------------------------------------------------
    def on_detection(self, msg: ObjectDetection) -> None:
        try:
            obj = detection_to_object(msg)
        except (AttributeError, ValueError) as exc:
            rospy.logwarn_throttle(5.0, f"brain: bad detection ignored: {exc}")
            return
        if self.memory.update(obj):
            rospy.loginfo(
                f"brain: new trusted {obj.type} {obj.label or obj.colour} at ({obj.x:.2f}, {obj.y:.2f})"
            )

    def on_glimpse(self, msg: ObjectDetection) -> None:
        try:
            self.memory.glimpse(detection_to_object(msg), rospy.get_time())
        except (AttributeError, ValueError) as exc:
            rospy.logwarn_throttle(5.0, f"brain: bad candidate ignored: {exc}")

    def on_raw_detection(self, msg: ObjectDetection) -> None:
        try:
            obj = detection_to_object(msg)
        except (AttributeError, ValueError):
            return  # a detection the brain would not trust confirms nothing either
        self.sightings.append(Sighting(msg.header.stamp.to_sec(), obj.type, obj.colour, obj.x, obj.y))

    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            self.grid = OccupancyGrid.from_msg(msg)
        except ValueError as exc:
            rospy.logwarn_throttle(5.0, f"brain: unusable /map ignored: {exc}")

    # ---- Body --------------------------------------------------------------------
    def now(self) -> float:
        return rospy.get_time()

    def robot_pose(self) -> tuple[float, float, float]:
        try:
            t = self.tf.lookup_transform("map", "base_footprint", rospy.Time(0), rospy.Duration(1.0))
        except tf2_ros.TransformException as exc:
            rospy.logwarn_throttle(5.0, f"brain: no robot pose ({exc}); using the map origin")
            return (0.0, 0.0, 0.0)
        q = t.transform.rotation
        return t.transform.translation.x, t.transform.translation.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)

    def _goal(self, kind: str, label: str, pose=(0.0, 0.0, 0.0), z: float = 0.0) -> MovementTaskGoal:
        target = PoseStamped()
        target.header.frame_id, target.header.stamp = "map", rospy.Time.now()
        target.pose = pose_from_xyz_yaw(pose[0], pose[1], z, pose[2])
        return MovementTaskGoal(kind=kind, target=target, placement="end", label=label)

    def _task(self, goal: MovementTaskGoal, found=None) -> TaskResult:
        """Send one task and wait for it; with `found`, cancel it as soon as found() is true."""
        self.movement.send_goal(goal)
        timeout_s = float(self.cfg["task_timeout_s"].get(goal.kind, 300.0))
        limit, is_deadline = task_time_limit(rospy.get_time(), timeout_s, self.deadline)
        while not rospy.is_shutdown():
            if self.movement.action_client.status_sub.get_num_connections() == 0:
                if not self._movement_back(goal):
                    return TaskResult(
                        False, f"the movement controller went away during {goal.kind} '{goal.label}'"
                    )
                continue
            if wait_for_goal(self.movement, rospy.Duration(0.5)):
                result = self.movement.get_result()
                if result is None:
                    return TaskResult(False, f"{goal.kind} ended without a result")
                return TaskResult(result.success, result.reason)
            if found is not None and found():
                self.movement.cancel_goal()
                wait_for_goal(self.movement, rospy.Duration(5.0))
                return TaskResult(True, f"{goal.label} found while wandering")
            if rospy.get_time() > limit:
                self.movement.cancel_goal()
                if is_deadline:
                    return TaskResult(
                        False, f"the mission's time limit came during {goal.kind} '{goal.label}'"
                    )
                return TaskResult(False, f"{goal.kind} '{goal.label}' took longer than its time-out")
        return TaskResult(False, "shutting down")

    def _movement_back(self, goal: MovementTaskGoal) -> bool:
        """The controller died mid-task (roslaunch respawns it): wait for it, then send the task again."""
        wait = float(self.cfg["server_timeout_s"])
        rospy.logwarn(
            f"brain: the movement controller went away during {goal.kind}; waiting up to {wait:.0f} s"
        )
        if not self.movement.wait_for_server(rospy.Duration(wait)):
            return False
        rospy.logwarn(f"brain: the movement controller is back; sending {goal.kind} '{goal.label}' again")
        self.movement.send_goal(goal)
        return True

    def localise(self) -> TaskResult:
        return self._task(self._goal("localise", "start"))

    def approach(self, pose, label: str) -> TaskResult:
        return self._task(self._goal("approach", label, pose))

    def fine_approach(self, pose, label: str) -> TaskResult:
        return self._task(self._goal("fine_approach", label, pose))

    def confirm(self, obj: TrustedObject, since: float) -> TaskResult:
        """Seen where it was trusted since `since`? Standing at it, wait up to confirm_timeout_s."""
        end = rospy.get_time() + float(self.cfg["confirm_timeout_s"])
        distance = float(self.cfg["confirm_distance_m"])
        while True:
            seen, why = confirmation(list(self.sightings), obj, since, distance)
            if seen or rospy.get_time() >= end or rospy.is_shutdown():
                rospy.loginfo(f"brain: {obj.type} {obj.colour} {obj.id}: {why}")
                return TaskResult(seen, why)
            rospy.sleep(0.1)

    def watch(self, found, label: str, timeout_s: float | None = None) -> TaskResult:
        """Stand still until `found()`, at most `timeout_s` (default watch_timeout_s, sim s)."""
        end = rospy.get_time() + float(self.cfg["watch_timeout_s"] if timeout_s is None else timeout_s)
        while not found() and rospy.get_time() < end and not rospy.is_shutdown():
            rospy.sleep(0.1)
        seen = found()
        rospy.loginfo(f"brain: watched {label}: {'found' if seen else 'not what is searched for'}")
        return TaskResult(seen, "" if seen else f"{label}: not what is searched for")

    def forget(self, obj: TrustedObject) -> None:
        """Tell the object's robustifier to drop it (else it would re-send it)."""
        service = f"/robustifier_{obj.type}s/forget"
        try:
            rospy.wait_for_service(service, 2.0)
            reply = rospy.ServiceProxy(service, ForgetObject)(obj.id)
            rospy.logwarn(f"brain: {service} forgets {obj.id}: {reply.message}")
        except (rospy.ROSException, rospy.ServiceException) as exc:
            self.memory.allow_again(obj.id)  # the robustifier still trusts it: its re-sends stand
            rospy.logwarn(f"brain: could not make {service} forget {obj.id}: {exc}")

    def wander_until(self, found, label: str) -> TaskResult:
        return self._task(self._goal("wander", label), found=found)

    def _arm_point(self, function, obj: TrustedObject) -> TaskResult:
        if self.grid is None:
            return TaskResult(False, "no map yet")
        wells = [o.xy for o in self.memory.objects("cylinder") if o.id != obj.id]
        try:
            return TaskResult(True, value=function(obj.xy, obj.approach, self.grid, wells))
        except ArmPointError as exc:
            return TaskResult(False, str(exc))

    def _view_config(self) -> ViewConfig:
        """The camera's mount (tf) and vertical view (camera_info), read once; defaults if unseen."""
        if self.view_config is None:
            try:
                mount = self.tf.lookup_transform(
                    "base_footprint", "camera_depth_optical_frame", rospy.Time(0), rospy.Duration(1.0)
                ).transform.translation
                info = rospy.wait_for_message("/camera/depth/camera_info", CameraInfo, timeout=2.0)
                half_fov = 0.5 * PinholeCamera.from_camera_info(info).vertical_fov
                self.view_config = ViewConfig(mount.z, mount.x, half_fov)
            except (tf2_ros.TransformException, rospy.ROSException) as exc:
                rospy.logwarn(f"brain: camera mount or view unknown ({exc}); assuming the Kinect's")
                return ViewConfig()
        return self.view_config

    def view_point(self, obj: TrustedObject) -> TaskResult:
        if self.grid is None:
            return TaskResult(False, "no map yet")
        wells = [o.xy for o in self.memory.objects("cylinder") if o.id != obj.id]
        try:
            pose = viewing_point((obj.x, obj.y, obj.z), obj.approach, self.grid, wells, self._view_config())
        except ArmPointError as exc:
            return TaskResult(False, str(exc))
        return TaskResult(True, value=pose)

    def toss_coin_point(self, well: TrustedObject) -> TaskResult:
        return self._arm_point(toss_coin_point, well)

    def pick_ring_point(self, ring: TrustedObject) -> TaskResult:
        return self._arm_point(pick_ring_point, ring)

    def toss_coin(self, well: TrustedObject) -> TaskResult:
        return self._task(self._goal("toss_coin", f"{well.colour} well", (well.x, well.y, 0.0), well.z))

    def pick_ring(self, ring: TrustedObject) -> TaskResult:
        return self._task(self._goal("pick_ring", f"{ring.colour} ring", (ring.x, ring.y, 0.0), ring.z))

    def drop_ring(self) -> TaskResult:
        return self._task(self._goal("drop_ring", "refused ring"))

    def offer_ring(self) -> TaskResult:
        return self._task(self._goal("offer_ring", "ring for the woman faced"))

    def say(self, text: str) -> None:
        self.say_pub.publish(String(text))

    def show_image(self, face: TrustedObject) -> None:
        if face.image is None:
            rospy.logwarn(f"brain: no picture of {face.label} to show; showing an empty image")
        self.image_pub.publish(face.image or Image())
        rospy.sleep(float(self.cfg["show_image_settle_s"]))

    def _wait(self, inbox: queue.Queue, timeout_s: float) -> str | None:
        end = rospy.get_time() + timeout_s
        while not rospy.is_shutdown() and rospy.get_time() < end:
            try:
                return inbox.get(timeout=0.1)
            except queue.Empty:
                continue
        return None

    def _show_prompt(self, prompt: str) -> None:
        rospy.logwarn(f"brain: operator, please answer on /speech/manual: {prompt}")
        self.prompt_pub.publish(String(prompt))

    def ask(self, kind: str, person_id: str, first_try: bool) -> TaskResult:
        while not self.replies.empty():
            self.replies.get_nowait()
        result = converse(
            kind,
            self.say,
            lambda timeout: self._wait(self.replies, timeout),
            self._show_prompt,
            lambda timeout: self._wait(self.typed, timeout),
            float(self.cfg["reply_timeout_s"]),
            float(self.cfg["manual_timeout_s"]),
            first_try,
            self.stats,
        )
        rospy.loginfo(f"brain: asked {person_id} ({kind}): {result.reason}")
        return result


def wait_for_perception(topics: list[str], timeout_s: float) -> None:
    """Wait (wall time) until every detector publishes: a wander before the face recogniser
    has trained (minutes for a new world's gallery) would pass every face unrecognised."""
    end = time.monotonic() + timeout_s
    while not rospy.is_shutdown():
        published = {name for name, _ in rospy.get_published_topics()}
        missing = [t for t in topics if t not in published]
        if not missing:
            return
        if time.monotonic() > end:
            rospy.logwarn(f"brain: starting although {', '.join(missing)} still have no publisher")
            return
        rospy.loginfo_throttle(15.0, f"brain: waiting for perception: {', '.join(missing)} (training?)")
        time.sleep(1.0)


def main() -> None:
    rospy.init_node("brain")
    gallery = [GalleryPerson(*entry) for entry in gallery_attributes(rospy.get_param("~world"))]
    memory = Memory(gallery)
    state_pub = rospy.Publisher("/brain/state", String, queue_size=10, latch=True)
    body = RosBody(memory)
    memory_file = str(rospy.get_param("~memory_file", ""))
    run_id = str(rospy.get_param("/run_id", ""))
    config = config_from_params(MissionConfig, rospy.get_param("~"))  # config/brain.yaml

    def on_state(state: State, reason: str) -> None:
        rospy.loginfo(f"brain: {state.value}: {reason}")
        state_pub.publish(String(state.value))
        if memory_file:
            stats = body.stats
            questions = {"asked": stats.asked, "reasked": stats.reasked, "manual": stats.manual}
            save_progress(Path(memory_file), progress_data(mission, memory, run_id, questions))

    mission = Mission(body, config, on_state=on_state)
    progress, why = load_progress(Path(memory_file), run_id) if memory_file else (None, "no ~memory_file")
    if progress is not None:  # respawned by roslaunch: go on where the killed brain was
        resume(mission, memory, progress)
        for name, count in progress.questions.items():
            setattr(body.stats, name, int(count))
        rospy.logwarn(f"brain: {why} ({progress.reason}), deadline at sim {progress.deadline:.0f} s")
    else:
        rospy.loginfo(f"brain: a new mission ({why})")
    wait_for_perception(
        list(rospy.get_param("~perception_topics")), float(rospy.get_param("~perception_timeout_s"))
    )
    rospy.sleep(float(rospy.get_param("~start_delay_s")))
    final = mission.run()
    rospy.loginfo(f"brain: mission ended in {final.value}: {mission.reason}")
    rospy.spin()


if __name__ == "__main__":
    main()
