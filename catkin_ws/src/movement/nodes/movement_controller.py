#!/usr/bin/env python3
"""movement_controller: the movement controller's ROS side (package README: the interface for the brain).

/movement (actionlib ActionServer, erazem_msgs/MovementTask): each goal is one task
in movement.task_queue.TaskQueue, run one at a time by movement.tasks.TaskRunner in
a worker thread; cancelling a queued goal removes it, cancelling the running one
stops the robot. /movement/queue (latched JSON) shows the queue, /markers/exploration
the wander tour. This file only wires ROS to the library.
"""

from __future__ import annotations

import json
import threading

import actionlib
import rospy
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from erazem_msgs.msg import MovementTaskAction, MovementTaskFeedback, MovementTaskResult, ObjectDetection
from erazem_ros import node as ros
from erazem_ros.actions import GoalHandles
from erazem_ros.params import load_config, load_configs
from movement import controller_support as support
from movement.exploration import ExplorationConfig
from movement.fine_approach import FineApproachConfig
from movement.markers import exploration_markers
from movement.node_config import NodeConfig
from movement.task_queue import Outcome, Task, TaskQueue
from movement.tasks import ArmPoses, TaskConfig, TaskRunner
from movement.view_memory import ViewMemoryConfig
from movement.wander import WanderPlan


class RosRobot(support.RobotState, ros.MobileBase):
    """movement.tasks.Robot on ROS: the base (erazem_ros.node.MobileBase), the arm and its hook, /map, wells."""

    def __init__(self, config: NodeConfig, arm_names: tuple[str, ...]):
        support.RobotState.__init__(self, config.global_frame)
        frames = (config.global_frame, config.odom_frame, config.base_frame)
        ros.MobileBase.__init__(self, *frames, config.move_base_wait_s)
        self.config, self.arm_names = config, arm_names
        self.arm_pub = rospy.Publisher("arm_controller/command", JointTrajectory, queue_size=1)
        rospy.Subscriber(
            "joint_states", JointState, lambda m: self.set_joints(m.name, m.position), queue_size=5
        )
        rospy.Subscriber("arm/hook_loaded", Bool, lambda m: self.set_hook_loaded(m.data), queue_size=5)
        rospy.Subscriber("cylinder_detections", ObjectDetection, self.on_cylinder, queue_size=20)

    def on_cylinder(self, msg: ObjectDetection) -> None:
        position = msg.object_pose.position
        why = self.add_well(msg.id, msg.header.frame_id, position.x, position.y)
        if why:
            rospy.logwarn_throttle(10.0, "movement: cylinder %s %s ignored", msg.id, why)

    def move_arm(self, positions, timeout_s, should_stop):
        at_pose = self.arm_check(self.arm_names, positions, self.config.arm_joint_tolerance_rad)
        now = rospy.Time.now()
        self.arm_pub.publish(ros.joint_trajectory(self.arm_names, positions, self.config.arm_motion_s, now))
        if ros.poll_until(at_pose, timeout_s, should_stop):
            return True, ""
        return False, support.arm_missed(timeout_s, self.arm_error_rad)


