"""What the things the arm explores are made of: shape and size, mass, what they hold, friction,
bounciness and colour, from a YAML table (things.yaml beside this file by default).

    things = load_things()
    things["water_bottle_full"].total_mass   # 0.67 kg
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from world.diagnostics import Diagnostics
from world.yaml_source import load_yaml, position_of

THINGS = Path(__file__).with_name("things.yaml")
SIZES = {"cylinder": 2, "box": 3, "sphere": 1}  # numbers in `size`: radius, height / w, d, h / radius
FIELDS = {"shape", "size", "mass", "contents", "friction", "restitution", "color", "ispy"}
OPTIONAL = {"contents", "restitution", "ispy"}


@dataclass(frozen=True)
class Make:
    name: str
    shape: str
    size: tuple[float, ...]
    mass: float  # kg, empty
    contents: float  # kg it holds
    friction: float
    restitution: float
    color: tuple[float, float, float]
    ispy: int | None = None  # the I Spy object it is made like

    @property
    def total_mass(self) -> float:
        return self.mass + self.contents

    @property
    def height(self) -> float:
        return {"cylinder": self.size[-1], "box": self.size[-1], "sphere": 2 * self.size[0]}[self.shape]

    @property
    def width(self) -> float:
        return {"cylinder": 2 * self.size[0], "box": min(self.size[:2]), "sphere": 2 * self.size[0]}[self.shape]


def make_for(name: str, things: dict[str, Make]) -> Make | None:
    """The make of a building's object: by its name without the floor prefix (`o1_mug`: mug), else
    the longest make its name ends with (`o3_red_water_bottle`); None for anything else (a printer)."""
    bare = name.split("_", 1)[1] if "_" in name else name
    if bare in things:
        return things[bare]
    ends = [make for make in things if name.endswith(make)]
    return things[max(ends, key=len)] if ends else None


def load_things(path: Path = THINGS) -> dict[str, Make]:
    """The table of things; a LoadError names the file, line and what is wrong."""
    data = load_yaml(path)
    problems = Diagnostics()
    where = str(path)
    if not isinstance(data, dict):
        problems.add(where, 1, 1, "expected a mapping of thing names to their make")
        problems.raise_if_any()
    things = {}
    for name, spec in data.items():
        line, col = position_of(spec, position_of(name))
        if not isinstance(spec, dict):
            problems.add(where, line, col, f"{name}: expected a mapping with {', '.join(sorted(FIELDS))}")
            continue
        unknown = set(spec) - FIELDS
        missing = FIELDS - set(spec) - OPTIONAL
        if unknown or missing:
            problems.add(where, line, col, f"{name}: " + "; ".join(
                ([f"unknown field(s) {', '.join(sorted(unknown))}"] if unknown else [])
                + ([f"missing {', '.join(sorted(missing))}"] if missing else [])))
            continue
        try:
            things[str(name)] = _make(str(name), spec)
        except (TypeError, ValueError) as error:
            problems.add(where, line, col, f"{name}: {error}")
    problems.raise_if_any()
    return things


def _make(name: str, spec: dict) -> Make:
    shape = spec["shape"]
    if shape not in SIZES:
        raise ValueError(f"shape {shape!r} is not one of {', '.join(SIZES)}")
    size = tuple(float(x) for x in spec["size"])
    if len(size) != SIZES[shape] or min(size) <= 0:
        raise ValueError(f"a {shape} has {SIZES[shape]} positive size number(s), got {list(size)}")
    color = tuple(float(x) for x in spec["color"])
    if len(color) != 3 or not all(0 <= c <= 1 for c in color):
        raise ValueError(f"color is 3 numbers from 0 to 1, got {list(color)}")
    make = Make(name, shape, size, float(spec["mass"]), float(spec.get("contents", 0.0)), float(spec["friction"]),
                float(spec.get("restitution", 0.2)), color, int(spec["ispy"]) if "ispy" in spec else None)  # type: ignore[arg-type]
    if make.mass <= 0 or make.contents < 0 or make.friction < 0 or not 0 <= make.restitution <= 1:
        raise ValueError("mass is positive; contents, friction not negative; restitution from 0 to 1")
    return make
