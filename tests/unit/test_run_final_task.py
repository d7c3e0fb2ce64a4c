"""tools/run_final_task.py: the run's bag is left indexed and named run.bag, also after rosbag was killed."""

import importlib.util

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
