"""Events: coin tosses, ring picks, deliveries and debounced collisions."""

import dataclasses
import math

import numpy as np
import pytest

from erazem_world.loader import load_world
from pybullet_bridge.events import EventConfig, EventMonitor

WORLD = load_world("tests/worlds/bridge_room.yaml")
ROBOT = (0.0, 0.0, 0.0)


def test_coin_tossed_once_per_visit():
    monitor = EventMonitor(WORLD, EventConfig())
    over = np.array([1.35 + 0.05, -1.55, 0.6])
    assert monitor.update(1.0, ROBOT, np.array([1.35, -1.55, 0.40])) == [], "below the top"
    events = monitor.update(1.1, ROBOT, over)
    assert events == [{"event": "coin_tossed", "time": 1.1, "colour": "green"}]
    assert monitor.update(1.2, ROBOT, over) == []
    assert monitor.update(1.3, ROBOT, np.array([1.25, -1.45, 0.6])) == [], "14 cm off the axis"
    assert len(monitor.update(1.4, ROBOT, over)) == 1


def offered_towards(
    robot: tuple[float, float, float], ahead: float = 0.40, height: float = 0.55
) -> np.ndarray:
    """The arm tip of the offer_ring pose for a robot at `robot` (x, y, yaw)."""
    x, y, yaw = robot
    return np.array([x + ahead * math.cos(yaw), y + ahead * math.sin(yaw), height])


def test_ring_picked_and_delivered_only_when_offered_to_the_woman_it_faces():
    monitor = EventMonitor(WORLD, EventConfig())
    ring = np.array([1.0, -1.9, 0.78])
    assert monitor.update(1.0, ROBOT, ring + [0.0, 0.07, 0.0]) == []
    events = monitor.update(1.1, ROBOT, ring + [0.0, 0.04, 0.0])
    assert events == [{"event": "ring_picked", "time": 1.1, "colour": "green"}]
    assert monitor.held_ring == 0
    facing_her = (-1.0, 1.2, math.pi / 2)
    held_beside = np.array([facing_her[0] + 0.22, facing_her[1], 0.93])  # hold_ring: over the right side
    assert monitor.update(2.0, facing_her, held_beside) == [], "carried past her, not offered"
    away = (-1.0, 1.2, -math.pi / 2)
    assert monitor.update(2.5, away, offered_towards(away)) == [], "offered while facing away from her"
    assert monitor.update(2.7, facing_her, offered_towards(facing_her, height=0.40)) == [], "held too low"
    events = monitor.update(3.0, facing_her, offered_towards(facing_her))
    assert events == [{"event": "ring_delivered", "time": 3.0, "colour": "green", "woman": "woman_a"}]
    assert monitor.update(3.1, facing_her, offered_towards(facing_her)) == [], "one event per offer"
    far = (-1.0, 0.5, math.pi / 2)
    assert EventMonitor(WORLD, EventConfig()).update(4.0, far, offered_towards(far)) == [], "out of reach"


def test_of_two_women_within_reach_only_the_one_offered_to_gets_the_ring():
    world = load_world("tests/worlds/bridge_room.yaml")
    her = world.women[0]
    twin = dataclasses.replace(her, id="woman_b", x=her.x + 0.6)
    world = dataclasses.replace(world, people=[*world.people, twin])
    monitor = EventMonitor(world, EventConfig())
    monitor.held_ring = 0
    between = (her.x + 0.3, 1.3, math.pi / 2)
    turned_to_twin = (between[0], between[1], math.atan2(twin.y - between[1], twin.x - between[0]))
    events = monitor.update(1.0, turned_to_twin, offered_towards(turned_to_twin))
    assert [e["woman"] for e in events] == ["woman_b"]


def test_held_ring_dropped_when_the_tip_goes_low_and_never_picked_again():
    config = EventConfig()
    monitor = EventMonitor(WORLD, config)
    ring = np.array([1.0, -1.9, 0.78])
    monitor.update(1.0, ROBOT, ring)
    assert monitor.held_ring == 0
    assert monitor.update(1.5, ROBOT, np.array([1.0, -1.6, config.ring_release_height_m + 0.01])) == []
    low = np.array([1.0, -1.6, config.ring_release_height_m - 0.1])
    assert monitor.update(2.0, ROBOT, low) == [{"event": "ring_dropped", "time": 2.0, "colour": "green"}]
    assert monitor.held_ring is None
    assert monitor.ring_positions[0] == pytest.approx([1.0, -1.6, config.ring_floor_z_m])
    assert monitor.update(2.1, ROBOT, monitor.ring_positions[0]) == [], "a dropped ring stays on the floor"
    assert monitor.update(2.2, ROBOT, ring) == []


def test_collision_debounce():
    monitor = EventMonitor(WORLD, EventConfig(collision_debounce_s=1.0))
    assert monitor.collision(1.0, "wall:0") == [{"event": "collision", "time": 1.0, "with": "wall:0"}]
    assert monitor.collision(1.5, "wall:0") == []
    assert len(monitor.collision(2.1, "wall:0")) == 1
    assert monitor.collision(2.2, None) == []
    assert len(monitor.collision(2.3, "wall:0")) == 1, "a new contact"
