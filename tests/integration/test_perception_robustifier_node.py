"""Node test of the three robustifiers (not the perception test): synthetic raw
detections go in, and the true positives, their ids, counts, positions, approach
points and markers come out. rostest erazem_tests perception_robustifier_node.test
starts robustifiers.launch; this test is the map and the detectors."""

import math
import time

import numpy as np
import pytest

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from support import wait_until

pytestmark = pytest.mark.integration

CLEARANCE = 0.22  # config/robustifier_*.yaml approach_clearance


def room_map():
    """nav_msgs/OccupancyGrid of a 4 x 4 m room (origin (-2, -2), 0.05 m) with walls 0.1 m thick."""
    from nav_msgs.msg import OccupancyGrid as GridMsg

    data = np.zeros((80, 80), dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    msg = GridMsg()
    msg.header.frame_id = "map"
    msg.info.resolution = 0.05
    msg.info.width = msg.info.height = 80
    msg.info.origin.position.x = msg.info.origin.position.y = -2.0
    msg.info.origin.orientation.w = 1.0
    msg.data = data.ravel().tolist()
    return msg, OccupancyGrid(data, 0.05, -2.0, -2.0)


def detection(kind, det_id, xyz, approach_xy, color="", label="", frame="map"):
    from erazem_msgs.msg import ObjectDetection

    msg = ObjectDetection(id=det_id, type=kind, color=color, face_label=label, detection_count=1)
    msg.header.frame_id = frame
    msg.object_pose.position.x, msg.object_pose.position.y, msg.object_pose.position.z = xyz
    msg.object_pose.orientation.w = 1.0
    yaw = math.atan2(xyz[1] - approach_xy[1], xyz[0] - approach_xy[0])
    msg.approaching_point_pose.position.x, msg.approaching_point_pose.position.y = approach_xy
    msg.approaching_point_pose.orientation.z = math.sin(yaw / 2.0)
    msg.approaching_point_pose.orientation.w = math.cos(yaw / 2.0)
    return msg


def test_robustifiers_turn_raw_detections_into_stable_true_positives(ros_node):
    import rospy
    from nav_msgs.msg import OccupancyGrid as GridMsg
    from rosgraph_msgs.msg import Clock
    from visualization_msgs.msg import Marker, MarkerArray

    from erazem_msgs.msg import ObjectDetection

    clock = rospy.Publisher("/clock", Clock, queue_size=1)
    sim_time = [1.0]

    def tick():
        sim_time[0] += 0.1
        clock.publish(Clock(clock=rospy.Time.from_sec(sim_time[0])))

    map_msg, grid = room_map()
    map_pub = rospy.Publisher("/map", GridMsg, queue_size=1, latch=True)
    map_pub.publish(map_msg)
    out = {kind: [] for kind in ("face", "ring", "cylinder")}
    markers = {}
    subs = [
        rospy.Subscriber(f"/{kind}_detections", ObjectDetection, out[kind].append, queue_size=200)
        for kind in out
    ]
    candidates = []
    subs.append(rospy.Subscriber("/face_candidates", ObjectDetection, candidates.append, queue_size=200))
    subs += [
        rospy.Subscriber(f"/markers/{kind}s", MarkerArray, lambda m, k=kind: markers.__setitem__(k, m))
        for kind in out
    ]
    raw = {kind: rospy.Publisher(f"/{kind}_detections_raw", ObjectDetection, queue_size=200) for kind in out}
    assert wait_until(lambda: all(p.get_num_connections() > 0 for p in raw.values()), 60.0), (
        "robustifier nodes did not subscribe to the raw topics"
    )
    assert wait_until(lambda: map_pub.get_num_connections() >= 3, 20.0), (
        "robustifiers did not subscribe to /map"
    )
    assert wait_until(lambda: all(s.get_num_connections() > 0 for s in subs), 20.0), "no robustifier output"

    rng = np.random.default_rng(11)
    face_truth = np.array([0.5, 1.88, 0.35])  # on the north wall, seen from the south
    ring_truth = np.array([-1.82, 0.0, 0.8])  # by the west wall
    cyl_truth = np.array([0.8, -0.8, 0.225])
    n = 0

    def send(kind, msg):
        nonlocal n
        n += 1
        raw[kind].publish(msg)
        tick()

    for i in range(10):
        p = face_truth + rng.normal(0.0, 0.015, 3)
        label = "woman_2" if i != 4 else "woman_6"  # one wrong recognition
        send("face", detection("face", f"raw-{n}", p, (p[0], p[1] - 0.6), label=label))
        p = ring_truth + rng.normal(0.0, 0.015, 3)
        # the ring detector's approach point sits 0.1 m from the wall: too close for the robot
        colour = "blue" if i % 3 else "green"
        send("ring", detection("ring", f"raw-{n}", p, (-1.85, 0.0), color=colour))
        p = cyl_truth + rng.normal(0.0, 0.01, 3)
        send("cylinder", detection("cylinder", f"raw-{n}", p, (p[0] + 0.6, p[1]), color="red"))
        if i == 5:
            # outlier 0.5 m off along the ray, a bad frame, a NaN, the wrong type: all must be survived
            send(
                "face",
                detection("face", "raw-out", face_truth - [0.0, 0.5, 0.0], (0.5, 0.78), label="woman_2"),
            )
            send("face", detection("face", "raw-odom", face_truth, (0.5, 1.28), frame="odom"))
            send("ring", detection("ring", "raw-nan", (float("nan"), 0.0, 0.8), (0.0, 0.0)))
            send("cylinder", detection("ring", "raw-type", cyl_truth, (0.0, 0.0)))
        time.sleep(0.05)  # wall time: sim time only moves when tick() publishes /clock
    # a false positive seen twice (threshold is 4) must never come out
    for _ in range(2):
        send("cylinder", detection("cylinder", f"raw-{n}", (-1.0, 1.0, 0.2), (-0.4, 1.0), color="green"))
    # a face glimpsed twice is no true positive, but a candidate the brain may look at
    glimpsed = np.array([-1.0, 1.88, 0.35])
    since = len(candidates)  # earlier candidates may include woman_2's face before it was trusted
    for _ in range(2):
        send("face", detection("face", f"raw-{n}", glimpsed, (-1.0, 1.28), label="woman_3"))
    for _ in range(30):  # 3 sim s: the 2 s re-send timer sends the candidates
        tick()
        time.sleep(0.05)  # wall time: sim time only moves when tick() publishes /clock

    assert wait_until(lambda: all(len(out[k]) >= 7 for k in out), 20.0), {k: len(v) for k, v in out.items()}
    for kind, truth in (("face", face_truth), ("ring", ring_truth), ("cylinder", cyl_truth)):
        ids = {m.id for m in out[kind]}
        assert ids == {f"{kind}-1"}, f"{kind}: expected one stable id, got {ids}"
        counts = [m.detection_count for m in out[kind]]
        assert counts[0] == 4 and max(counts) == 10 and counts == sorted(counts), f"{kind}: counts {counts}"
        last = out[kind][-1]
        pos = np.array(
            [last.object_pose.position.x, last.object_pose.position.y, last.object_pose.position.z]
        )
        assert np.linalg.norm(pos - truth) < 0.02, f"{kind}: {pos} vs truth {truth}"
        ax, ay = last.approaching_point_pose.position.x, last.approaching_point_pose.position.y
        assert grid.is_free(ax, ay) and grid.has_room(ax, ay, CLEARANCE), (
            f"{kind}: approach ({ax}, {ay}) has no room"
        )
        assert last.type == kind and last.header.frame_id == "map"
    assert out["face"][-1].face_label == "woman_2"
    assert wait_until(lambda: candidates[since:], 10.0), "no /face_candidates"
    candidates = candidates[since:]

    def near(m, xyz):
        return math.hypot(m.object_pose.position.x - xyz[0], m.object_pose.position.y - xyz[1]) < 0.1

    assert not [m for m in candidates if near(m, face_truth)], "a true positive is no candidate"
    glimpses = {m.id: m for m in candidates if near(m, glimpsed)}
    assert len(glimpses) == 1, f"the glimpsed face is one candidate, got {sorted(glimpses)}"
    (glimpse,) = glimpses.values()
    assert glimpse.id.startswith("face-candidate-") and glimpse.detection_count == 2
    assert glimpse.face_label == "woman_3" and glimpse.type == "face"
    assert (glimpse.object_pose.position.x, glimpse.object_pose.position.y) == pytest.approx((-1.0, 1.88))
    assert glimpse.approaching_point_pose.position.y == pytest.approx(1.28, abs=0.03)
    face_ap = out["face"][-1].approaching_point_pose.position
    assert face_ap.x == pytest.approx(0.5, abs=0.03) and face_ap.y == pytest.approx(1.28, abs=0.03)
    assert out["ring"][-1].color == "blue"
    assert out["ring"][-1].approaching_point_pose.position.x > -1.9 + CLEARANCE - 0.03  # pushed off the wall
    assert out["cylinder"][-1].color == "red"

    assert wait_until(lambda: all(k in markers for k in out), 10.0), sorted(markers)
    faces = markers["face"].markers
    types = {(m.ns, m.type) for m in faces}
    assert ("faces", Marker.SPHERE) in types and ("face_approach", Marker.ARROW) in types
    text = [m.text for m in faces if m.type == Marker.TEXT_VIEW_FACING]
    assert text == ["face-1 woman_2 x10"]
    cyl = [m for m in markers["cylinder"].markers if m.ns == "cylinders"]
    assert len(cyl) == 1 and cyl[0].type == Marker.CYLINDER and cyl[0].color.r > 0.8 and cyl[0].color.g < 0.2
    for sub in subs:
        sub.unregister()
