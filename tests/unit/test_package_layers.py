"""Two towers over a shared ground: the package imports follow the stated layers.

The simulator (`pybullet_bridge`) and the robot are two towers. The robot
imports nothing of the simulator (nor PyBullet), so it could drive a real
TurtleBot unchanged; the simulator imports nothing of the robot, so it cannot
peek at what the robot believes. Both stand on a shared ground of messages,
geometry, the world format, generic ROS helpers and speech synthesis, which
imports neither tower. Inside the robot tower the packages are layered, and a
package imports only packages of lower layers: navigation never imports the
brain, the brain may use movement's view points. Offline code that needs both
towers (training, benchmarks, evaluation) lives in bench/ or tools/, outside
catkin_ws/src.

Every .py file under catkin_ws/src is parsed (ast, so a mention in a string or
a comment does not count, and `importlib.import_module("...")` with a literal
name does).
"""

from __future__ import annotations

import ast
from pathlib import Path

from support import REPO_ROOT

SRC = REPO_ROOT / "catkin_ws" / "src"

# The shared ground, with its own order: a ground package imports only ground packages of
# a lower rank.
GROUND = {
    "erazem_msgs": 0,  # messages and services
    "erazem_geometry": 0,  # camera model, transforms, occupancy grid, walls
    "erazem_voice": 0,  # speech synthesis: the greeter's and the simulated people's voices
    "erazem_world": 1,  # world format, loader, faces, maps (uses erazem_geometry)
    "erazem_ros": 1,  # generic ROS helpers: parameters, actions, saved state
}
SIMULATOR = {"pybullet_bridge"}
SIMULATOR_MODULES = ("pybullet",)  # pybullet, pybullet_data, pybullet_utils, pybullet_bridge
# The robot tower, lowest layer first: a package imports only packages of lower layers (and
# the ground).
ROBOT_LAYERS = (
    {"navigation", "face_detector", "robustifier", "erazem_colour", "erazem_speech"},
    {"ring_detector", "cylinder_detector", "movement"},  # colour classifier / drives through /move_base
    {"brain"},  # the mission: uses movement's view points and every part's messages
)
HARNESS = {"erazem_tests"}  # the rostest files and their pytest node: no library code


def robot_layer(package: str) -> int | None:
    return next((i for i, layer in enumerate(ROBOT_LAYERS) if package in layer), None)


def packages() -> list[str]:
    return sorted(p.name for p in SRC.iterdir() if (p / "package.xml").is_file())


def imported_modules(path: Path) -> list[tuple[int, str]]:
    """(line, dotted module) of every absolute import in a Python file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            found.append((node.lineno, node.args[0].value))
    return sorted(found)


def package_imports() -> list[tuple[str, str, str]]:
    """(importing package, imported top-level name, "file:line") for imports of other packages."""
    ours = set(packages())
    found = []
    for owner in ours:
        for path in sorted((SRC / owner).rglob("*.py")):
            for line, module in imported_modules(path):
                top = module.split(".")[0]
                if top != owner and (top in ours or top.startswith(SIMULATOR_MODULES)):
                    found.append((owner, top, f"{path.relative_to(REPO_ROOT)}:{line}"))
    return found


def crossing(owner: str, imported: str) -> str | None:
    """Why `owner` must not import `imported`, or None when the layers allow it."""
    if owner in HARNESS:
        return None
    imported_is_simulator = imported in SIMULATOR or imported.startswith(SIMULATOR_MODULES)
    if owner in SIMULATOR:
        if imported in GROUND or imported == "pybullet" or imported.startswith("pybullet"):
            return None
        return "the simulator imports a robot package"
    if owner in GROUND:
        if imported in GROUND and GROUND[imported] < GROUND[owner]:
            return None
        if imported in GROUND:
            return f"ground package of rank {GROUND[owner]} imports one of rank {GROUND[imported]}"
        return "the shared ground imports a tower"
    if imported_is_simulator:
        return "a robot package imports the simulator"
    if imported in GROUND:
        return None
    if imported in HARNESS:
        return "a robot package imports the test harness"
    lower, upper = robot_layer(imported), robot_layer(owner)
    if lower is not None and upper is not None and lower < upper:
        return None
    return f"robot layer {upper} imports robot layer {lower} (only lower layers may be imported)"


def test_every_package_has_a_stated_place():
    placed = set(GROUND) | SIMULATOR | HARNESS | set().union(*ROBOT_LAYERS)
    unplaced = sorted(set(packages()) - placed)
    assert not unplaced, f"packages with no layer in this test: {unplaced}; state where they stand"
    gone = sorted(placed - set(packages()))
    assert not gone, f"layers name packages that no longer exist: {gone}"


def test_no_import_crosses_a_tower_or_goes_up_a_layer():
    problems = []
    for owner, imported, where in package_imports():
        reason = crossing(owner, imported)
        if reason:
            problems.append(f"{where}: {owner} imports {imported}: {reason}")
    assert not problems, "package imports that break the layers:\n" + "\n".join(sorted(problems))


def test_the_rule_catches_each_kind_of_crossing():
    """The checks above would fail on the crossings this project once had."""
    assert crossing("pybullet_bridge", "brain") == "the simulator imports a robot package"
    assert crossing("erazem_speech", "pybullet_bridge") == "a robot package imports the simulator"
    assert crossing("erazem_colour", "pybullet") == "a robot package imports the simulator"
    assert crossing("erazem_geometry", "navigation") == "the shared ground imports a tower"
    assert crossing("erazem_world", "pybullet_bridge") == "the shared ground imports a tower"
    assert crossing("navigation", "brain").startswith("robot layer 0 imports robot layer 2")
    assert crossing("erazem_geometry", "erazem_world").startswith("ground package of rank 0")
    assert crossing("brain", "movement") is None
    assert crossing("pybullet_bridge", "erazem_world") is None


def test_imports_are_found_in_every_form(tmp_path):
    source = tmp_path / "example.py"
    source.write_text(
        "import pybullet as pb\n"
        "from brain.voice import VoiceConfig\n"
        "def late():\n"
        "    from movement import tasks\n"
        "    return importlib.import_module('navigation.costmap')\n"
        "from . import sibling\n"
        "TEXT = 'import face_detector'\n",
        encoding="utf-8",
    )
    assert imported_modules(source) == [
        (1, "pybullet"),
        (2, "brain.voice"),
        (4, "movement"),
        (5, "navigation.costmap"),
    ]


def test_no_node_script_is_named_like_a_package():
    """A node script's folder (nodes/, or catkin's relays in devel/lib/<package>/) comes first on
    its sys.path, so a script named like a package hides that package from every node beside it:
    `import brain` found nodes/brain.py, and the greeter died at start-up until both scripts
    carried a sys.path fix. The brain's script is nodes/brain_node.py."""
    names = set(packages())
    clashing = sorted(str(p.relative_to(REPO_ROOT)) for p in SRC.glob("*/nodes/*.py") if p.stem in names)
    assert not clashing, f"node scripts named like a package: {clashing}"
