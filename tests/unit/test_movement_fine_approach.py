"""Fine approach on a simulated unicycle (the bridge's speed and acceleration limits),
plus the task runner's localise turn and approach retries on the same fake robot."""

import math

import numpy as np
import pytest

from erazem_geometry.grid import OccupancyGrid
from movement.exploration import ExplorationConfig, detection_weights
from movement.fine_approach import FineApproach, FineApproachConfig, line_blocked_reason
from movement.task_queue import Outcome, Task
from movement.tasks import ArmPoses, TaskConfig, TaskRunner
from movement.wander import WanderPlan

CONFIG = FineApproachConfig()
PHYSICS_DT = 1.0 / 120.0
CONTROL_EVERY = 6  # 20 Hz


class Unicycle:
    """Base with |v| <= 0.5, |w| <= 2, accelerations 1.0 m/s^2 and 4.0 rad/s^2 (bridge.yaml)."""

    def __init__(self, x, y, yaw, stuck=False):
        self.x, self.y, self.yaw = x, y, yaw
        self.v = self.w = 0.0
        self.stuck = stuck

    def step(self, v_cmd, w_cmd, dt):
        v_cmd, w_cmd = np.clip(v_cmd, -0.5, 0.5), np.clip(w_cmd, -2.0, 2.0)
        self.v += np.clip(v_cmd - self.v, -1.0 * dt, 1.0 * dt)
        self.w += np.clip(w_cmd - self.w, -4.0 * dt, 4.0 * dt)
        if self.stuck:
            return
        self.yaw = math.remainder(self.yaw + self.w * dt, math.tau)
        self.x += self.v * math.cos(self.yaw) * dt
        self.y += self.v * math.sin(self.yaw) * dt

    @property
    def pose(self):
        return self.x, self.y, self.yaw


def drive(robot, goal, config=CONFIG, limit_s=60.0):
    t = 0.0
    controller = FineApproach(goal, config, t)
    command = controller.step(robot.pose, t)
    while not command.finished and t < limit_s:
        for _ in range(CONTROL_EVERY):
            robot.step(command.linear, command.angular, PHYSICS_DT)
            t += PHYSICS_DT
        command = controller.step(robot.pose, t)
    for _ in range(120):  # the base brakes after the last command
        robot.step(0.0, 0.0, PHYSICS_DT)
    return command, t


def test_reaches_within_2_cm_and_2_deg_from_many_starts():
    rng = np.random.default_rng(11)
    errors, times = [], []
    for _ in range(60):
        distance = rng.uniform(0.0, 0.8)
        bearing = rng.uniform(-math.pi, math.pi)
        robot = Unicycle(
            distance * math.cos(bearing), distance * math.sin(bearing), rng.uniform(-math.pi, math.pi)
        )
        goal = (0.0, 0.0, rng.uniform(-math.pi, math.pi))
        command, t = drive(robot, goal)
        assert command.success, command.reason
        position = math.hypot(robot.x - goal[0], robot.y - goal[1])
        yaw = abs(math.remainder(robot.yaw - goal[2], math.tau))
        errors.append((position, yaw))
        times.append(t)
    errors = np.array(errors)
    assert errors[:, 0].max() < 0.02, errors[:, 0].max()
    assert errors[:, 1].max() < math.radians(2.0), math.degrees(errors[:, 1].max())
    assert max(times) < CONFIG.timeout_s


def test_a_goal_just_behind_is_reached_backwards_without_turning_round():
    robot = Unicycle(0.0, 0.0, 0.0)
    command, _ = drive(robot, (-0.08, 0.0, 0.0))
    assert command.success, command.reason
    assert abs(robot.yaw) < math.radians(2.0)
    assert abs(robot.x + 0.08) < 0.02


