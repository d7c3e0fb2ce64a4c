#!/usr/bin/env python3
"""brain: the match-maker's automaton (brain.automaton) wired to ROS.

Trusted objects from the robustifiers fill the memory; movement tasks go to
the movement controller (/movement, erazem_msgs/MovementTask); questions go
out on /greeter/say and answers come in on /speech/heard, with /speech/manual
(prompts on /brain/manual_prompt) as the operator's fallback; the woman's
picture goes to /brain/shown_image; each state goes to /brain/state (latched)
and state and memory to ~memory_file, from which a brain respawned by roslaunch
resumes (brain.progress). What each task call decides is brain.body's; this
node gives it its ROS ports. Parameters: config/brain.yaml.
"""

from __future__ import annotations

from pathlib import Path

import rospy
import tf2_ros
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String

from brain.automaton import Mission, MissionConfig, State
from brain.body import BodyConfig, MovementGoal, RobotBody
from brain.dialogue import Heard
from brain.memory import GalleryPerson, Memory
from brain.progress import progress_data, save_progress, start_or_resume
from erazem_geometry.camera import PinholeCamera
from erazem_msgs.msg import MovementTaskAction, MovementTaskGoal, ObjectDetection
from erazem_msgs.srv import ForgetObject
from erazem_ros import node as ros
from erazem_ros.actions import SimpleActionClient, wait_for_goal
from erazem_ros.params import load_config
from erazem_world.gallery import gallery_attributes
from movement.arm_points import ArmPointConfig
from movement.view_points import ViewConfig


class RosBody(RobotBody):
    """RobotBody's ports on ROS: topics in and out, tf, the /movement action, the forget services."""

    def __init__(self, memory: Memory, config: BodyConfig, arm: ArmPointConfig) -> None:
        super().__init__(memory, config, arm)
        self.tf = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf)
        self.say_pub = rospy.Publisher("/greeter/say", String, queue_size=10)
        self.image_pub = rospy.Publisher("/brain/shown_image", Image, queue_size=1, latch=True)
        self.prompt_pub = rospy.Publisher("/brain/manual_prompt", String, queue_size=1, latch=True)
        for topic in ("/face_detections", "/ring_detections", "/cylinder_detections"):
            rospy.Subscriber(topic, ObjectDetection, self.on_detection, queue_size=50)
        for topic in rospy.get_param("~glimpse_topics"):
            rospy.Subscriber(topic, ObjectDetection, self.on_glimpse, queue_size=50)
        for topic in rospy.get_param("~confirm_topics"):
            rospy.Subscriber(topic, ObjectDetection, self.on_raw_detection, queue_size=50)
        rospy.Subscriber("/speech/heard", String, lambda m: self.replies.put(Heard(m.data)), queue_size=10)
        rospy.Subscriber(  # what the listener heard with low confidence (speech:=audio)
            "/speech/heard_unsure", String, lambda m: self.replies.put(Heard(m.data, False)), queue_size=10
        )
        rospy.Subscriber("/speech/manual", String, lambda m: self.typed.put(m.data), queue_size=10)
        rospy.Subscriber("/map", OccupancyGridMsg, self.on_map, queue_size=1)
        self.movement = SimpleActionClient("/movement", MovementTaskAction)
        if not self.movement.wait_for_server(rospy.Duration(config.server_timeout_s)):
            raise RuntimeError("brain: the movement controller (/movement) did not come up")
        # A brain that roslaunch respawned finds its predecessor's tasks still queued, ahead of its own
        # (on gen_2 a 15-goal wander ran 240 s before the approach to the woman): cancel them.
        self.movement.cancel_goals_at_and_before_time(rospy.Time.now())

    # ---- subscriptions (detections are taken by RobotBody.on_detection & co.) ---------------
    def on_map(self, msg: OccupancyGridMsg) -> None:
        grid = ros.grid_from_msg("brain", msg)  # None, with a warning, for an unusable map
        self.grid = self.grid if grid is None else grid

    # ---- RobotBody's ports ------------------------------------------------------------------
    def now(self) -> float:
        return rospy.get_time()

    def stopping(self) -> bool:
        return rospy.is_shutdown()

    def sleep(self, seconds: float) -> None:
        rospy.sleep(seconds)

    def log(self, text: str, warn: bool = False) -> None:
        (rospy.logwarn if warn else rospy.loginfo)(text)

    def robot_pose(self) -> tuple[float, float, float]:
        try:
            return ros.lookup_pose2d(self.tf, "map", "base_footprint", 1.0)
        except tf2_ros.TransformException as exc:
            rospy.logwarn_throttle(5.0, f"brain: no robot pose ({exc}); using the map origin")
            return (0.0, 0.0, 0.0)

    def pose_at(self, stamp: float) -> tuple[float, float, float] | None:
        for at in (rospy.Time.from_sec(stamp), None):  # then the latest, for a stamp tf is not at yet
            try:
                return ros.lookup_pose2d(self.tf, "map", "base_footprint", 0.0, at)
            except tf2_ros.TransformException:
                continue
        return None

    def send_task(self, goal: MovementGoal) -> None:
        target = ros.pose_stamped("map", rospy.Time.now(), *goal.pose)
        target.pose.position.z = goal.z
        task = MovementTaskGoal(kind=goal.kind, target=target, placement="end", label=goal.label)
        self.movement.send_goal(task)

    def task_ended(self, timeout_s: float) -> bool:
        return wait_for_goal(self.movement, rospy.Duration(timeout_s))

    def task_result(self) -> tuple[bool, str] | None:
        result = self.movement.get_result()
        return None if result is None else (result.success, result.reason)

    def cancel_task(self) -> None:
        self.movement.cancel_goal()

    def controller_up(self) -> bool:
        return self.movement.action_client.status_sub.get_num_connections() > 0

    def wait_for_controller(self, timeout_s: float) -> bool:
        return self.movement.wait_for_server(rospy.Duration(timeout_s))

    def say(self, text: str) -> None:
        self.say_pub.publish(String(text))

    def publish_image(self, image: Image | None) -> None:
        self.image_pub.publish(image or Image())

    def publish_prompt(self, prompt: str) -> None:
        self.prompt_pub.publish(String(prompt))

    def call_forget(self, service: str, object_id: str) -> tuple[bool, str]:
        try:
            rospy.wait_for_service(service, 2.0)
            return True, rospy.ServiceProxy(service, ForgetObject)(object_id).message
        except (rospy.ROSException, rospy.ServiceException) as exc:
            return False, str(exc)

    def camera_view(self) -> ViewConfig | None:
        """The camera's mount (tf) and vertical view (camera_info)."""
        try:
            mount = self.tf.lookup_transform(
                "base_footprint", "camera_depth_optical_frame", rospy.Time(0), rospy.Duration(1.0)
            ).transform.translation
            info = rospy.wait_for_message("/camera/depth/camera_info", CameraInfo, timeout=2.0)
        except (tf2_ros.TransformException, rospy.ROSException) as exc:
            rospy.logwarn(f"brain: camera mount or view unknown ({exc}); assuming the Kinect's")
            return None
        return ViewConfig(mount.z, mount.x, 0.5 * PinholeCamera.from_camera_info(info).vertical_fov)

    def published_topics(self) -> set[str]:
        return {name for name, _ in rospy.get_published_topics()}


