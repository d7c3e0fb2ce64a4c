#!/usr/bin/env python3
"""rostest test node that runs one pytest file and writes the JUnit XML rostest asks for.

    <test test-name="nav" pkg="erazem_tests" type="pytest_node.py" time-limit="420"
          args="$(dirname)/../../../../tests/integration/test_nav_default_world.py"/>

rostest appends ``--gtest_output=xml:PATH`` (and roslaunch the ``__name:=``/``__log:=``
remappings, which stay in sys.argv for the test's own ``rospy.init_node``). Any other
argument goes to pytest, so ``args="FILE -k drive"`` selects tests. pytest runs in this
process: a pytest file holds one ROS node, as rospy allows one per process.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

XML_FLAG = "--gtest_output=xml:"


def pytest_arguments(argv: list[str]) -> list[str]:
    """pytest's arguments from the test node's: the JUnit path rostest wants, no ROS remappings."""
    files = [arg for arg in argv if not arg.startswith(XML_FLAG) and ":=" not in arg and arg != "--text"]
    if not files:
        raise SystemExit("pytest_node.py: give the pytest file to run in the <test> tag's args")
    junit = [arg[len(XML_FLAG) :] for arg in argv if arg.startswith(XML_FLAG)]
    extra = [f"--junitxml={junit[-1]}"] if junit else []
    missing = [arg for arg in files if arg.endswith(".py") and not Path(arg).exists()]
    if missing:
        raise SystemExit(f"pytest_node.py: no such test file: {', '.join(missing)}")
    return [*files, *extra, "-p", "no:cacheprovider", "-v", "-rfE"]


if __name__ == "__main__":
    sys.exit(pytest.main(pytest_arguments(sys.argv[1:])))
