"""Faces from photographs: the robot is driven (cmd_vel, noise on, 640 x 480) through the photo
world (worlds/photos.yaml: six photographs of real people) past every face, with the face
detector (hybrid CNN + dlib recogniser, dlib throttled in its worker process) and the face
robustifier running; every face must become one robustified face that carries its person's
label, and no single detection may name someone else for long.

map -> odom comes from the ground truth (a perfect localiser), as in test_face_detector_drive.
rostest erazem_tests face_photos_drive.test starts sim.launch, face_detector.launch and
robustifiers.launch.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np
import pytest
from test_face_detector_drive import ROUTE, GroundTruthLocaliser, drive

from support import Nodes, wait_until

pytestmark = pytest.mark.integration

START = ROUTE[0]
PHOTO_ROUTE = [stop for i, stop in enumerate(ROUTE) if i != 1]  # stop 1 looks at the default world's woman_6
MATCH_RADIUS_M = 0.5


def test_every_photographed_face_is_robustified_with_its_label(ros_node):
    from erazem_msgs.msg import ObjectDetection
    from erazem_world.loader import load_world

    rospy = ros_node
    world = load_world("photos")
    faces = {p.id: p for p in world.people}
    sim, detector = Nodes("/pybullet_bridge"), Nodes("/face_detector")
    robustifiers = Nodes("/robustifier_faces", "/robustifier_rings", "/robustifier_cylinders")
    localiser = GroundTruthLocaliser(rospy)
    raw, robust = [], {}
    subs = [
        rospy.Subscriber("/face_detections_raw", ObjectDetection, raw.append, queue_size=200),
        rospy.Subscriber(
            "/face_detections", ObjectDetection, lambda m: robust.__setitem__(m.id, m), queue_size=100
        ),
    ]
    assert wait_until(lambda: localiser.truth is not None, 90.0), f"no ground truth:\n{sim.log_tail()}"
    at = localiser.truth
    assert np.hypot(at[0] - START[0], at[1] - START[1]) < 0.05, (
        f"the .test file's start_pose is not {START}: {at}"
    )
    ready = wait_until(lambda: "recogniser (" in detector.log_text(), 300.0)
    assert ready, f"face detector did not start:\n{detector.log_tail()}"
    assert detector.alive(), detector.log_tail()

    started = time.monotonic()
    drive(rospy, localiser, PHOTO_ROUTE, lambda: None)
    rospy.sleep(3.0)  # the last crops embedded and the robustifier's re-send
    wall_s = time.monotonic() - started
    for sub in subs:
        sub.unregister()
    assert detector.alive(), detector.log_tail()
    assert robustifiers.alive(), robustifiers.log_tail()

    def nearest(msg):
        position = np.array(
            [msg.object_pose.position.x, msg.object_pose.position.y, msg.object_pose.position.z]
        )
        p = min(faces.values(), key=lambda p: np.linalg.norm(position - [p.x, p.y, p.z]))
        return p.id if np.linalg.norm(position - [p.x, p.y, p.z]) <= MATCH_RADIUS_M else None

    raw_labels = {pid: Counter() for pid in faces}
    for msg in raw:
        pid = nearest(msg)
        if pid is not None:
            raw_labels[pid][msg.face_label] += 1
    objects = {pid: [] for pid in faces}
    strays = []
    for msg in robust.values():
        pid = nearest(msg)
        (objects[pid] if pid is not None else strays).append(msg)
    report = "\n".join(
        [f"drive {wall_s:.0f} s wall, {len(raw)} raw detections, {len(robust)} robustified faces"]
        + [
            f"{pid}: robustified {[m.face_label for m in objects[pid]]}, raw labels {dict(raw_labels[pid])}"
            for pid in faces
        ]
    )
    print(report)
    assert not strays, f"robustified faces far from every face: {[m.id for m in strays]}\n{report}"
    for pid in faces:
        assert len(objects[pid]) == 1, f"{pid}: {len(objects[pid])} robustified faces\n{report}"
        assert objects[pid][0].face_label == pid, (
            f"{pid} robustified as {objects[pid][0].face_label}\n{report}"
        )
        named = {label: n for label, n in raw_labels[pid].items() if label != "unknown"}
        assert named.get(pid, 0) >= 0.9 * sum(named.values()), f"{pid} often named as another\n{report}"