def main() -> None:
    rospy.init_node("brain")
    params = rospy.get_param("~")  # config/brain.yaml and the launch file's world, memory_file
    memory = Memory([GalleryPerson(*entry) for entry in gallery_attributes(params["world"])])
    state_pub = rospy.Publisher("/brain/state", String, queue_size=10, latch=True)
    arm = load_config(ArmPointConfig, params.get("arm_points", {}))
    body = RosBody(memory, load_config(BodyConfig, params), arm)
    memory_file, run_id = str(params.get("memory_file", "")), str(rospy.get_param("/run_id", ""))

    def on_state(state: State, reason: str) -> None:
        rospy.loginfo(f"brain: {state.value}: {reason}")
        state_pub.publish(String(state.value))
        if memory_file:
            save_progress(Path(memory_file), progress_data(mission, memory, run_id, body.stats.counts()))

    mission = Mission(body, load_config(MissionConfig, params), on_state=on_state)
    try:
        start_from = str(params.get("start_from", ""))
        resumed, why = start_or_resume(mission, memory, body.stats, memory_file, run_id, start_from)
    except ValueError as exc:
        rospy.logfatal(f"brain: {exc}")
        raise SystemExit(2) from exc
    body.log(why, warn=resumed)  # a respawned brain goes on where the killed one was
    body.wait_for_publishers(list(params["perception_topics"]), float(params["perception_timeout_s"]))
    rospy.sleep(float(params["start_delay_s"]))
    final = mission.run()
    rospy.loginfo(f"brain: mission ended in {final.value}: {mission.reason}")
    rospy.spin()


if __name__ == "__main__":
    main()