class MovementNode:
    def __init__(self) -> None:
        configs = (NodeConfig, TaskConfig, FineApproachConfig, ViewMemoryConfig)
        params = ros.private_params("movement", *configs, extra=support.NODE_PARAMETER_GROUPS)
        self.config, task_config, fine, seen = load_configs(params, *configs)
        arm = ArmPoses.from_dict(params["arm"])
        self.robot = RosRobot(self.config, arm.joint_names)
        exploration = load_config(ExplorationConfig, params.get("exploration", {}))
        self.run_id = str(rospy.get_param("/run_id", ""))
        # respawned by roslaunch: go on with the tour the killed node saved, not from its first goal
        goals, saved = params.get("wander_goals", []), params.get("wander_plan")
        self.tour = support.Tour(goals, saved, self.run_id, exploration)
        if self.tour.resumed:
            rospy.logwarn(support.resumed_tour_note(self.tour.plan))
        self.tour.plan.on_change = self.save_wander_plan
        self.runner = TaskRunner(self.robot, task_config, fine, arm, self.tour.plan, exploration, seen)
        self.handles = GoalHandles()
        self.queue_pub = rospy.Publisher("movement/queue", String, queue_size=1, latch=True)
        self.marker_pub = rospy.Publisher("markers/exploration", MarkerArray, queue_size=1, latch=True)
        self.queue = TaskQueue(self.on_done, self.publish_queue)
        rospy.Subscriber("map", OccupancyGridMsg, self.on_map, queue_size=1)
        self.server = actionlib.ActionServer(
            "movement", MovementTaskAction, self.on_goal, self.on_cancel, False
        )
        self.server.start()
        rospy.Timer(rospy.Duration(1.0 / self.config.queue_publish_rate_hz), lambda _: self.publish_queue())
        threading.Thread(target=self.work, daemon=True).start()
        rospy.loginfo("movement: /movement ready")

    def on_map(self, msg: OccupancyGridMsg) -> None:
        grid = ros.grid_from_msg("movement", msg)
        if grid is not None:
            self.robot.set_grid(grid)
            if self.tour.plans_for_new_map():
                threading.Thread(target=self.plan_tour, daemon=True).start()
            else:
                self.publish_markers()

    def save_wander_plan(self, plan: WanderPlan) -> None:
        """Keep the tour and its progress on the parameter server (~wander_plan), for a respawn."""
        ros.save_private_param("movement", "wander_plan", plan.record(self.run_id))

    def plan_tour(self) -> None:
        """Exploration goals from the map, toured from where the localiser puts the robot."""
        grid = self.robot.grid()
        ros.poll_until(
            lambda: self.robot.pose() is not None, self.config.start_pose_wait_s, lambda: None, 0.2
        )
        try:
            count = self.tour.plan_from(grid, self.robot.pose())
        except ValueError as error:
            rospy.logerr("movement: no exploration goals: %s", error)
            return
        rospy.loginfo("movement: %d exploration goals", count)
        self.publish_markers()

    def publish_markers(self) -> None:
        plan = self.tour.plan
        self.marker_pub.publish(exploration_markers(plan.goals, plan.done, "map", rospy.Time.now()))

    def publish_queue(self) -> None:
        self.queue_pub.publish(String(json.dumps(self.queue.snapshot())))

    def on_goal(self, handle) -> None:
        goal = handle.get_goal()
        payload, placement, reason = support.goal_request(goal, self.config.global_frame)
        if reason is not None:
            rospy.logwarn("movement: rejected goal '%s': %s", goal.label, reason)
            return handle.set_rejected(MovementTaskResult(False, reason, 0), reason)
        task = self.handles.file(handle, lambda: self.queue.add(goal.kind, payload, goal.label, placement))
        rospy.loginfo("movement: queued %s #%d '%s' (%s)", goal.kind, task.task_id, goal.label, placement)

    def on_cancel(self, handle) -> None:
        for task_id in self.handles.task_ids_of(handle.get_goal_id().id):
            self.queue.cancel(task_id)

    def on_done(self, task: Task, outcome: Outcome) -> None:
        rospy.loginfo(f"movement: {task.kind} #{task.task_id} ended: {outcome.success} {outcome.reason}")
        result = MovementTaskResult(outcome.success, outcome.reason, outcome.retries)
        self.handles.close(task.task_id, support.goal_closing(outcome), result, outcome.reason)

    def report(self, task: Task, status: str, retries: int) -> None:
        """Feedback on the task's goal (its retries, its current goal), and the log."""
        rospy.loginfo("movement: %s #%d: %s", task.kind, task.task_id, status)
        self.handles.feedback(task.task_id, MovementTaskFeedback(status, retries))

    def on_task_error(self, error: str) -> None:
        rospy.logerr("movement: %s", error)
        self.robot.stop()

    def work(self) -> None:
        """Run the queue's tasks one by one until shutdown; one bad task never ends the loop."""
        worker = support.TaskWorker(
            self.queue, self.runner, self.handles, self.report, self.on_task_error, self.publish_markers
        )
        while not rospy.is_shutdown():
            worker.run_next(wait_s=0.2)


if __name__ == "__main__":
    rospy.init_node("movement")
    MovementNode()
    rospy.spin()