def test_the_step_back_from_a_toss_point_reverses_along_its_line_without_turning_round():
    """Facing the well 0.35 m ahead, back to the approach point 0.3 m behind (facing the well):
    no swing round (it stands beside the well), and quicker than two half turns."""
    robot = Unicycle(0.0, 0.0, 0.0)
    yaws = []
    controller = FineApproach((-0.3, 0.0, 0.0), CONFIG, 0.0)
    t, command = 0.0, controller.step(robot.pose, 0.0)
    while not command.finished and t < 30.0:
        for _ in range(CONTROL_EVERY):
            robot.step(command.linear, command.angular, PHYSICS_DT)
            t += PHYSICS_DT
        yaws.append(abs(robot.yaw))
        command = controller.step(robot.pose, t)
    assert command.success, command.reason
    assert max(yaws) < math.radians(10.0) and abs(robot.x + 0.3) < 0.02
    assert t < 2 * math.pi / CONFIG.max_angular_rps, f"{t:.1f} s"


def test_a_robot_that_cannot_move_reports_no_progress_before_the_time_out():
    robot = Unicycle(0.0, 0.0, 0.0, stuck=True)
    command, t = drive(robot, (0.5, 0.3, 1.0))
    assert command.finished and not command.success
    assert "no progress" in command.reason
    assert t < CONFIG.timeout_s


def test_the_time_out_ends_a_slow_approach_with_a_reason():
    slow = FineApproachConfig(max_linear_mps=0.03, timeout_s=3.0, no_progress_window_s=10.0)
    robot = Unicycle(0.0, 0.0, 0.0)
    command, t = drive(robot, (1.0, 0.0, 0.0), slow)
    assert not command.success and "timed out" in command.reason
    assert 3.0 <= t < 3.5


def open_room():
    data = np.zeros((60, 60), dtype=np.int8)  # 3 x 3 m, origin (0, 0)
    data[:, 0] = data[:, -1] = data[0, :] = data[-1, :] = 100
    data[28:32, 40:44] = 100  # a 0.2 m box at about (2.1, 1.5)
    return OccupancyGrid(data, 0.05)


def test_the_line_check_refuses_walls_and_wells_and_passes_a_clear_line():
    grid = open_room()
    wells = [(1.0, 2.2)]
    assert line_blocked_reason(grid, wells, (0.5, 1.5), (1.5, 1.5), CONFIG) is None
    assert "wall" in line_blocked_reason(grid, wells, (0.5, 1.5), (2.5, 1.5), CONFIG)
    reason = line_blocked_reason(grid, wells, (0.5, 1.95), (1.5, 1.95), CONFIG)
    assert "well at (1.00, 2.20)" in reason
    # 0.33 m beside the well's centre: 3 cm to spare
    assert line_blocked_reason(None, wells, (0.5, 1.87), (1.5, 1.87), CONFIG) is None


class FakeRobot:
    """The task runner's Robot on the unicycle; navigate fails a given number of times."""

    def __init__(self, nav_failures=0, localiser_from_s=0.0, sd=0.03, sure_after_turning=math.inf):
        self.localiser_from_s = localiser_from_s  # no localiser pose before this time
        self.sd = sd  # the localiser's position sd ...
        self.sure_after_turning = sure_after_turning  # ... until the robot has turned this much (rad)
        self.turned = 0.0
        self.unsure_on_the_way = 0  # navigate calls during which the localiser becomes unsure
        self.base = Unicycle(1.0, 1.0, 0.3)
        self.t = 0.0
        self.cmd = (0.0, 0.0)
        self.nav_failures = nav_failures
        self.nav_calls = 0
        self.hook: bool | None = False  # the hook switch's reading (None: no switch)
        self.ring_in_reach = True  # the reach pose hangs a ring on the hook
        self.arm_poses: list[list[float]] = []

    def now(self):
        return self.t

    def sleep(self, seconds):
        for _ in range(max(1, round(seconds / PHYSICS_DT))):
            self.base.step(*self.cmd, PHYSICS_DT)
            self.t += PHYSICS_DT
            self.turned += abs(self.cmd[1]) * PHYSICS_DT
        if self.turned >= self.sure_after_turning:
            self.sd = 0.03

    def pose(self):
        return self.base.pose if self.t >= self.localiser_from_s else None

    def odom_yaw(self):
        return self.base.yaw

    def pose_sd(self):
        return self.sd

    def drive(self, linear, angular):
        self.cmd = (linear, angular)

    def stop(self):
        self.cmd = (0.0, 0.0)

    def navigate(self, goal, timeout_s, should_stop):
        self.nav_calls += 1
        if self.unsure_on_the_way > 0:  # kidnapped on the way: the localiser re-spreads
            self.unsure_on_the_way -= 1
            self.sd, self.turned = 0.4, 0.0
        self.sleep(1.0)
        if should_stop() is not None:
            return False, f"move_base goal cancelled: {should_stop()}"
        if self.nav_calls <= self.nav_failures:
            return False, "no progress towards the goal"
        self.base.x, self.base.y, self.base.yaw = goal
        return True, "reached"

    def move_arm(self, positions, timeout_s, should_stop):
        self.arm_poses.append(list(positions))
        if self.hook is not None and positions == ARM.poses["reach_ring_right"]:
            self.hook = self.hook or self.ring_in_reach
        if self.hook is not None and positions == ARM.poses["drop_ring"]:
            self.hook = False
        return True, ""

    def hook_loaded(self):
        return self.hook

    def grid(self):
        return open_room()

    def wells(self):
        return []


