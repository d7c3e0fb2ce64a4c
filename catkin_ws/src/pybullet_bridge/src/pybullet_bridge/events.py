"""What happens in the world, as /sim/events reports it (evaluation only).

`EventMonitor.update` is called every physics step with the true robot pose
and arm tip; it returns the events that became true in that step (rising
edges, so one coin toss is one event) and keeps track of the ring the arm holds.
A held ring is let go (`ring_dropped`) when the tip goes down below
`ring_release_height_m`; it then lies on the floor and cannot be picked again,
so a robot whose woman refused can fetch a ring of the next woman's colour.
A ring is delivered only when the robot offers it: it stands within reach of the
woman's face, facing her, and holds the arm out towards her (the tip at least
`offer_min_reach_m` nearer her face than the robot's centre, at least
`offer_min_height_m` up). Driving past a woman with the ring held over the robot's
side delivers nothing; of several women within reach only the one the tip is
nearest gets it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from erazem_world.world import World
from pybullet_bridge.people import HearingConfig, can_hear


@dataclass(frozen=True)
class EventConfig:
    """Event thresholds (config/bridge.yaml documents each)."""

    coin_horizontal_tolerance_m: float = 0.08
    coin_max_height_above_top_m: float = 0.30
    ring_pick_distance_m: float = 0.06
    ring_release_height_m: float = 0.3
    ring_floor_z_m: float = 0.015
    delivery_range_m: float = 1.0
    delivery_facing_tolerance_deg: float = 45.0
    offer_min_reach_m: float = 0.3
    offer_min_height_m: float = 0.45
    collision_debounce_s: float = 1.0


class EventMonitor:
    """Rising-edge detection of coin tosses, ring picks and deliveries, debounced collisions."""

    def __init__(self, world: World, config: EventConfig):
        self.world = world
        self.config = config
        self.ring_positions = [np.array([r.x, r.y, r.z]) for r in world.rings]
        self.held_ring: int | None = None
        self.dropped_rings: set[int] = set()
        self.delivered: set[tuple[int, str]] = set()
        self._over_cylinder: set[int] = set()
        self._last_collision_time = -math.inf
        self._last_collision_with: str | None = None
        self._delivery_hearing = HearingConfig(
            hearing_range_m=config.delivery_range_m, facing_tolerance_deg=config.delivery_facing_tolerance_deg
        )

    def update(self, now: float, robot_xy_yaw: tuple[float, float, float], tip_xyz: np.ndarray) -> list[dict]:
        """Events that happened at sim time `now`; tip_xyz is the arm tip in map."""
        events = self._coins(now, tip_xyz)
        events += self._release(now, tip_xyz)
        events += self._rings(now, tip_xyz)
        events += self._deliveries(now, robot_xy_yaw, tip_xyz)
        return events

    def collision(self, now: float, touching: str | None) -> list[dict]:
        """A collision event when the base touches something, at most once per debounce interval."""
        if touching is None:
            self._last_collision_with = None
            return []
        new_contact = touching != self._last_collision_with
        if new_contact or now - self._last_collision_time >= self.config.collision_debounce_s:
            self._last_collision_time, self._last_collision_with = now, touching
            return [{"event": "collision", "time": now, "with": touching}]
        return []

    def _coins(self, now: float, tip: np.ndarray) -> list[dict]:
        events = []
        for i, cyl in enumerate(self.world.cylinders):
            horizontal = math.hypot(tip[0] - cyl.x, tip[1] - cyl.y)
            height = tip[2] - cyl.height
            over = (
                horizontal <= self.config.coin_horizontal_tolerance_m
                and 0.0 < height <= self.config.coin_max_height_above_top_m
            )
            if over and i not in self._over_cylinder:
                events.append({"event": "coin_tossed", "time": now, "colour": cyl.colour})
                self._over_cylinder.add(i)
            elif not over:
                self._over_cylinder.discard(i)
        return events

    def _release(self, now: float, tip: np.ndarray) -> list[dict]:
        """Let the held ring go when the tip is lowered; it lands on the floor under the tip."""
        if self.held_ring is None or tip[2] >= self.config.ring_release_height_m:
            return []
        index, self.held_ring = self.held_ring, None
        self.dropped_rings.add(index)
        self.ring_positions[index] = np.array([tip[0], tip[1], self.config.ring_floor_z_m])
        return [{"event": "ring_dropped", "time": now, "colour": self.world.rings[index].colour}]

    def _rings(self, now: float, tip: np.ndarray) -> list[dict]:
        if self.held_ring is not None:
            return []
        for i, position in enumerate(self.ring_positions):
            if i in self.dropped_rings:
                continue
            if np.linalg.norm(tip - position) <= self.config.ring_pick_distance_m:
                self.held_ring = i
                return [{"event": "ring_picked", "time": now, "colour": self.world.rings[i].colour}]
        return []

    def _deliveries(self, now: float, robot: tuple[float, float, float], tip: np.ndarray) -> list[dict]:
        """`ring_delivered` when the held ring is offered to the woman the robot faces (module doc)."""
        if self.held_ring is None or tip[2] < self.config.offer_min_height_m:
            return []
        offered_to = [
            (math.hypot(tip[0] - woman.x, tip[1] - woman.y), woman)
            for woman in self.world.women
            if can_hear(woman, *robot, self._delivery_hearing)
            and math.hypot(robot[0] - woman.x, robot[1] - woman.y)
            - math.hypot(tip[0] - woman.x, tip[1] - woman.y)
            >= self.config.offer_min_reach_m
        ]
        if not offered_to:
            return []
        woman = min(offered_to, key=lambda pair: pair[0])[1]
        key = (self.held_ring, woman.id)
        if key in self.delivered:
            return []
        self.delivered.add(key)
        colour = self.world.rings[self.held_ring].colour
        return [{"event": "ring_delivered", "time": now, "colour": colour, "woman": woman.id}]
