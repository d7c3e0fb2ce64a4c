"""docs/architecture.png: the packages and the topics between them, read from the launch files and nodes.

Nodes come from every launch file (`launch/*.launch`, `catkin_ws/src/*/launch/*.launch`):
package, script, name and the parameters each is given (`<rosparam load>` files and
`<param>` tags). Each node script is parsed (ast) for `rospy.Publisher`, `Subscriber`,
`message_filters.Subscriber`, action servers and clients and services; a topic name
given as a literal, a `~parameter`, a settings attribute of that name, or a loop over
literals is resolved. A name the script builds some other way is not (the script says
which it skipped). An arrow runs from the package that publishes a topic (or serves an
action) to each package that subscribes to it (or calls the action), labelled with the
topics. `make report` runs this.
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
import xml.etree.ElementTree as ElementTree
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "catkin_ws" / "src"
OUT = ROOT / "docs" / "architecture.png"
PUBLISHING = {"Publisher": "pub", "ActionServer": "pub", "SimpleActionServer": "pub", "Service": "pub"}
SUBSCRIBING = {"Subscriber": "sub", "SimpleActionClient": "sub", "ActionClient": "sub", "ServiceProxy": "sub"}
NOT_DRAWN = {"/clock", "/rosout", "/tf", "/tf_static", "/map"}  # every node uses these (/map: map_server)


@dataclass
class Node:
    package: str
    script: str
    name: str
    params: dict = field(default_factory=dict)
    published: set[str] = field(default_factory=set)
    subscribed: set[str] = field(default_factory=set)


def resolve_path(text: str, launch_file: Path) -> Path:
    text = re.sub(r"\$\(find (\w+)\)", lambda m: str(SRC / m.group(1)), text)
    return Path(text.replace("$(dirname)", str(launch_file.parent)))


def launch_nodes() -> list[Node]:
    files = sorted(ROOT.glob("launch/*.launch")) + sorted(SRC.glob("*/launch/*.launch"))
    nodes = {}
    for launch_file in files:
        for element in ElementTree.parse(launch_file).getroot().iter("node"):
            node = Node(element.get("pkg"), element.get("type"), element.get("name"))
            for child in element:
                if child.tag == "rosparam" and child.get("command", "load") == "load" and child.get("file"):
                    path = resolve_path(child.get("file"), launch_file)
                    values = yaml.safe_load(path.read_text(encoding="utf-8")) if path.is_file() else {}
                    target = node.params.setdefault(child.get("ns"), {}) if child.get("ns") else node.params
                    target.update(values or {})
                elif child.tag == "param" and child.get("value") is not None:
                    node.params[child.get("name")] = child.get("value")
            nodes.setdefault(node.name, node)
    return list(nodes.values())


def as_topic(name: object) -> str | None:
    if not isinstance(name, str) or not name or name.startswith("~") or "$(" in name:
        return None
    return name if name.startswith("/") else "/" + name


def module_constants(tree: ast.Module) -> dict[str, ast.AST]:
    """Top-level NAME = literal assignments (a dict grown with |= is merged)."""
    constants: dict[str, ast.AST] = {}
    for node in tree.body:
        if isinstance(node, ast.Assign):
            constants |= {target.id: node.value for target in node.targets if isinstance(target, ast.Name)}
        elif isinstance(node, ast.AugAssign) and isinstance(node.target, ast.Name):
            before, added = constants.get(node.target.id), node.value
            if isinstance(before, ast.Dict) and isinstance(added, ast.Dict):
                constants[node.target.id] = ast.Dict(
                    keys=before.keys + added.keys, values=before.values + added.values
                )
    return constants


class Resolver:
    """Topic names that an expression in a node script stands for."""

    def __init__(self, tree: ast.Module, params: dict):
        self.params = params
        self.module_constants = module_constants(tree)
        for node in tree.body:  # constants imported from the node's own library, by name
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module and "." in node.module:
                package, module = node.module.split(".", 1)
                path = SRC / package / "src" / package / (module.replace(".", "/") + ".py")
                if path.is_file():
                    theirs = module_constants(ast.parse(path.read_text(encoding="utf-8")))
                    self.module_constants |= {a.name: theirs[a.name] for a in node.names if a.name in theirs}
        self.loops: dict[str, list[tuple[tuple[int, int], tuple, ast.AST]]] = defaultdict(list)
        self.line = 0  # of the call being resolved: a loop variable is read from the loop around it
        self.assigned: dict[str, list[tuple[int, ast.AST]]] = defaultdict(list)
        for node in ast.walk(tree):
            generators = (
                node.generators if isinstance(node, ast.DictComp | ast.ListComp | ast.SetComp) else []
            )
            loops = [(g.target, g.iter) for g in generators]
            if isinstance(node, ast.For):
                loops.append((node.target, node.iter))
            for target, iterable in loops:
                for position, name in self.names_in(target):
                    self.loops[name].append(((node.lineno, node.end_lineno), position, iterable))
            if isinstance(node, ast.Assign) and len(node.targets) == 1:
                target = node.targets[0]
                if isinstance(target, ast.Name):
                    self.assigned[target.id].append((node.lineno, node.value))
                elif isinstance(target, ast.Tuple) and isinstance(node.value, ast.Tuple):
                    for element, value in zip(target.elts, node.value.elts):
                        if isinstance(element, ast.Name):
                            self.assigned[element.id].append((node.lineno, value))

    @staticmethod
    def names_in(target: ast.AST, path: tuple = ()) -> list[tuple[tuple, str]]:
        if isinstance(target, ast.Name):
            return [(path, target.id)]
        if isinstance(target, ast.Tuple):
            return [
                item
                for i, element in enumerate(target.elts)
                for item in Resolver.names_in(element, (*path, i))
            ]
        return []

    def param(self, key: str) -> list[str]:
        value = self.params.get(key.lstrip("~"))
        values = value if isinstance(value, list) else [value]
        return [topic for topic in (as_topic(v) for v in values) if topic]

    def element(self, value: ast.AST, path: tuple) -> ast.AST | None:
        for index in path:
            if not isinstance(value, ast.Tuple | ast.List) or index >= len(value.elts):
                return None
            value = value.elts[index]
        return value

    def items(self, iterable: ast.AST) -> list[ast.AST]:
        """The literal elements a loop runs over (a literal sequence, or a module constant's dict values)."""
        if isinstance(iterable, ast.Tuple | ast.List):
            return list(iterable.elts)
        if isinstance(iterable, ast.Name) and iterable.id in self.module_constants:
            return self.items(self.module_constants[iterable.id])
        if isinstance(iterable, ast.Call) and getattr(iterable.func, "id", "") == "zip":
            return [ast.Tuple(elts=list(group)) for group in zip(*(self.items(arg) for arg in iterable.args))]
        if isinstance(iterable, ast.Call) and isinstance(iterable.func, ast.Attribute):
            owner = iterable.func.value
            if isinstance(owner, ast.Name) and isinstance(self.module_constants.get(owner.id), ast.Dict):
                mapping = self.module_constants[owner.id]
                if iterable.func.attr == "items":
                    return [ast.Tuple(elts=[k, v]) for k, v in zip(mapping.keys, mapping.values)]
                if iterable.func.attr == "values":
                    return list(mapping.values)
        return []

    def topics(self, expression: ast.AST) -> list[str]:
        if isinstance(expression, ast.Constant):
            topic = as_topic(expression.value)
            return [topic] if topic else []
        if isinstance(expression, ast.Call):
            name = getattr(expression.func, "attr", getattr(expression.func, "id", ""))
            if name == "str" and expression.args:
                return self.topics(expression.args[0])
            if name in ("get_param", "param", "get") and expression.args:
                key = expression.args[0]
                found = self.param(str(key.value)) if isinstance(key, ast.Constant) else []
                if not found and len(expression.args) > 1:  # a key built at run time: its default
                    found = self.topics(expression.args[1])
                return found
        if isinstance(expression, ast.Subscript) and isinstance(expression.slice, ast.Constant):
            return self.param(str(expression.slice.value))
        if isinstance(expression, ast.Attribute):
            return self.param(expression.attr)
        if isinstance(expression, ast.Name):
            around = [
                loop for loop in self.loops.get(expression.id, []) if loop[0][0] <= self.line <= loop[0][1]
            ]
            found = []
            for _, path, iterable in sorted(around, key=lambda loop: loop[0][1] - loop[0][0])[:1]:
                literal = self.items(iterable)
                if literal:
                    found += [t for item in literal for t in self.topics(self.element(item, path) or item)]
                else:
                    found += self.topics(iterable)
            before = [
                (line, value) for line, value in self.assigned.get(expression.id, []) if line <= self.line
            ]
            if not found and before:
                found = self.topics(max(before, key=lambda assignment: assignment[0])[1])
            return found
        return []


def library_module(module: str) -> Path | None:
    """The file of a module of one of the workspace's packages (`erazem_ros.node`), if it is one."""
    package, _, rest = module.partition(".")
    path = SRC / package / "src" / package / (rest.replace(".", "/") + ".py")
    return path if rest and path.is_file() else None


def helpers_called(tree: ast.Module) -> list[tuple[ast.Call | None, ast.FunctionDef | ast.ClassDef]]:
    """(call site, definition) of each function or class the script takes from a workspace library,
    called by name or through a module alias, or inherited by a class of the script (no call site)."""
    definitions, modules = {}, {}
    for node in tree.body:
        if not (isinstance(node, ast.ImportFrom) and node.level == 0 and node.module):
            continue
        for alias in node.names:
            as_module = library_module(f"{node.module}.{alias.name}")
            if as_module:
                modules[alias.asname or alias.name] = as_module
        if library_module(node.module):
            found = top_definitions(library_module(node.module))
            definitions |= {a.asname or a.name: found[a.name] for a in node.names if a.name in found}

    def definition_of(expression: ast.AST) -> ast.FunctionDef | ast.ClassDef | None:
        if isinstance(expression, ast.Name):
            return definitions.get(expression.id)
        if isinstance(expression, ast.Attribute) and isinstance(expression.value, ast.Name):
            module = modules.get(expression.value.id)
            return top_definitions(module).get(expression.attr) if module else None
        return None

    found = [(call, definition_of(call.func)) for call in ast.walk(tree) if isinstance(call, ast.Call)]
    inherited = [
        (None, definition_of(base))
        for node in ast.walk(tree)
        if isinstance(node, ast.ClassDef)
        for base in node.bases
    ]
    return [(site, definition) for site, definition in found + inherited if definition is not None]


def top_definitions(path: Path) -> dict[str, ast.FunctionDef | ast.ClassDef]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {d.name: d for d in tree.body if isinstance(d, ast.FunctionDef | ast.ClassDef)}


def communication_calls(tree: ast.AST) -> list[tuple[str, ast.Call]]:
    found = []
    for call in ast.walk(tree):
        if isinstance(call, ast.Call) and call.args:
            kind = getattr(call.func, "attr", getattr(call.func, "id", ""))
            if kind in PUBLISHING or kind in SUBSCRIBING:
                found.append((kind, call))
    return found


def argument_for(
    name: str, definition: ast.FunctionDef | ast.ClassDef, site: ast.Call, resolver: Resolver
) -> ast.AST | None:
    """The expression a call site passes for parameter `name` of the helper (or its default)."""
    function = definition
    if isinstance(definition, ast.ClassDef):
        function = next(
            (f for f in definition.body if isinstance(f, ast.FunctionDef) and f.name == "__init__"), None
        )
        if function is None:
            return None
    names = [a.arg for a in function.args.args if a.arg != "self"]
    keyword = next((k.value for k in site.keywords if k.arg == name), None)
    if keyword is not None:
        return keyword
    given = []
    for argument in site.args:  # *topics, topics = (a, b, c): the tuple's elements
        if isinstance(argument, ast.Starred) and isinstance(argument.value, ast.Name):
            values = [v for _, v in resolver.assigned.get(argument.value.id, [])]
            if values and isinstance(values[-1], ast.Tuple | ast.List):
                given += values[-1].elts
                continue
        given.append(argument)
    if name in names and names.index(name) < len(given):
        return given[names.index(name)]
    defaults = dict(zip(names[len(names) - len(function.args.defaults) :], function.args.defaults))
    return defaults.get(name)


def read_node(node: Node, skipped: list[str]) -> None:
    script = SRC / node.package / "nodes" / node.script
    if not script.is_file():
        skipped.append(f"{node.name}: no script {script.relative_to(ROOT)}")
        return
    tree = ast.parse(script.read_text(encoding="utf-8"))
    resolver = Resolver(tree, node.params)

    def record(kind: str, topics: list[str], what: str, line: int) -> None:
        if not topics:
            skipped.append(f"{node.name}: {kind}({what}) at line {line}")
        (node.published if kind in PUBLISHING else node.subscribed).update(topics)

    for kind, call in communication_calls(tree):
        resolver.line = call.lineno
        record(kind, resolver.topics(call.args[0]), ast.unparse(call.args[0]), call.lineno)
    # a library helper the node calls (a synchroniser, a robot interface): its literal topics, and
    # the topics it is given as arguments, resolved where the node passes them
    for site, definition in helpers_called(tree):
        for kind, call in communication_calls(definition):
            first = call.args[0]
            resolver.line = site.lineno if site else 0
            if isinstance(first, ast.Name) and site is not None:
                given = argument_for(first.id, definition, site, resolver)
                topics = resolver.topics(given) if given is not None else []
            else:
                topics = resolver.topics(first) if isinstance(first, ast.Constant) else []
            record(
                kind,
                topics,
                f"{definition.name}: {ast.unparse(first)}",
                site.lineno if site else definition.lineno,
            )


def package_edges(nodes: list[Node]) -> dict[tuple[str, str], set[str]]:
    publishers = defaultdict(set)
    for node in nodes:
        for topic in node.published:
            publishers[topic].add(node.package)
    edges = defaultdict(set)
    for node in nodes:
        for topic in node.subscribed - NOT_DRAWN:
            for package in publishers.get(topic, ()):
                if package != node.package:
                    edges[(package, node.package)].add(topic)
    return edges


def layers(packages: list[str], edges: dict[tuple[str, str], set[str]]) -> dict[str, int]:
    """A column per package: its longest chain of topics from the simulator. The arrows that close
    a cycle (found depth-first from the simulator: commands back to it, a reply to a question) do
    not count, so every chain has an end."""
    closing, on_path, done = set(), set(), set()

    def visit(package: str) -> None:
        on_path.add(package)
        for source, target in sorted(edges):
            if source != package:
                continue
            if target in on_path:
                closing.add((source, target))
            elif target not in done:
                visit(target)
        on_path.discard(package)
        done.add(package)

    for start in ["pybullet_bridge", *packages]:
        if start not in done:
            visit(start)
    layer = dict.fromkeys(packages, 0)
    for _ in packages:
        for source, target in edges:
            if (source, target) not in closing:
                layer[target] = max(layer[target], layer[source] + 1)
    return layer


def draw(nodes: list[Node], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    edges = package_edges(nodes)
    packages = sorted({n.package for n in nodes})
    column = layers(packages, edges)
    by_column = defaultdict(list)
    for package in packages:
        by_column[column[package]].append(package)
    position = {}
    for x, members in by_column.items():
        for i, package in enumerate(sorted(members)):
            position[package] = (x * 3.2, (len(members) - 1) / 2.0 * 2.2 - i * 2.2)
    figure, axes = plt.subplots(figsize=(3.4 * (max(by_column) + 1) + 2, 9))
    for (source, target), topics in sorted(edges.items()):
        (x0, y0), (x1, y1) = position[source], position[target]
        bend = 0.2 if column[source] >= column[target] else 0.1
        axes.annotate(
            "",
            xy=(x1, y1),
            xytext=(x0, y0),
            arrowprops={
                "arrowstyle": "-|>",
                "color": "#777777",
                "shrinkA": 32,
                "shrinkB": 32,
                "connectionstyle": f"arc3,rad={bend}",
                "lw": 0.8,
            },
        )
        names = sorted(topics)
        label = "\n".join(names[:3] + ([f"+{len(names) - 3} more"] if len(names) > 3 else []))
        # the middle of matplotlib's arc3 curve: half the bend along the chord's normal
        axes.text(
            (x0 + x1) / 2 + 0.5 * bend * (y1 - y0),
            (y0 + y1) / 2 - 0.5 * bend * (x1 - x0),
            label,
            fontsize=5.5,
            ha="center",
            va="center",
            color="#333366",
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.75, "pad": 0.5},
        )
    for package, (x, y) in position.items():
        names = ", ".join(sorted(n.name for n in nodes if n.package == package))
        colour = "#f6d8b8" if package == "pybullet_bridge" else "#cfe3f7"
        axes.text(
            x,
            y,
            f"{package}\n({names})",
            ha="center",
            va="center",
            fontsize=8,
            fontweight="bold",
            bbox={"boxstyle": "round,pad=0.5", "facecolor": colour, "edgecolor": "#444444"},
        )
    axes.set_title(
        "Erazem: packages (their nodes) and the topics and actions between them "
        "(orange: the simulator; blue: the robot; every part also reads /map from the map_server)",
        fontsize=10,
    )
    axes.set_xlim(-2.5, 3.2 * max(by_column) + 2.5)
    ys = [y for _, y in position.values()]
    axes.set_ylim(min(ys) - 1.5, max(ys) + 1.5)
    axes.axis("off")
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=130, bbox_inches="tight")
    plt.close(figure)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--out", type=Path, default=OUT, help=f"PNG to write (default {OUT.relative_to(ROOT)})"
    )
    parser.add_argument("--list", action="store_true", help="print each node's topics, write no picture")
    args = parser.parse_args(argv)
    nodes, skipped = launch_nodes(), []
    for node in nodes:
        read_node(node, skipped)
    if args.list:
        for node in nodes:
            print(
                f"{node.package}/{node.name}: publishes {sorted(node.published)}; subscribes {sorted(node.subscribed)}"
            )
        return 0
    draw(nodes, args.out)
    edges = package_edges(nodes)
    print(
        f"wrote {args.out}: {len({n.package for n in nodes})} packages, {len(nodes)} nodes, {len(edges)} arrows"
    )
    for line in skipped:
        print(f"  not resolved: {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
