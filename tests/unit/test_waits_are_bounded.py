"""Every wait in the brain and the movement controller has a time-out (issue 15).

A wait without one is how the student robot got stuck: the brain or the
controller then stops silently instead of reporting a failure. This reads
their source (nodes and libraries) and names each blocking call that can wait
for ever: actionlib waits and rospy's wait_for_* without a time-out, and
argument-less Queue.get(), Thread.join() and Event/Condition.wait().
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from support import REPO_ROOT

PACKAGES = ("brain", "movement")
NEEDS_TIMEOUT_ARG = {  # call name -> positional arguments that include the time-out
    "wait_for_result": 1,
    "wait_for_goal": 2,  # erazem_geometry.actions
    "wait_for_server": 1,
    "wait_for_service": 2,
    "wait_for_message": 3,
}
BLOCKING_WITHOUT_ARGS = {"get", "join", "wait"}  # queue.get(), thread.join(), event.wait()


def sources() -> list[Path]:
    files = []
    for package in PACKAGES:
        root = REPO_ROOT / "catkin_ws/src" / package
        files += sorted((root / "nodes").glob("*.py")) + sorted((root / "src" / package).glob("*.py"))
    return files


def unbounded_waits(path: Path, root: Path = REPO_ROOT) -> list[str]:
    """'file:line call' of every call in `path` that may block without end (file relative to `root`)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        name = func.attr if isinstance(func, ast.Attribute) else func.id if isinstance(func, ast.Name) else ""
        keywords = {k.arg for k in node.keywords}
        has_timeout = bool(keywords & {"timeout", "timeout_s"})
        if name in NEEDS_TIMEOUT_ARG and len(node.args) < NEEDS_TIMEOUT_ARG[name] and not has_timeout:
            found.append(f"{path.relative_to(root)}:{node.lineno} {name}() without a time-out")
        if (
            name in BLOCKING_WITHOUT_ARGS
            and isinstance(func, ast.Attribute)
            and not node.args
            and not keywords
        ):
            found.append(f"{path.relative_to(root)}:{node.lineno} {name}() without a time-out")
    return found


def test_the_check_finds_what_it_is_for(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("client.wait_for_result()\nq.get()\nrospy.wait_for_service('/x')\nd.get('k')\n")
    (tmp_path / "ok.py").write_text("client.wait_for_result(rospy.Duration(1))\nq.get(timeout=0.1)\n")
    assert [w.split(" ", 1)[1] for w in unbounded_waits(bad, tmp_path)] == [
        "wait_for_result() without a time-out",
        "get() without a time-out",
        "wait_for_service() without a time-out",
    ]
    assert unbounded_waits(tmp_path / "ok.py", tmp_path) == []


@pytest.mark.parametrize("path", sources(), ids=lambda p: p.name)
def test_no_wait_without_a_time_out(path):
    assert unbounded_waits(path) == []
