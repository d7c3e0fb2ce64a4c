"""tools/draw_architecture.py reads the launch files and nodes into the package graph it draws."""

from __future__ import annotations

import ast
import importlib.util
import sys

import pytest

from support import REPO_ROOT

SPEC = importlib.util.spec_from_file_location(
    "draw_architecture", REPO_ROOT / "tools" / "draw_architecture.py"
)
draw_architecture = importlib.util.module_from_spec(SPEC)
sys.modules["draw_architecture"] = draw_architecture  # its dataclasses look their module up
SPEC.loader.exec_module(draw_architecture)


@pytest.fixture(scope="module")
def edges():
    nodes, skipped = draw_architecture.launch_nodes(), []
    for node in nodes:
        draw_architecture.read_node(node, skipped)
    return draw_architecture.package_edges(nodes)


@pytest.mark.parametrize(
    ("source", "target", "topic"),
    [
        ("pybullet_bridge", "navigation", "/scan"),
        ("pybullet_bridge", "face_detector", "/camera/rgb/image_raw"),
        ("pybullet_bridge", "cylinder_detector", "/camera/depth/points"),
        ("face_detector", "robustifier", "/face_detections_raw"),
        ("robustifier", "brain", "/face_detections"),
        ("navigation", "movement", "/move_base"),
        ("movement", "brain", "/movement"),
        ("navigation", "pybullet_bridge", "/cmd_vel"),
        ("brain", "pybullet_bridge", "/greeter/say"),
    ],
)
def test_the_graph_has_the_missions_main_arrows(edges, source, target, topic):
    assert topic in edges.get((source, target), set()), (
        f"{source} -> {target} lacks {topic}: {edges.get((source, target))}"
    )


def test_topic_names_given_in_every_form_are_resolved():
    tree = ast.parse(
        "TOPICS = {'a': ('/camera/a', 1)}\n"
        "pubs = {k: rospy.Publisher(t, X) for k, (t, n) in TOPICS.items()}\n"
        "for topic in ('/x', '/y'):\n"
        "    rospy.Subscriber(topic, X)\n"
        "rospy.Publisher(rospy.get_param('~output_topic'), X)\n"
        "rospy.Subscriber(str(rospy.get_param('~absent', 'relative/name')), X)\n"
    )
    resolver = draw_architecture.Resolver(tree, {"output_topic": "/out"})
    found = []
    for _, call in draw_architecture.communication_calls(tree):
        resolver.line = call.lineno
        found += resolver.topics(call.args[0])
    assert sorted(found) == ["/camera/a", "/out", "/relative/name", "/x", "/y"]
