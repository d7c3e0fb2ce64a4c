"""Bridge bookkeeping: schedules, start pose parameter, config parsing, meshes."""

import copy
import time

import numpy as np
import pytest
import yaml

from pybullet_bridge.meshes import picture_quad, torus
from pybullet_bridge.runtime import (
    DelayedAnswers,
    RealTimePacer,
    Schedule,
    loop_summary,
    parse_start_pose,
    sim_params_with_overrides,
)
from pybullet_bridge.simulator import SimConfig


def test_schedule_rate_in_sim_time():
    schedule = Schedule(30.0)
    due = sum(schedule.due(i / 120.0) for i in range(1, 1201))
    assert due == 300


def test_launch_overrides_reach_the_kinect_and_hearing_with_the_config_files_types():
    sim = yaml.safe_load(open("catkin_ws/src/pybullet_bridge/config/bridge.yaml"))["sim"]
    before = copy.deepcopy(sim)
    params = sim_params_with_overrides(sim, {"width": "320", "rate_hz": 5}, mumble_probability="0.5")
    assert params["kinect"]["width"] == 320 and isinstance(params["kinect"]["width"], int)
    assert params["kinect"]["rate_hz"] == 5.0 and isinstance(params["kinect"]["rate_hz"], float)
    assert params["kinect"]["height"] == sim["kinect"]["height"]
    assert params["hearing"]["mumble_probability"] == 0.5
    assert SimConfig.from_dict(params).kinect.width == 320
    untouched = sim_params_with_overrides(sim, {})
    assert untouched == sim and untouched is not sim
    assert sim == before, "the config read from bridge.yaml is not changed"


def test_answers_are_heard_their_delay_after_the_question_in_the_order_asked():
    answers = DelayedAnswers(0.5)
    answers.add(1.0, "gargamel", "dark")
    answers.add(1.2, "woman_a", "green")
    assert answers.due(1.49) == []
    assert answers.due(1.5) == [("gargamel", "dark")]
    assert answers.due(3.0) == [("woman_a", "green")]
    assert answers.due(4.0) == []


def test_the_loop_summary_says_where_the_wall_time_went():
    line = loop_summary(100, 20, 60.0, 30.0, render_wait_s=15.0, slept_s=3.0)
    assert "100 renders, 20 frames reused" in line
    assert "60.0 sim s in 30.0 wall s" in line and "50% for renders" in line and "10% for wall time" in line
    assert "0% for renders" in loop_summary(0, 0, 0.0, 0.0, 0.0, 0.0)


def test_start_pose_parameter():
    assert parse_start_pose("") is None
    pose = parse_start_pose("1.5 -0.5 3.14")
    assert (pose.x, pose.y, pose.yaw) == (1.5, -0.5, 3.14)
    assert parse_start_pose({"x": 1, "y": 2}).yaw == 0.0
    with pytest.raises(ValueError, match="start_pose"):
        parse_start_pose("1 2 3 4")


def test_config_file_parses_and_rejects_unknown_keys():
    values = yaml.safe_load(open("catkin_ws/src/pybullet_bridge/config/bridge.yaml"))["sim"]
    config = SimConfig.from_dict(values)
    assert config.kinect.width == 640 and len(config.lighting.lamps) == 3
    assert set(config.appearance.colours) == {"black", "white", "red", "green", "blue", "yellow"}
    with pytest.raises(ValueError, match="unknown DriveConfig"):
        SimConfig.from_dict({**values, "drive": {"wheels": 3}})


def test_torus_dimensions_and_axis():
    mesh = torus(0.07, 0.015)
    radial = np.hypot(mesh.vertices[:, 1], mesh.vertices[:, 2])
    assert radial.max() == pytest.approx(0.085, abs=1e-6)
    assert radial.min() == pytest.approx(0.055, abs=1e-3)
    assert np.abs(mesh.vertices[:, 0]).max() == pytest.approx(0.015, abs=1e-6)
    assert mesh.indices.max() < len(mesh.vertices)


def test_picture_quad_faces_plus_x():
    mesh = picture_quad(0.25)
    a, b, c = mesh.vertices[mesh.indices[0]]
    normal = np.cross(b - a, c - a)
    assert normal[0] > 0 and np.allclose(mesh.vertices[:, 0], 0.0)


def test_pacer_holds_the_real_time_factor():
    pacer = RealTimePacer(4.0)
    pacer.start(10.0)
    start = time.monotonic()
    pacer.wait(10.4)
    # 0.4 sim s at 4x is 0.1 wall s; the upper bound leaves room for a loaded CI machine
    assert 0.09 < time.monotonic() - start < 1.5
    unlimited = RealTimePacer(0.0)
    unlimited.start(0.0)
    start = time.monotonic()
    unlimited.wait(100.0)
    assert time.monotonic() - start < 0.5
