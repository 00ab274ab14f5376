"""The package's shape, read from its own imports: the rooms of ``mp_gym`` (top-level modules and
subpackages) form no import loop, counting imports inside functions; the abstract rooms stay free
of MuJoCo; no module grows past 600 lines; ``import mp_gym`` stays cheap."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import mp_gym

PACKAGE = Path(mp_gym.__file__).parent
#: The rooms a plan author's tools need: no physics below them.
ABSTRACT = ("vocabulary", "asm", "execution", "translation", "errors")
MAX_LINES = 600

#: The layer table (README "Layout"): each room and the rooms it may import, bottom up. A new
#: import between rooms is a design decision: add it here, where the reviewer sees it.
MAY_IMPORT = {
    # the ground: no physics, no project rooms but errors
    "errors": set(),
    "paths": set(),
    "outputs": {"errors"},  # where a command writes, checked before it runs
    "geometry": set(),
    "seeding": {"errors"},
    "numerics": set(),  # stdlib only: it runs before NumPy loads
    "provenance": {"numerics", "seeding"},
    # abstract: the paradigm, MuJoCo-free
    "vocabulary": {"errors"},
    "asm": {"errors", "vocabulary"},
    "execution": {"vocabulary"},
    "translation": {"asm", "errors", "execution", "vocabulary"},
    # physical: MuJoCo robots, worlds, controllers and what observes them
    "robot": {"errors", "mujoco", "paths", "seeding", "vocabulary"},
    "world": {"errors", "mujoco", "paths", "vocabulary"},
    "controllers": {"errors", "robot", "vocabulary"},
    "faults": {"errors", "mujoco", "robot", "seeding"},
    "recording": {"errors"},
    "video": {"errors", "mujoco", "recording"},
    "perception": {"geometry", "mujoco", "robot"},
    # an embodiment: a robot's name map and its factory table
    "embodiments": {"controllers", "errors", "execution", "robot", "translation", "vocabulary"},
    # a robot in a world, ready to run FSMs (shared by the envs and run_asm)
    "session": {"embodiments", "mujoco", "paths", "robot", "seeding", "world"},
    # the Gymnasium envs, and what runs on them
    "envs": {
        "asm",
        "embodiments",
        "errors",
        "execution",
        "geometry",
        "mujoco",
        "perception",
        "robot",
        "seeding",
        "session",
        "translation",
        "video",
        "vocabulary",
        "world",
    },
    "strategies": {"envs", "geometry", "perception", "seeding", "vocabulary"},
    "wrappers": {"envs", "errors", "geometry", "perception", "seeding", "strategies"},
    # the hybrid-action policy for SB3's PPO (torch): the action layout of the envs
    "hybrid_ppo": {"envs", "errors", "vocabulary"},
    "rollout": {
        "asm",
        "embodiments",
        "envs",
        "errors",
        "execution",
        "faults",
        "recording",
        "session",
        "translation",
        "video",
        "world",
    },
    # experiments, tools and the front doors
    "experiments": {
        "embodiments",
        "envs",
        "errors",
        "numerics",  # a Ray cluster's workers are given the pinned kernels
        "outputs",
        "paths",
        "provenance",
        "rollout",
        "strategies",
    },
    "bench_report": {"robot"},
    "bench": {
        "bench_report",
        "envs",
        "errors",
        "experiments",
        "mujoco",
        "outputs",
        "provenance",
        "robot",
    },
    "draw": {"asm", "errors", "recording", "vocabulary"},
    "reference": {"embodiments", "envs", "wrappers"},
    "cli": {
        "asm",
        "bench",
        "draw",
        "embodiments",
        "envs",
        "errors",
        "experiments",
        "outputs",
        "paths",
        "provenance",
        "recording",
        "rollout",
        "translation",  # check: a plan's --set bindings, with or without an embodiment
        "vocabulary",
    },
    "__init__": {"asm", "embodiments", "envs", "errors", "numerics", "rollout", "vocabulary"},
}


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported(path: Path) -> set[str]:
    """Every module ``path`` imports, anywhere in it (functions included), as absolute names."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def _room(module: str) -> str | None:
    """The room of an ``mp_gym`` module (``mp_gym.robot.arm`` -> ``robot``), None outside."""
    parts = module.split(".")
    if parts[0] != "mp_gym" or len(parts) < 2:
        return None
    room = parts[1]
    exists = (PACKAGE / room).is_dir() or (PACKAGE / f"{room}.py").is_file()
    return room if exists else None


