"""What the integration tests share: the repository root, polling with a time-out,
and what the nodes of this rostest run say and whether they still run.

rostest starts the master and the nodes under test (catkin_ws/src/erazem_tests/test/*.test);
a test reads a node's log files from the run's log folder (``$ROS_LOG_DIR/<run_id>/``),
where roslaunch's ``__log:=`` points rospy's file log (and ``output="log"`` the node's
stdout and stderr), and asks the node itself over XML-RPC whether it is alive.
"""

from __future__ import annotations

import os
import re
import time
import xmlrpc.client
from collections.abc import Callable
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
CALLER_ID = "/erazem_test_support"


def wait_until(predicate: Callable[[], bool], timeout_s: float, period_s: float = 0.05) -> bool:
    """Poll ``predicate`` (wall clock) until it is true or ``timeout_s`` passes."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period_s)
    return predicate()


def run_log_dir() -> Path:
    """This launch's log folder: ``<ROS log dir>/<run_id>`` (rostest and roslaunch set /run_id)."""
    import rosgraph
    import rospkg

    master = rosgraph.Master(CALLER_ID)
    return Path(rospkg.get_log_dir()) / str(master.getParam("/run_id"))


def _log_stem(node: str) -> str:
    """roslaunch's file name for a node: ``/ns/name`` logs as ``ns-name-N...``."""
    return node.strip("/").replace("/", "-")


class NodeLog:
    """The log of one node of this run: rospy's file log and, with ``output="log"``, its stdout/stderr."""

    def __init__(self, node: str):
        self.node = node

    def files(self) -> list[Path]:
        stem = _log_stem(self.node)
        folder = run_log_dir()
        return sorted(
            p for p in folder.glob(f"{stem}-*.log") if p.name[len(stem) + 1 : len(stem) + 2].isdigit()
        )

    def text(self) -> str:
        return "\n".join(p.read_text(errors="replace") for p in self.files())

    def tail(self, lines: int = 40) -> str:
        text = self.text().splitlines()
        found = f"(log of {self.node}: {', '.join(p.name for p in self.files()) or 'no files'})"
        return "\n".join([found, *text[-lines:]])

    def __contains__(self, needle: str) -> bool:
        return needle in self.text()


def exit_code(node: str) -> int | None:
    """The exit status roslaunch logged for ``node`` of this run ("process has died"), None while it runs.

    The launcher is the test node's parent (rostest, or roslaunch); its log is
    ``<ROS log dir>/<launcher>-<host>-<its pid>.log``.
    """
    codes = exit_codes(node)
    return codes[-1] if codes else None


def exit_codes(node: str) -> list[int]:
    """Every exit status roslaunch logged for ``node`` of this run (a respawned node dies more than once)."""
    import rospkg

    pattern = re.compile(
        rf"\[{re.escape(_log_stem(node))}-\d+\] process has died \[pid \d+, exit code (-?\d+)"
    )
    codes: list[int] = []
    for path in Path(rospkg.get_log_dir()).glob(f"*-{os.getppid()}.log"):
        codes += [int(code) for code in pattern.findall(path.read_text(errors="replace"))]
    return codes


def node_pid(node: str) -> int | None:
    """The process id ``node`` reports over XML-RPC, None when it does not answer."""
    import rosgraph

    try:
        uri = rosgraph.Master(CALLER_ID).lookupNode(node)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(CALLER_ID)
        return int(pid) if code == 1 else None
    except (rosgraph.MasterError, OSError):
        return None


def node_alive(node: str) -> bool:
    """Whether ``node`` is registered with the master and answers on its own XML-RPC server."""
    return node_pid(node) is not None


class Nodes:
    """Nodes the .test file started, watched by name: alive, and what they logged."""

    def __init__(self, *names: str):
        self.names = names

    def alive(self) -> bool:
        return all(node_alive(name) for name in self.names)

    def log_text(self) -> str:
        return "\n".join(NodeLog(name).text() for name in self.names)

    def log_tail(self, lines: int = 40) -> str:
        return "\n".join(NodeLog(name).tail(lines) for name in self.names)


class Rosout:
    """What the nodes say on /rosout from now on, with their (sim-time) stamps.

    For what a test provokes itself; what a node said before the test subscribed is
    in its log file (NodeLog). rostest starts no rosout node, so there is no
    /rosout_agg: this listens to every node's /rosout.
    """

    def __init__(self, rospy):
        from rosgraph_msgs.msg import Log

        self.messages: list = []
        self.subscriber = rospy.Subscriber("/rosout", Log, self.messages.append, queue_size=500)

    def said(self, node: str, needle: str) -> list[tuple[float, str]]:
        """(sim time, text) of every message of ``node`` that contains ``needle``."""
        return [
            (m.header.stamp.to_sec(), m.msg)
            for m in list(self.messages)
            if m.name == node and needle in m.msg
        ]