ARM = ArmPoses.from_dict(
    {
        "joint_names": ["a"],
        "poses": {
            n: [float(i)]
            for i, n in enumerate(
                ["home", "toss_coin", "reach_ring_right", "hold_ring", "drop_ring", "offer_ring"]
            )
        },
        "toss_reach_m": {"toss_coin": 0.35},
        "ring_reach_m": {"reach_ring_right": 0.35},
    }
)


def runner(robot, config: TaskConfig | None = None, exploration: ExplorationConfig | None = None):
    config = config or TaskConfig()
    return TaskRunner(
        robot, config, CONFIG, ARM, WanderPlan([(1.5, 1.5, 0.0), (0.6, 0.6, 1.0)]), exploration=exploration
    )


def test_without_wander_from_here_the_first_tour_order_stands():
    run = runner(FakeRobot(), TaskConfig(look_around_from_pass=1, wander_from_here=False))
    stop = iter([None, None, None, "cancelled"])
    run.run(Task("wander"), lambda: next(stop, "cancelled"), lambda *a: None)
    assert run.wander.done == {0}


LOOK_FROM_SECOND_PASS = TaskConfig(look_around_from_pass=1)  # movement.yaml's: planned turns, then full ones


def never():
    return None


def test_localise_turns_once_on_odometry():
    robot = FakeRobot()
    outcome = runner(robot).run(Task("localise"), never, lambda *a: None)
    assert outcome.success, outcome.reason
    assert 2 * math.pi / 0.8 < robot.t < TaskConfig().localise_timeout_s


def test_localise_waits_for_the_localisers_first_estimate_before_turning():
    robot = FakeRobot(localiser_from_s=4.0)
    yaw_before = robot.base.yaw
    outcome = runner(robot).run(Task("localise"), never, lambda *a: None)
    assert outcome.success, outcome.reason
    assert 4.0 + 2 * math.pi / 0.8 < robot.t  # the whole turn came after the first estimate
    assert math.remainder(robot.base.yaw - yaw_before, math.tau) == pytest.approx(0.0, abs=0.15)


def test_localise_without_a_localiser_fails_without_turning():
    robot = FakeRobot(localiser_from_s=math.inf)
    yaw_before = robot.base.yaw
    outcome = runner(robot).run(Task("localise"), never, lambda *a: None)
    assert not outcome.success and "no localiser pose" in outcome.reason
    assert TaskConfig().localiser_wait_s <= robot.t < TaskConfig().localiser_wait_s + 1.0
    assert robot.base.yaw == yaw_before


@pytest.mark.parametrize("failures, success, moved", [(2, True, False), (4, False, True)])
def test_approach_retries_three_times_then_asks_to_move_to_the_end(failures, success, moved):
    robot = FakeRobot(nav_failures=failures)
    reports = []
    outcome = runner(robot).run(Task("approach", (1.5, 1.5, 0.0)), never, lambda s, r: reports.append((s, r)))
    assert outcome.success == success and outcome.move_to_end == moved
    assert outcome.retries == min(failures, 3)
    assert [r for _, r in reports] == list(range(1, min(failures, 3) + 1))
    assert all("no progress" in s for s, _ in reports)