def room_graph() -> dict[str, dict[str, set[str]]]:
    """room -> imported room (or ``mujoco``) -> the files that import it."""
    graph: dict[str, dict[str, set[str]]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        source = _room(_module_name(path)) or "__init__"
        edges = graph.setdefault(source, {})
        for module in _imported(path):
            target = "mujoco" if module.split(".")[0] == "mujoco" else _room(module)
            if target is not None and target != source:
                edges.setdefault(target, set()).add(str(path.relative_to(PACKAGE.parent)))
    return graph


def _loops(graph: dict[str, dict[str, set[str]]]) -> list[list[str]]:
    """Strongly connected components of more than one room (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    loops: list[list[str]] = []

    def visit(room: str) -> None:
        index[room] = low[room] = len(index)
        stack.append(room)
        for other in graph.get(room, {}):
            if other not in index:
                visit(other)
                low[room] = min(low[room], low[other])
            elif other in stack:
                low[room] = min(low[room], index[other])
        if low[room] == index[room]:
            component = []
            while True:
                other = stack.pop()
                component.append(other)
                if other == room:
                    break
            if len(component) > 1:
                loops.append(sorted(component))

    for room in list(graph):
        if room not in index:
            visit(room)
    return loops


def test_no_two_rooms_import_each_other():
    graph = room_graph()
    loops = _loops(graph)
    detail = [
        f"{a} -> {b} ({', '.join(sorted(files))})"
        for loop in loops
        for a in loop
        for b, files in graph.get(a, {}).items()
        if b in loop
    ]
    assert not loops, "rooms importing each other: " + "; ".join(detail)


def test_every_room_imports_only_what_the_layer_table_allows():
    graph = room_graph()
    assert set(graph) == set(MAY_IMPORT), "a room was added or removed: give it a row in MAY_IMPORT"
    extra = {
        f"{room} -> {other}": sorted(files)
        for room, edges in graph.items()
        for other, files in edges.items()
        if other not in MAY_IMPORT[room]
    }
    assert not extra, f"imports the layer table does not allow: {extra}"


def test_the_layer_table_itself_has_no_loop():
    table = {room: {other: set() for other in allowed} for room, allowed in MAY_IMPORT.items()}
    assert _loops(table) == []


def test_the_loop_finder_finds_a_loop():
    assert _loops({"a": {"b": set()}, "b": {"c": set()}, "c": {"a": set()}}) == [["a", "b", "c"]]
    assert _loops({"a": {"b": set()}, "b": {}}) == []


def test_abstract_rooms_do_not_import_mujoco():
    graph = room_graph()
    offenders = {
        room: sorted(graph[room]["mujoco"]) for room in ABSTRACT if "mujoco" in graph.get(room, {})
    }
    assert not offenders, f"abstract rooms importing mujoco: {offenders}"
    assert all(room in graph for room in ABSTRACT), "an abstract room was renamed: update ABSTRACT"


def test_no_module_is_over_600_lines():
    long = {
        str(p.relative_to(PACKAGE.parent)): n
        for p in PACKAGE.rglob("*.py")
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert not long, f"modules over {MAX_LINES} lines (split them by what they do): {long}"


def test_importing_mp_gym_does_not_import_mujoco():
    """``import mp_gym`` (and reading or checking an ASM) must not pay for the physics."""
    code = (
        "import sys, mp_gym; mp_gym.load_asm('asm/grasp_lift.xml'); print('mujoco' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=PACKAGE.parent,
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == "False"
