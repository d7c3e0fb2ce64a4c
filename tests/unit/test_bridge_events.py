"""Events: coin tosses, ring picks, deliveries and debounced collisions."""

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


def test_ring_picked_and_delivered_to_the_woman():
    monitor = EventMonitor(WORLD, EventConfig())
    ring = np.array([1.0, -1.9, 0.78])
    assert monitor.update(1.0, ROBOT, ring + [0.0, 0.07, 0.0]) == []
    events = monitor.update(1.1, ROBOT, ring + [0.0, 0.04, 0.0])
    assert events == [{"event": "ring_picked", "time": 1.1, "colour": "green"}]
    assert monitor.held_ring == 0
    assert monitor.update(2.0, (-1.0, 1.2, -math.pi / 2), ring) == [], "facing away from her"
    events = monitor.update(3.0, (-1.0, 1.2, math.pi / 2), ring)
    assert events == [{"event": "ring_delivered", "time": 3.0, "colour": "green", "woman": "woman_a"}]
    assert monitor.update(3.1, (-1.0, 1.2, math.pi / 2), ring) == []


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
