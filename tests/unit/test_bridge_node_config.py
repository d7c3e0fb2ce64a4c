"""The bridge node's parameters, its command inbox, camera latency and the messages of one frame."""

import math
import queue
import threading
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from erazem_geometry.camera import PinholeCamera
from erazem_ros.params import ParameterError, load_config
from pybullet_bridge.faults import FaultConfig
from pybullet_bridge.inbox import CHANGE, Inbox, apply_change, apply_command
from pybullet_bridge.kinect import ScanConfig
from pybullet_bridge.node_config import BridgeConfig
from pybullet_bridge.ros_messages import camera_msgs
from pybullet_bridge.runtime import CameraLatency, DelayedAnswers

BRIDGE_YAML = yaml.safe_load(open("catkin_ws/src/pybullet_bridge/config/bridge.yaml"))


def test_bridge_yaml_with_the_launch_overrides_fills_the_config():
    launch = {
        "world": "bridge_room",
        "noise": False,
        "camera_width": 320,
        "real_time_factor": 1,
        "speech": "audio",
    }
    config = load_config(BridgeConfig, {**BRIDGE_YAML, **launch})
    assert config.seed == BRIDGE_YAML["seed"] and config.real_time_factor == 1.0
    assert config.faults() == FaultConfig()
    assert config.effective_depth_offset() == 0.0, "a noise-free simulation has no depth stamp offset"
    sim = config.sim_params()
    assert sim["kinect"]["width"] == 320 and sim["kinect"]["height"] == BRIDGE_YAML["sim"]["kinect"]["height"]
    pose, twist = config.odometry_covariances()
    assert len(pose) == 36 and pose[0] == BRIDGE_YAML["odom_pose_covariance"][0] and pose[7] == pose[0]


def test_a_missing_or_mistyped_bridge_parameter_names_itself():
    params = dict(BRIDGE_YAML)
    del params["seed"]
    with pytest.raises(ParameterError, match=r"~seed \(an integer\) is not set"):
        load_config(BridgeConfig, params)
    with pytest.raises(ParameterError, match="~speech must be one of 'text', 'audio'"):
        load_config(BridgeConfig, {**BRIDGE_YAML, "speech": "mime"})


def test_a_world_change_runs_in_the_loop_and_answers_the_waiting_service():
    inbox, events = Inbox(change_timeout_s=5.0), []
    answer = []
    caller = threading.Thread(
        target=lambda: answer.append(inbox.request_change("/sim/x", "moved", lambda x: f"moved to {x}", 3))
    )
    caller.start()
    handled = []
    while not handled:
        inbox.drain(
            lambda kind, msg: handled.append(apply_command(None, None, kind, msg, events.append)), None
        )
    caller.join(5.0)
    assert handled == [(True, "moved to 3")]
    assert answer == [(True, "moved to 3")]
    assert events == [{"event": "moved", "text": "moved to 3"}]


def test_a_refused_world_change_is_answered_with_its_reason_and_no_event():
    def refuse():
        raise ValueError("inside a wall")

    reply: queue.Queue = queue.Queue()
    events = []
    request = SimpleNamespace(service="/sim/x", event="moved", change=refuse, args=(), reply=reply)
    assert apply_change(request, events.append) == (False, "inside a wall")
    assert reply.get_nowait() == (False, "inside a wall") and events == []
    done, text = apply_command(None, None, CHANGE, request, events.append)
    assert not done and text == "refused /sim/x: inside a wall"


def test_a_world_change_the_loop_never_takes_times_out():
    assert Inbox(change_timeout_s=0.01).request_change("/sim/x", "e", lambda: "")[0] is False


def test_a_bad_command_goes_to_on_bad_and_the_next_one_still_runs():
    sim = SimpleNamespace(commands=[], command_velocity=lambda v, w: sim.commands.append((v, w)))
    inbox, bad = Inbox(1.0), []
    twist = lambda v, w: SimpleNamespace(linear=SimpleNamespace(x=v), angular=SimpleNamespace(z=w))  # noqa: E731
    inbox.put("cmd_vel", twist(math.nan, 0.0))
    inbox.put("cmd_vel", twist(0.2, 0.1))
    inbox.drain(
        lambda kind, msg: apply_command(sim, None, kind, msg, None),
        lambda kind, e: bad.append((kind, str(e))),
    )
    assert sim.commands == [(0.2, 0.1)]
    assert bad == [("cmd_vel", "/cmd_vel with non-finite values (nan, 0.0)")]


def test_what_a_person_is_asked_is_an_event_and_the_answer_comes_later():
    sim = SimpleNamespace(time=4.0, say=lambda text: ("anna", "red"))
    answers, events = DelayedAnswers(0.5), []
    assert apply_command(sim, answers, "say", SimpleNamespace(data="colour?"), events.append) is None
    assert events == [{"event": "heard", "text": "colour?"}]
    assert answers.due(4.4) == [] and answers.due(4.5) == [("anna", "red")]


def test_camera_latency_publishes_each_frame_latency_after_its_capture():
    camera = CameraLatency(0.1)
    assert not camera.pending and not camera.ready(0.0)
    camera.capture(1.0)
    assert camera.pending and not camera.ready(1.05) and camera.ready(1.1)
    assert camera.take() == 1.0 and not camera.pending


def test_one_frame_gives_images_info_and_scan_stamped_with_the_depth_offset():
    camera = PinholeCamera.from_fov(8, 6, math.radians(60.0))
    frame = SimpleNamespace(rgb=np.zeros((6, 8, 3), np.uint8), depth=np.full((6, 8), 2.0, np.float32))
    msgs = camera_msgs(frame, camera, 10.0, ScanConfig(band_rows=2), 3.0, -0.5, None)
    assert list(msgs) == ["rgb", "rgb_info", "depth", "depth_info", "scan"]
    assert msgs["rgb"].header.frame_id == "camera_rgb_optical_frame" and msgs["rgb"].encoding == "rgb8"
    assert msgs["rgb"].header.stamp.to_sec() == 3.0 and msgs["depth"].header.stamp.to_sec() == 2.5
    assert (
        msgs["depth"].encoding == "32FC1"
        and msgs["depth_info"].header.frame_id == "camera_depth_optical_frame"
    )
    early = camera_msgs(frame, camera, 10.0, ScanConfig(band_rows=2), 0.2, -0.5, 1)
    assert early["depth"].header.stamp.to_sec() == 0.0 and "cloud" in early
