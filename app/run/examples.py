"""The example missions and trees that ship inside the distribution, found by name from any folder:
`bwi run delivery` is `bwi run <site-packages>/missions/delivery.yaml`; `bwi examples` lists them."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import yaml

from world.diagnostics import Diagnostic, LoadError, choices


def missions_folder() -> Path:
    return Path(str(files("missions")))


def trees_folder() -> Path:
    return Path(str(files("trees")))


def example_missions() -> dict[str, Path]:
    """Shipped mission files by name (the file name without .yaml)."""
    return {p.stem: p for p in sorted(missions_folder().glob("*.yaml"))}


def mission_path(given: str) -> Path:
    """The mission file `given` names: a path if there is such a file, else a shipped example by name."""
    path = Path(given)
    if path.exists() or path.suffix in (".yaml", ".yml") or len(path.parts) > 1:
        return path  # a path (if missing, the loader says so with the file name)
    examples = example_missions()
    if given in examples:
        return examples[given]
    raise LoadError([Diagnostic("<command line>", 1, 1, f"no mission file '{given}' and no example mission of that name"
                                             f"{choices(given, examples, 'examples (bwi examples)')}")])


def describe(path: Path) -> str:
    """The first sentence of a mission's or tree's doc."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError):
        return ""
    doc = " ".join(str(data.get("doc", "")).split()) if isinstance(data, dict) else ""
    return doc.split(". ")[0].rstrip(".") + "." if doc else ""
