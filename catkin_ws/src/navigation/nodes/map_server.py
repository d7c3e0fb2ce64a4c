#!/usr/bin/env python3
"""map_server: serve a static map as latched /map and /map_metadata, like ROS's map_server.

Parameters: ~map_file (a map_server YAML) or ~world (a world name or path: its
map is generated first when missing or stale, the "we mapped it beforehand"
step; ~resolution picks the cell size, 0 = the standard 5 cm), and ~frame_id.
~shift_x, ~shift_y (m) and ~turn_deg serve the map displaced against the world (the
fault `map_shifted`: a map as imperfect as a surveyed one; erazem_geometry.grid.displaced).
sim.launch runs it twice: /map at 5 cm and /localisation_map at 2.5 cm. A bad or missing file is logged with its name and the
node exits non-zero.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import rospy
from geometry_msgs.msg import Quaternion
from nav_msgs.msg import MapMetaData, OccupancyGrid

from erazem_geometry.grid import displaced
from erazem_geometry.transforms import quaternion_from_yaw
from erazem_world import WorldError, load_world
from erazem_world.maps import MAP_RESOLUTION_M, ensure_map
from erazem_world.world import WORLDS_DIR
from navigation.map_io import MapFileError, load_map_yaml

REPO_ROOT = WORLDS_DIR.parent


def _resolve(map_file: str) -> Path:
    """A relative ~map_file is taken from the working directory, else from the repository root."""
    path = Path(map_file)
    if path.is_absolute() or path.exists():
        return path
    return REPO_ROOT / path


def _map_message(grid, stamp: rospy.Time) -> OccupancyGrid:
    msg = OccupancyGrid()
    msg.header.frame_id = grid.frame_id
    msg.header.stamp = stamp
    info = msg.info
    info.map_load_time = stamp
    info.resolution = grid.resolution
    info.width, info.height = grid.width, grid.height
    info.origin.position.x, info.origin.position.y = grid.origin_x, grid.origin_y
    info.origin.orientation = Quaternion(*quaternion_from_yaw(grid.origin_yaw))
    msg.data = grid.data.reshape(-1).tolist()
    return msg


def main() -> int:
    rospy.init_node("map_server")
    map_file = str(rospy.get_param("~map_file", ""))
    world = str(rospy.get_param("~world", ""))
    frame_id = str(rospy.get_param("~frame_id", "map"))
    resolution = float(rospy.get_param("~resolution", 0.0)) or MAP_RESOLUTION_M
    if bool(map_file) == bool(world):
        rospy.logerr(
            "map_server: set exactly one of ~map_file (a map_server YAML) or ~world (a world name/path)"
        )
        return 2
    try:
        path = ensure_map(load_world(world), resolution=resolution) if world else _resolve(map_file)
        grid = load_map_yaml(path, frame_id)
    except (MapFileError, WorldError, OSError, ValueError) as exc:
        rospy.logerr(f"map_server: cannot load the map: {exc}")
        return 1
    shift = (float(rospy.get_param("~shift_x", 0.0)), float(rospy.get_param("~shift_y", 0.0)))
    turn_deg = float(rospy.get_param("~turn_deg", 0.0))
    if shift != (0.0, 0.0) or turn_deg != 0.0:
        grid = displaced(grid, *shift, math.radians(turn_deg))
        rospy.logwarn(
            f"map_server: serving the map displaced against the world by ({shift[0]:+.3f}, "
            f"{shift[1]:+.3f}) m and {turn_deg:+.2f} deg about its centre (a fault)"
        )
    msg = _map_message(grid, rospy.Time.now())
    map_pub = rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True)
    meta_pub = rospy.Publisher("map_metadata", MapMetaData, queue_size=1, latch=True)
    meta_pub.publish(msg.info)
    map_pub.publish(msg)
    rospy.loginfo(
        f"map_server: serving {path} ({grid.width} x {grid.height} cells at {grid.resolution} m) in {frame_id!r}"
    )
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
