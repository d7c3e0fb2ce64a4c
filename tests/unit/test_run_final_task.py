"""tools/run_final_task.py: the run's bag is left indexed and named run.bag, also after rosbag was killed."""

import importlib.util

import pytest
import rosbag
from std_msgs.msg import String

from support import REPO_ROOT


def load_tool():
    spec = importlib.util.spec_from_file_location("run_final_task", REPO_ROOT / "tools" / "run_final_task.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_bag_rosbag_left_active_is_indexed_and_named_run_bag(tmp_path):
    active = tmp_path / "run.bag.active"
    with rosbag.Bag(str(active), "w") as bag:
        for text in ("FINDING_GARGAMEL", "DONE"):
            bag.write("/brain/state", String(text))
    load_tool().close_bag(tmp_path / "run.bag")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.bag"]
    with rosbag.Bag(str(tmp_path / "run.bag")) as bag:
        assert [m.data for _, m, _ in bag.read_messages(["/brain/state"])] == ["FINDING_GARGAMEL", "DONE"]


def test_a_closed_bag_is_left_as_it_is(tmp_path):
    with rosbag.Bag(str(tmp_path / "run.bag"), "w") as bag:
        bag.write("/brain/state", String("DONE"))
    load_tool().close_bag(tmp_path / "run.bag")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.bag"]


def test_the_localisation_error_is_measured_against_the_truth_at_each_estimates_stamp():
    """The robot drives 0.25 m/s along x; the estimate is exactly 1 cm to its left at stamps
    between the 30 Hz truth samples. Against the truth interpolated there the error is 1 cm
    (against the sample after each stamp it would read up to 1.3 cm)."""
    tool = load_tool()
    truth = [(t / 30.0, 0.25 * t / 30.0, 0.0) for t in range(300)]
    estimate = [(t, 0.25 * t, 0.01) for t in (0.51, 2.017, 5.5, 9.9)]
    errors = tool.localisation_errors(list(reversed(truth)), estimate)
    assert errors == [pytest.approx(0.01, abs=1e-6)] * 4
    assert tool.localisation_errors([], estimate) == [] and tool.localisation_errors(truth, []) == []


def test_a_runs_bag_gives_the_same_localisation_figures_as_its_summary(tmp_path):
    """tools/localisation_from_bag.py: the truth at 30 Hz, the estimate 2 cm off at 10 Hz."""
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry

    spec = importlib.util.spec_from_file_location(
        "from_bag", REPO_ROOT / "tools" / "localisation_from_bag.py"
    )
    from_bag = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(from_bag)
    with rosbag.Bag(str(tmp_path / "run.bag"), "w") as bag:
        for i in range(90):
            truth = Odometry()
            truth.header.stamp = rospy.Time.from_sec(i / 30.0)
            truth.pose.pose.position.x = 0.3 * i / 30.0
            bag.write("/sim/ground_truth", truth, truth.header.stamp)
        for i in range(1, 28):
            estimate = PoseWithCovarianceStamped()
            estimate.header.stamp = rospy.Time.from_sec(0.105 * i)
            estimate.pose.pose.position.x = 0.3 * 0.105 * i
            estimate.pose.pose.position.y = -0.02
            bag.write("/amcl_pose", estimate, estimate.header.stamp)
    figures = from_bag.error_figures(tmp_path / "run.bag")
    assert figures["mean"] == pytest.approx(0.02, abs=1e-3) and figures["max"] == pytest.approx(
        0.02, abs=1e-3
    )
    assert figures["samples"] == 27 and "interpolated" in figures["measure"]
    with rosbag.Bag(str(tmp_path / "empty.bag"), "w"):
        pass
    with pytest.raises(ValueError, match="no /amcl_pose or no /sim/ground_truth"):
        from_bag.error_figures(tmp_path / "empty.bag")


def test_a_launch_arg_replaces_the_option_it_names_instead_of_colliding_with_it():
    """A sweep's fault passes speech:=audio and mumble_probability:=0.3 as --launch-arg; both are
    also options of their own (--speech, --mumble), given twice to roslaunch before."""
    tool = load_tool()
    args = tool.argparse.Namespace(
        gui=False,
        real_time_factor=0.0,
        mumble=0.0,
        seed=3,
        camera_width=640,
        camera_height=480,
        time_limit=900.0,
        speech="text",
        speech_snr=20.0,
        launch_arg=["speech:=audio", "mumble_probability:=0.3"],
    )
    launch = tool.mission_launch_args(args)
    assert launch["speech"] == "audio" and launch["mumble_probability"] == "0.3"
    assert launch["seed"] == 3 and launch["speech_snr_db"] == 20.0