def test_a_wander_goes_first_where_there_is_most_to_find():
    """From (1.0, 1.0) goal 1 (0.6, 0.6) is nearer, but goal 0 in the room's middle is the one to
    look at 71 % of the walls from (detection_weights): the search tour goes there first."""
    robot = FakeRobot()
    weights = detection_weights(robot.grid(), [(1.5, 1.5), (0.6, 0.6)], (1.0, 1.0), ExplorationConfig())
    assert weights[0] > 2.0 * weights[1]
    run = runner(robot, LOOK_FROM_SECOND_PASS)
    stop = iter([None, None, None, "cancelled"])
    run.run(Task("wander"), lambda: next(stop, "cancelled"), lambda *a: None)
    assert run.wander.done == {0}


def test_fine_approach_task_reaches_and_refuses_through_a_wall():
    robot = FakeRobot()
    run = runner(robot)
    outcome = run.run(Task("fine_approach", (1.3, 1.2, 1.0)), never, lambda *a: None)
    assert outcome.success, outcome.reason
    assert math.hypot(robot.base.x - 1.3, robot.base.y - 1.2) < 0.03
    refused = run.run(Task("fine_approach", (2.6, 1.5, 0.0)), never, lambda *a: None)
    assert not refused.success and refused.reason.startswith("refused")


def test_a_cancelled_wander_resumes_with_the_goals_left():
    robot = FakeRobot()  # at (1.0, 1.0): goal 1 (0.6, 0.6) is nearer than goal 0 (1.5, 1.5)
    run = runner(robot, LOOK_FROM_SECOND_PASS, ExplorationConfig(tour_for="length"))
    stop = iter([None, None, None, "cancelled"])
    outcome = run.run(Task("wander"), lambda: next(stop, "cancelled"), lambda *a: None)
    assert outcome.cancelled and not outcome.success
    assert run.wander.done == {1}, "the tour starts where the robot stands"
    outcome = run.run(Task("wander"), never, lambda *a: None)
    assert outcome.success and outcome.reason == "visited 1 goals"
    assert list(run.wander.remaining()) == [(0, (1.5, 1.5, 0.0)), (1, (0.6, 0.6, 1.0))]


def test_wander_turns_through_each_goals_planned_look_around_on_the_first_pass():
    robot = FakeRobot()
    plan = WanderPlan(
        [(1.5, 1.5, 0.0, 1.2), (0.6, 0.6, 1.0, 0.0)]
    )  # 1.2 rad at the first, none at the second
    tasks = TaskRunner(robot, LOOK_FROM_SECOND_PASS, CONFIG, ARM, plan)
    began = robot.t
    assert tasks.run(Task("wander"), never, lambda *a: None).success
    turn_s = 1.2 / TaskConfig().look_around_angular_rps
    assert turn_s <= robot.t - began < 2 * 1.5 + turn_s + 0.5, "the planned turn and the drives, no full turn"
    assert robot.cmd == (0.0, 0.0)


def test_wander_looks_around_at_each_goal_from_the_second_pass_on():
    robot = FakeRobot()
    tasks = runner(robot, LOOK_FROM_SECOND_PASS)
    turn_s = 2 * math.pi / TaskConfig().look_around_angular_rps
    began = robot.t
    assert tasks.run(Task("wander"), never, lambda *a: None).success
    first = robot.t - began
    assert first < 2 * 1.5, "the first pass only drives to the goals (1 s each here)"
    began = robot.t
    assert tasks.run(Task("wander"), never, lambda *a: None).success
    second = robot.t - began
    assert 2 * (1.0 + turn_s) <= second < 2 * (1.5 + turn_s), "a full slow turn at each goal"
    assert robot.cmd == (0.0, 0.0), "it stands still after turning"


