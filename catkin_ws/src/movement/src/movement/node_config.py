"""The movement node's own wiring settings (config/movement.yaml documents each)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NodeConfig:
    """Frames, waits and rates of nodes/movement.py (the tasks' settings are TaskConfig)."""

    global_frame: str = "map"
    odom_frame: str = "odom"
    base_frame: str = "base_footprint"
    move_base_wait_s: float = 30.0
    arm_joint_tolerance_rad: float = 0.05
    arm_motion_s: float = 2.0
    queue_publish_rate_hz: float = 1.0
    start_pose_wait_s: float = 20.0
