"""The map_server node serves generated and hand-made map_server maps with ROS map_server's values.

rostest erazem_tests map_server.test starts four servers: the default world's
generated map on /map, the same at 2.5 cm on /localisation_map (as sim.launch), the hand-made negated map tests/worlds/hand_negated.yaml on
/map_hand, and one whose map file does not exist. Expected grids are computed here
from the PGM bytes and map_server's documented rule (p = (255 - v) / 255, or v / 255
with negate; p > occupied_thresh -> 100, p < free_thresh -> 0, else -1; image row 0
is the top of the map), not with the node's own loader.
"""

from pathlib import Path

import numpy as np
import pytest

from support import REPO_ROOT, NodeLog, exit_code, node_alive, wait_until

pytestmark = pytest.mark.integration

HAND_MAP = REPO_ROOT / "tests/worlds/hand_negated.pgm"
MISSING_MAP = REPO_ROOT / "tests/worlds/no_such_map.yaml"


def read_pgm(path: Path) -> np.ndarray:
    """A binary P5 PGM with maxval 255, parsed by hand (comments allowed in the header)."""
    raw = path.read_bytes()
    fields, pos = [], 0
    while len(fields) < 4:
        while raw[pos : pos + 1].isspace():
            pos += 1
        if raw[pos : pos + 1] == b"#":
            pos = raw.index(b"\n", pos) + 1
            continue
        end = pos
        while not raw[end : end + 1].isspace():
            end += 1
        fields.append(raw[pos:end].decode())
        pos = end
    assert fields[0] == "P5" and fields[3] == "255"
    width, height = int(fields[1]), int(fields[2])
    pixels = np.frombuffer(raw[pos + 1 : pos + 1 + width * height], np.uint8)
    return pixels.reshape(height, width)


def expected_grid(pixels: np.ndarray, negate: bool, occupied: float, free: float) -> np.ndarray:
    expected = np.full(pixels.shape, -1, np.int8)
    for (row, col), v in np.ndenumerate(pixels):
        p = v / 255.0 if negate else (255 - int(v)) / 255.0
        if p > occupied:
            expected[row, col] = 100
        elif p < free:
            expected[row, col] = 0
    return expected[::-1]


def receive(rospy, topic: str, msg_type, node: str, timeout_s: float = 30.0):
    got = []
    sub = rospy.Subscriber(topic, msg_type, got.append)
    ok = wait_until(lambda: bool(got), timeout_s)
    sub.unregister()
    assert ok, f"nothing on {topic}; node log:\n{NodeLog(node).tail()}"
    return got[0]


def test_generated_world_map_served_as_map_server_reads_it(ros_node):
    from nav_msgs.msg import MapMetaData, OccupancyGrid

    msg = receive(ros_node, "/map", OccupancyGrid, "/map_server_world")
    meta = receive(ros_node, "/map_metadata", MapMetaData, "/map_server_world")
    pixels = read_pgm(REPO_ROOT / "maps/default.pgm")
    assert (msg.info.height, msg.info.width) == pixels.shape
    data = np.array(msg.data, np.int8).reshape(pixels.shape)
    assert np.array_equal(data, expected_grid(pixels, False, 0.65, 0.196))
    assert msg.header.frame_id == "map"
    assert msg.info.resolution == pytest.approx(0.05)
    spec_origin = [
        float(v)
        for v in (REPO_ROOT / "maps/default.yaml").read_text().split("origin: [")[1].split("]")[0].split(",")
    ]
    assert msg.info.origin.position.x == pytest.approx(spec_origin[0])
    assert msg.info.origin.position.y == pytest.approx(spec_origin[1])
    assert (meta.width, meta.height, meta.resolution) == (
        msg.info.width,
        msg.info.height,
        msg.info.resolution,
    )
    assert set(np.unique(data)) == {-1, 0, 100}


def test_the_localisers_finer_map_is_served_beside_it(ros_node):
    from nav_msgs.msg import OccupancyGrid

    msg = receive(ros_node, "/localisation_map", OccupancyGrid, "/map_server_localisation")
    pixels = read_pgm(REPO_ROOT / "maps/default_25mm.pgm")
    assert (msg.info.height, msg.info.width) == pixels.shape
    assert msg.info.resolution == pytest.approx(0.025)
    data = np.array(msg.data, np.int8).reshape(pixels.shape)
    assert np.array_equal(data, expected_grid(pixels, False, 0.65, 0.196))
    coarse = read_pgm(REPO_ROOT / "maps/default.pgm")
    assert 3.5 < (pixels == 0).sum() / (coarse == 0).sum() < 4.5, "the same walls at twice the detail"


def test_hand_made_negated_map_served_as_map_server_reads_it(ros_node):
    from nav_msgs.msg import OccupancyGrid

    pixels = read_pgm(HAND_MAP)
    msg = receive(ros_node, "/map_hand", OccupancyGrid, "/map_server_hand")
    data = np.array(msg.data, np.int8).reshape(pixels.shape)
    expected = expected_grid(pixels, True, 0.65, 0.196)
    assert np.array_equal(data, expected)
    assert (expected == 100).sum() > 100 and (expected == 0).sum() > 100 and (expected == -1).sum() > 100
    assert msg.info.resolution == pytest.approx(0.1)
    assert (msg.info.origin.position.x, msg.info.origin.position.y) == pytest.approx((1.5, -2.0))


def test_missing_map_file_is_named_and_node_exits_non_zero(ros_node):
    assert not MISSING_MAP.exists()
    log = NodeLog("/map_server_missing")
    assert wait_until(lambda: f"{MISSING_MAP.name}: map file not found" in log, 30.0), log.tail()
    assert wait_until(lambda: exit_code("/map_server_missing") is not None, 30.0), "map_server kept running"
    assert exit_code("/map_server_missing") != 0
    assert not node_alive("/map_server_missing")
    assert node_alive("/map_server_world"), "the good server must keep running"