def test_a_run_that_ends_for_a_stop_is_reported_as_such():
    outcome = runner(FakeRobot()).run(Task("localise"), lambda: "preempted", lambda *a: None)
    assert outcome == Outcome(False, "preempted", preempted=True)


def test_an_unsure_localiser_gets_a_whole_turn_on_the_spot_before_the_drive():
    robot = FakeRobot(sd=0.4, sure_after_turning=math.pi)
    reports = []
    outcome = runner(robot).run(Task("approach", (1.5, 1.5, 0.0)), never, lambda s, r: reports.append(s))
    assert outcome.success, outcome.reason
    assert robot.nav_calls == 1, "one turn, then the drive"
    assert 2 * math.pi <= robot.turned < 2 * math.pi + 0.1, "a whole turn, though sure after half of it"
    assert reports == ["localiser unsure (position sd 0.40 m): turning on the spot (1/2)"]


def test_a_drive_on_which_the_localiser_becomes_unsure_is_stopped_turned_and_sent_again():
    robot = FakeRobot(sure_after_turning=1.0)
    robot.unsure_on_the_way = 1
    reports = []
    outcome = runner(robot).run(Task("wander"), never, lambda s, r: reports.append(s))
    assert outcome.success and outcome.reason == "visited 2 goals"
    assert robot.nav_calls == 3, "the first goal was sent again after the turn"
    assert any(s.startswith("localiser unsure (position sd 0.40 m)") for s in reports)


def test_a_localiser_that_stays_unsure_gets_two_turns_then_the_robot_drives_on():
    robot = FakeRobot(sd=0.4)
    outcome = runner(robot).run(Task("approach", (1.5, 1.5, 0.0)), never, lambda *a: None)
    assert outcome.success and robot.nav_calls == 1
    assert robot.turned == pytest.approx(2 * 2 * math.pi, abs=0.1), "two full turns, no more"
    off = TaskRunner(FakeRobot(sd=0.4), TaskConfig(relocalise_sd_m=0.0), CONFIG, ARM, WanderPlan([]))
    assert off.run(Task("approach", (1.5, 1.5, 0.0)), never, lambda *a: None).success
    assert off.robot.turned == 0.0


def test_a_pick_succeeds_only_when_the_hook_switch_reads_loaded_and_a_drop_when_it_reads_empty():
    robot = FakeRobot()
    run = runner(robot)
    picked = run.run(Task("pick_ring"), never, lambda *a: None)
    assert picked.success and "the hook reads loaded" in picked.reason, picked.reason
    assert robot.arm_poses[-1] == ARM.poses["hold_ring"]
    dropped = run.run(Task("drop_ring"), never, lambda *a: None)
    assert dropped.success and "the hook reads empty" in dropped.reason, dropped.reason
    assert robot.hook is False and robot.arm_poses[-1] == ARM.poses["home"]


def test_a_missed_ring_fails_the_pick_and_sends_the_arm_home():
    robot = FakeRobot()
    robot.ring_in_reach = False
    t0 = robot.t
    outcome = runner(robot).run(Task("pick_ring"), never, lambda *a: None)
    assert not outcome.success and outcome.reason.startswith("missed the ring: the hook is empty"), (
        outcome.reason
    )
    assert robot.arm_poses[-1] == ARM.poses["home"]
    # the reach pose held arm_hold_s, then at most hook_check_s waiting for the switch
    assert robot.t - t0 <= TaskConfig().arm_hold_s + TaskConfig().hook_check_s + 0.1


def test_without_a_hook_switch_a_pick_fails_and_says_so():
    robot = FakeRobot()
    robot.hook = None
    outcome = runner(robot).run(Task("pick_ring"), never, lambda *a: None)
    assert not outcome.success and "no /arm/hook_loaded reading" in outcome.reason, outcome.reason
    assert "hook_check_s 0" in outcome.reason, "the reason says how to run an arm without a switch"


