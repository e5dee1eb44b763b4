"""The project's layout holds: imports point down (../shared/DESIGN.md), between the top-level packages and
between app's rooms, no module imports itself round a circle, and app's top level holds only its rooms.

Read from the source with `ast` (no import runs): an import inside a function counts as much as one at the
top (it runs too, later); one under `if TYPE_CHECKING:` does not (it never runs)."""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("app", "skills", "dialog", "perception", "world", "hal")

# What each top-level package may import of ours (DESIGN.md: arrows point down).
MAY_IMPORT = {
    "app": {"skills", "dialog", "perception", "world", "hal"},
    "skills": {"dialog", "perception", "world", "hal"},
    "dialog": {"world", "hal"},
    "perception": {"world", "hal"},
    "hal": {"world"},
    "world": set(),
}
# hal's backends never import each other; the navigation stack is used by any backend whose robot has none.
# hal.serve is the simulation served as a ROS robot (`bwi sim serve`): it joins the two, so it is neither.
# hal.backends is where a mission's backend is chosen: it names them all.
HAL_MAY_IMPORT = {
    "hal.sim": {"hal", "hal.nav"},
    "hal.ros": {"hal", "hal.nav"},
    "hal.nav": {"hal"},
    "hal.serve": {"hal", "hal.sim", "hal.ros", "hal.nav"},
    "hal": set(),
}
HAL_CHOOSER = "hal.backends"
# Inside app (DESIGN.md: cli -> {run, view, fleet, sweep} -> trees): the fleet shows its robots in the view,
# and the view, the fleet and the sweep all run missions.
ROOMS_MAY_IMPORT = {
    "cli": {"run", "trees", "view", "fleet", "sweep"},
    "fleet": {"view", "run", "trees"},
    "view": {"run", "trees"},
    "sweep": {"run", "trees"},
    "run": {"trees"},
    "trees": set(),
    "testing": {"run", "trees"},
    "__main__": {"cli"},
}
ROOMS = ("cli", "run", "trees", "view", "fleet", "sweep")
APP_TOP_LEVEL = {"__init__.py", "__main__.py", "testing.py", "__pycache__", *ROOMS}
NO_BACKEND_LIBRARIES = {"pybullet", "pybullet_data", "rospy", "rosgraph", "actionlib", "tf2_ros", "rosbag"}


def _modules() -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


MODULES = _modules()


def _statements(body: list[ast.stmt]):
    """Every statement in `body` and in the blocks under it, but for those under `if TYPE_CHECKING:` (an
    import is a statement: the expressions, most of a module's nodes, need not be walked)."""
    for stmt in body:
        yield stmt
        if isinstance(stmt, ast.If) and "TYPE_CHECKING" in ast.unparse(stmt.test):
            yield from _statements(stmt.orelse)
            continue
        for block in ("body", "orelse", "finalbody", "handlers", "cases"):
            for inner in getattr(stmt, block, None) or ():
                yield from _statements([inner] if isinstance(inner, ast.stmt) else inner.body)


@cache
def _imported(module: str, path: Path) -> frozenset[str]:
    """The dotted names `module` imports (outside `if TYPE_CHECKING:`)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    names: set[str] = set()
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in _statements(tree.body):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(filter(None, [*package.split(".")[: len(package.split(".")) - node.level + 1], base]))
            names.update(f"{base}.{alias.name}" for alias in node.names)
            names.add(base)
    return frozenset(names)


def _ours(name: str) -> str | None:
    """The module of ours that `name` (a module, or a name in one) is, if any."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


@cache  # on first use, not at import: every xdist worker collects this file, one runs its tests
def _edges() -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {}
    for module, path in MODULES.items():
        targets = {_ours(name) for name in _imported(module, path)} - {None, module}
        # A package naming its own modules (skills/__init__ registers every skill) is how it is made, not a circle.
        edges[module] = {t for t in targets if not t.startswith(module + ".")}
    return edges


def _top(module: str) -> str:
    return module.split(".")[0]


def _hal_part(module: str) -> str:
    parts = module.split(".")
    return f"hal.{parts[1]}" if len(parts) > 1 and f"hal.{parts[1]}" in HAL_MAY_IMPORT else "hal"


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_imports_between_the_top_level_packages_point_down():
    wrong = sorted(f"{m} imports {t}" for m, ts in _edges().items() for t in ts
                   if _top(t) != _top(m) and _top(t) not in MAY_IMPORT[_top(m)])
    assert not wrong, "\n".join(wrong)


def test_hal_backends_do_not_import_each_other():
    wrong = sorted(f"{m} imports {t}" for m, ts in _edges().items() if _top(m) == "hal" and m != HAL_CHOOSER
                   for t in ts if _top(t) == "hal" and _hal_part(t) != _hal_part(m)
                   and _hal_part(t) not in HAL_MAY_IMPORT[_hal_part(m)])
    assert not wrong, "\n".join(wrong)


def test_skills_never_import_a_backend_library():
    wrong = sorted(f"{m} imports {name}" for m, path in MODULES.items() if _top(m) == "skills"
                   for name in _imported(m, path) if name.split(".")[0] in NO_BACKEND_LIBRARIES)
    assert not wrong, "\n".join(wrong)


def test_app_rooms_import_downwards():
    wrong = []
    for m, ts in _edges().items():
        if _top(m) != "app" or _room(m) == "__init__":
            continue
        for t in ts:
            if _top(t) == "app" and _room(t) != _room(m) and _room(t) not in ROOMS_MAY_IMPORT[_room(m)]:
                wrong.append(f"{m} imports {t}")
    assert not wrong, "\n".join(sorted(wrong))


def test_no_module_imports_itself_round_a_circle():
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    circles: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in _edges()[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in sorted(_edges()):
        if v not in index:
            visit(v)
    assert not circles, "\n".join(" <-> ".join(c) for c in circles)


def test_app_top_level_holds_only_its_rooms():
    extra = sorted(p.name for p in (ROOT / "app").iterdir() if p.name not in APP_TOP_LEVEL)
    assert not extra, extra


def test_no_file_in_app_is_over_400_lines():
    long = sorted(f"{p.relative_to(ROOT)}: {n}" for p in (ROOT / "app").rglob("*.py")
                  if (n := len(p.read_text(encoding="utf-8").splitlines())) > 400)
    assert not long, long


def test_every_room_says_what_it_is_for_and_what_it_may_import():
    for room in ROOMS:
        doc = ast.get_docstring(ast.parse((ROOT / "app" / room / "__init__.py").read_text(encoding="utf-8")))
        assert doc and "import" in doc.lower(), f"app/{room}/__init__.py"


def test_every_import_the_readme_shows_works():
    import importlib
    import re

    shown = re.findall(r"^from ((?:app|skills|dialog|perception|world|hal)[\w.]*) import ([\w, ]+)$",
                       (ROOT / "README.md").read_text(encoding="utf-8"), re.MULTILINE)
    assert shown, "the README shows no import of ours"
    for module, names in shown:
        imported = importlib.import_module(module)
        for name in names.split(","):
            assert hasattr(imported, name.strip()), f"from {module} import {name.strip()}"
    import app.cli

    assert callable(app.cli.main) and callable(app.cli.entry)  # `bwi = app.cli:entry`, `from app.cli import main`
