"""The map_server node serves generated and hand-made map_server maps with ROS map_server's values.

Expected grids are computed here from the PGM bytes and map_server's documented
rule (p = (255 - v) / 255, or v / 255 with negate; p > occupied_thresh -> 100,
p < free_thresh -> 0, else -1; image row 0 is the top of the map), not with the
node's own loader.
"""

# harness-timeout: 90

import sys
from pathlib import Path

import numpy as np
import pytest

from harness import REPO_ROOT, wait_until

pytestmark = pytest.mark.integration

NODE = REPO_ROOT / "catkin_ws/src/navigation/nodes/map_server.py"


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


def start_server(ros_master, name: str, params: dict, topic: str):
    argv = [sys.executable, str(NODE), f"__name:={name}", f"map:={topic}", f"map_metadata:={topic}_metadata"]
    argv += [f"_{key}:={value}" for key, value in params.items()]
    return ros_master.run_node(argv, name)


def receive(rospy, topic: str, msg_type, process, timeout_s: float = 30.0):
    got = []
    sub = rospy.Subscriber(topic, msg_type, got.append)
    ok = wait_until(lambda: got or not process.alive(), timeout_s)
    sub.unregister()
    assert ok and got, f"nothing on {topic}; node log:\n{process.log_tail()}"
    return got[0]


def test_generated_world_map_served_as_map_server_reads_it(ros_master, ros_node):
    from nav_msgs.msg import MapMetaData, OccupancyGrid

    proc = start_server(ros_master, "map_server_world", {"world": "default", "frame_id": "map"}, "/map")
    msg = receive(ros_node, "/map", OccupancyGrid, proc)
    meta = receive(ros_node, "/map_metadata", MapMetaData, proc)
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


def test_hand_made_negated_map_served_as_map_server_reads_it(ros_master, ros_node, tmp_path):
    from nav_msgs.msg import OccupancyGrid

    rng = np.random.default_rng(5)
    pixels = rng.choice(
        np.array([0, 30, 49, 50, 51, 120, 165, 166, 200, 230, 254, 255], np.uint8), size=(37, 53)
    )
    pgm = tmp_path / "hand.pgm"
    pgm.write_bytes(b"P5\n# drawn by hand\n53 37\n255\n" + pixels.tobytes())
    yaml_path = tmp_path / "hand.yaml"
    yaml_path.write_text(
        "image: hand.pgm\nresolution: 0.1\norigin: [1.5, -2.0, 0.0]\nnegate: 1\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    proc = start_server(
        ros_master, "map_server_hand", {"map_file": str(yaml_path), "frame_id": "map"}, "/map_hand"
    )
    msg = receive(ros_node, "/map_hand", OccupancyGrid, proc)
    data = np.array(msg.data, np.int8).reshape(37, 53)
    expected = expected_grid(pixels, True, 0.65, 0.196)
    assert np.array_equal(data, expected)
    assert (expected == 100).sum() > 100 and (expected == 0).sum() > 100 and (expected == -1).sum() > 100
    assert msg.info.resolution == pytest.approx(0.1)
    assert (msg.info.origin.position.x, msg.info.origin.position.y) == pytest.approx((1.5, -2.0))


def test_missing_map_file_is_named_and_node_exits_non_zero(ros_master, tmp_path):
    missing = tmp_path / "no_such_map.yaml"
    proc = start_server(ros_master, "map_server_missing", {"map_file": str(missing)}, "/map_missing")
    assert wait_until(lambda: not proc.alive(), 30.0), "map_server kept running without its map"
    assert proc.popen.returncode != 0
    assert str(missing) in proc.log_tail()