def test_an_arm_without_a_switch_is_trusted_when_hook_check_s_is_0():
    robot = FakeRobot()
    robot.hook = None
    run = TaskRunner(robot, TaskConfig(hook_check_s=0.0), CONFIG, ARM, WanderPlan([]))
    picked = run.run(Task("pick_ring"), never, lambda *a: None)
    assert picked.success and "no hook switch to check" in picked.reason, picked.reason
    assert robot.arm_poses[-1] == ARM.poses["hold_ring"]
    assert run.run(Task("drop_ring"), never, lambda *a: None).success


def test_a_ring_still_on_the_hook_after_a_drop_fails_the_drop():
    robot = FakeRobot()
    run = runner(robot)
    assert run.run(Task("pick_ring"), never, lambda *a: None).success
    robot.move_arm = lambda positions, timeout_s, should_stop: (True, "")  # the ring sticks
    outcome = run.run(Task("drop_ring"), never, lambda *a: None)
    assert not outcome.success and "still on the hook" in outcome.reason, outcome.reason


def test_a_ring_is_offered_held_out_ahead_and_taken_back_and_not_without_one_on_the_hook():
    robot = FakeRobot()
    run = runner(robot)
    assert run.run(Task("pick_ring"), never, lambda *a: None).success
    offered = run.run(Task("offer_ring"), never, lambda *a: None)
    assert offered.success, offered.reason
    assert robot.arm_poses[-2:] == [ARM.poses["offer_ring"], ARM.poses["hold_ring"]]
    assert robot.hook is True, "the ring stays on the hook until she says yes"
    empty = FakeRobot()
    empty.hook = False
    outcome = runner(empty).run(Task("offer_ring"), never, lambda *a: None)
    assert not outcome.success and "no ring to offer" in outcome.reason, outcome.reason
    assert empty.arm_poses == [], "the arm is not held out with nothing on it"


@pytest.mark.parametrize("skip_seen, drives", [(True, 0), (False, 2)])
def test_a_wander_does_not_drive_to_goals_whose_walls_the_camera_already_looked_at(skip_seen, drives):
    """Full turns at both goals (as on the way, or while talking) leave nothing for them: with
    skip_seen the wander passes both without driving; without, it drives to both."""
    robot = FakeRobot()
    run = runner(robot, TaskConfig(look_around_from_pass=1, skip_seen=skip_seen))
    for x, y, _ in run.wander.goals:
        robot.base.x, robot.base.y = x, y
        assert run.run(Task("localise"), never, lambda *a: None).success  # a full turn, watched
    outcome = run.run(Task("wander"), never, lambda *a: None)
    assert outcome.success and robot.nav_calls == drives
    assert ("passed 2 already looked at" in outcome.reason) == skip_seen


class PlannedLater(FakeRobot):
    """A robot whose controller plans its tour on a loaded machine: the goals come at `ready_s`."""

    def __init__(self, plan: WanderPlan, ready_s: float):
        super().__init__()
        self.plan, self.ready_s = plan, ready_s

    def sleep(self, seconds):
        super().sleep(seconds)
        if self.plan.planning and self.t >= self.ready_s:
            self.plan.set_goals([(1.5, 1.5, 0.0)])
            self.plan.planning = False


@pytest.mark.parametrize("ready_s", [5.0, 200.0])
def test_a_wander_waits_for_the_tour_being_planned_however_long_it_takes(ready_s):
    plan = WanderPlan()
    plan.planning = True
    robot = PlannedLater(plan, ready_s)
    reports = []
    outcome = TaskRunner(robot, TaskConfig(exploration_wait_s=60.0), CONFIG, ARM, plan).run(
        Task("wander"), never, lambda status, _: reports.append(status)
    )
    assert outcome.success and plan.done == {0}, outcome.reason
    assert robot.t >= ready_s and reports[0] == "waiting for the exploration goals (planning the tour)"


def test_a_wander_without_a_map_fails_after_exploration_wait_s_with_the_reason():
    plan = WanderPlan()
    robot = FakeRobot()
    outcome = TaskRunner(robot, TaskConfig(exploration_wait_s=20.0), CONFIG, ARM, plan).run(
        Task("wander"), never, lambda *a: None
    )
    assert not outcome.success and "no exploration goals within 20 s" in outcome.reason
    assert 20.0 <= robot.t < 21.0
