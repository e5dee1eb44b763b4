"""Write the dialog study's building (Thomason et al., ICRA 2019) in our compact format: GDC floor 3's
real map (its rooms' polygons, doors and openings, read by world/bwi_format.py) with the study's words
from its corpus: room kinds (ispy_setting/static_facts.txt), people with full names, titles,
nicknames and offices (www/index.php's directory and the `possesses` facts), the objects to bring
(`oidx_N`, named by the study's nouns their annotations make true) and `north: 270` (the workers'
floor plan is GDC 3 turned by 180 degrees), checked against the study's northof/eastof facts.

    python scripts/study_building.py --corpus /work/corpus/gda --out /tmp/study.yaml

The output is a fixture made at run time from the fetched corpus: never commit it.
"""

from __future__ import annotations

import argparse
import math
import pickle
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from shapely.geometry import Point, Polygon
from shapely.ops import nearest_points

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dialog.language.corpus import CorpusError, item_id, room_id, study_folder, study_people  # noqa: E402
from world.building import Building  # noqa: E402
from world.diagnostics import LoadError  # noqa: E402
from world.loader import load_building  # noqa: E402

GDC3 = "data://utexas_gdc/maps/real/3/3.yaml"
NORTH = 270.0  # the study's north as a map heading: its plan is the map turned by 180 degrees
KINDS = {"office": "office", "lab": "lab", "conference": "conference room", "kitchen": "kitchen",
         "lounge": "lounge", "pod": "pod", "printer": "printer room"}
CORRIDOR = re.compile(r"^l\d_\d00$")  # GDC numbers its corridors x00 (l3_400, l3_500, ...)
FACT = re.compile(r"^(\w+)\(([^)]*)\)\s*$")
WALL = 0.2


@dataclass
class StudyFacts:
    """What ispy_setting/static_facts.txt says, in our names."""

    kinds: dict[str, str] = field(default_factory=dict)  # room -> kind
    owners: dict[str, str] = field(default_factory=dict)  # person letter -> room
    directions: list[tuple[str, str, str]] = field(default_factory=list)  # (northof|eastof|..., a, b)


def read_facts(path: Path) -> StudyFacts:
    facts = StudyFacts()
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        match = FACT.match(line)
        if not match:
            raise CorpusError(f"{path}:{number}:1: not a fact: {line!r}")
        name, args = match.group(1), [a.strip() for a in match.group(2).split(",")]
        if name in KINDS and len(args) == 1:
            facts.kinds[room_id(args[0])] = KINDS[name]
        elif name == "possesses" and len(args) == 2:
            facts.owners[args[0]] = room_id(args[1])
        elif name in ("northof", "southof", "eastof", "westof") and len(args) == 2:
            facts.directions.append((name, room_id(args[0]), room_id(args[1])))
    return facts


def agreement(facts: StudyFacts, building: Building, north: float) -> float:
    """The share of the study's directional facts ("A is north of B") that the rooms' centres agree
    with, north being the map heading `north` (degrees counterclockwise from +x)."""
    headings = {"northof": north, "eastof": north - 90, "southof": north + 180, "westof": north + 90}
    agree = 0
    for relation, a, b in facts.directions:
        theta = math.radians(headings[relation])
        (ax, ay), (bx, by) = building.locations[a].centre, building.locations[b].centre
        agree += (ax - bx) * math.cos(theta) + (ay - by) * math.sin(theta) > 0
    return agree / max(len(facts.directions), 1)


class _Safe(pickle.Unpickler):
    """The study's annotation pickles hold lists of numpy integers: nothing else is let in."""

    ALLOWED = {("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"), ("numpy", "dtype")}

    def find_class(self, module: str, name: str):
        if (module, name) not in self.ALLOWED:
            raise pickle.UnpicklingError(f"refusing {module}.{name}")
        return super().find_class(module, name)


def study_nouns(root: Path) -> set[str]:
    """The study's nouns for objects: its lexicon's bare nouns (`W :- N : W`) whose type is <i,t>."""
    parsing = root / "ispy_setting" / "parsing_resources"
    typed = {m.group(1) for m in re.finditer(r"^([\w-]+):<i,t>\s*$", (parsing / "ont.txt").read_text(), re.M)}
    nouns = {m.group(1) for m in re.finditer(r"^([\w-]+) :- N : ([\w-]+)\s*$", (parsing / "mturk_lex.txt").read_text(),
                                             re.M) if m.group(1) == m.group(2)}
    return nouns & typed


def items(root: Path) -> dict[str, dict]:
    """The study's objects (www/images/objects/oidx_N.jpg), each with the study's nouns its annotations
    make true (of fewer than half the objects) as its aliases."""
    objects = sorted((int(p.stem.split("_")[1]) for p in (root / "www" / "images" / "objects").glob("oidx_*.jpg")))
    if not objects:
        raise CorpusError(f"{root}/www/images/objects: no oidx_N.jpg")
    source = root / "ispy_setting" / "perception_resources" / "source"
    aliases: dict[int, list[str]] = {n: [] for n in objects}
    try:
        with open(source / "predicates.pickle", "rb") as f:
            predicates = _Safe(f, encoding="latin1").load()
        with open(source / "full_annotations.pickle", "rb") as f:
            annotations = _Safe(f, encoding="latin1").load()
        nouns = study_nouns(root)
        true_of = {n: {w for w, mark in zip(predicates, annotations.get(n, [])) if int(mark) and w in nouns}
                   for n in objects}
        # A noun true of half the objects or more ("object", "container") tells none of them apart.
        telling = {w for w in nouns if 2 * sum(w in words for words in true_of.values()) < len(objects)}
        aliases = {n: sorted(true_of[n] & telling) for n in objects}
    except (OSError, pickle.UnpicklingError, EOFError) as exc:
        print(f"warning: {source}: {exc}; the items have no aliases", file=sys.stderr)
    return {item_id(f"oidx_{n}"): ({"aliases": aliases[n]} if aliases[n] else None) for n in objects}


def people(root: Path, facts: StudyFacts, building: Building) -> dict[str, dict]:
    out = {}
    for letter, person in study_people(root).items():
        office = facts.owners.get(letter)
        if office not in building.locations:
            raise CorpusError(f"{root}/ispy_setting/static_facts.txt: {person.full_name} ({letter}) has no office "
                              "on the map")
        entry: dict = {"office": office, "full_name": person.full_name}
        # The workers' plan shows each office's owner by letter ("bring it to W"): a name of theirs too.
        entry["nicknames"] = [*person.nicknames, letter.upper()]
        if person.title:
            entry["title"] = person.title
        out[person.id] = entry
    return out


def _point(p) -> list[float]:
    return [round(float(p[0]), 3), round(float(p[1]), 3)]


def doors(building: Building) -> dict[str, dict]:
    """The map's doors, each at the point of the two rooms' outlines nearest its centre, and a doorway
    (no leaf) where the map joins two locations without a door, on their shared outline."""
    shapes = {n: Polygon(loc.polygon).buffer(0) for n, loc in building.locations.items() if len(loc.polygon) >= 3}
    out: dict[str, dict] = {}
    for door in building.doors.values():
        sides = [s for s in door.approach if s in shapes]
        if len(sides) != 2:
            continue
        a, b = (shapes[s] for s in sides)
        centre = Point(door.centre)
        # The door's centre, moved onto the outline the two rooms share (where the compact format's wall is).
        shared = a.boundary.intersection(b.buffer(WALL / 2)) if a.boundary.distance(centre) > WALL / 2 else None
        at = nearest_points(shared, centre)[0] if shared is not None and not shared.is_empty else centre
        out[door.name] = {"between": sides, "at": _point((at.x, at.y)),
                          "width": round(min(max(door.width, 0.6), 2.0), 2)}
    joined = {frozenset((a, b)) for a, bs in building.connectivity.items() for b in bs}
    for pair in sorted(joined, key=sorted):
        a, b = sorted(pair)
        if a not in shapes or b not in shapes or building.door_between(a, b) is not None:
            continue
        shared = shapes[a].buffer(WALL).intersection(shapes[b].buffer(WALL))
        if shared.is_empty:
            continue
        span = max(shared.bounds[2] - shared.bounds[0], shared.bounds[3] - shared.bounds[1])
        at = nearest_points(shapes[a].boundary, shared.centroid)[0]
        out[f"open_{a}_{b}"] = {"between": [a, b], "at": _point((at.x, at.y)),
                                "width": round(min(max(span * 0.6, 0.6), 3.0), 2), "leaf": False}
    return out


def rooms(building: Building, facts: StudyFacts) -> dict[str, dict]:
    out = {}
    for name, location in building.locations.items():
        kind = facts.kinds.get(name) or ("corridor" if CORRIDOR.match(name) else location.kind)
        entry: dict = {"polygon": [_point(p) for p in location.polygon], "kind": kind}
        if name in facts.kinds:  # the study's own rooms: the number its plan shows
            entry["names"] = [name[1] + name[3:]]
        out[name] = entry
    return out


def write(corpus: Path, out: Path, source: str = GDC3) -> tuple[Building, float, list[str]]:
    """Write the study's building to `out`; the building as loaded, the agreement of north and the
    doors left out."""
    floor = load_building(source)
    facts = read_facts(corpus / "ispy_setting" / "static_facts.txt")
    missing = sorted(set(facts.kinds) - set(floor.locations))
    if missing:
        raise CorpusError(f"the map {source} has no {', '.join(missing)}")
    fraction = agreement(facts, floor, NORTH)
    data = {"building": "gdc3_study", "resolution": 0.05, "wall": WALL, "north": NORTH,
            "floors": {"3": {"rooms": rooms(floor, facts), "doors": doors(floor)}},
            "people": people(corpus, facts, floor), "items": items(corpus)}
    dropped: list[str] = []
    for _ in range(5):  # a door the compact rules refuse (no shared wall, no room to approach) is left out
        out.write_text(yaml.safe_dump(data, sort_keys=False, width=120), encoding="utf-8")
        try:
            return load_building(out), fraction, dropped
        except LoadError as error:
            bad = {m.group(1) for d in error.diagnostics for m in [re.match(r"door '([^']+)'", d.message)] if m}
            if not bad:
                raise
            for d in error.diagnostics:
                print(f"note: {d.message}", file=sys.stderr)
            dropped += sorted(bad)
            for name in bad:
                data["floors"]["3"]["doors"].pop(name, None)
    raise CorpusError(f"{out}: doors still refused after leaving out {', '.join(dropped)}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--corpus", required=True, type=Path, help="the study's folder (grounded_dialog_agent)")
    parser.add_argument("--out", required=True, type=Path, help="the compact building file to write")
    parser.add_argument("--map", default=GDC3, help="GDC floor 3's map YAML (default: %(default)s)")
    args = parser.parse_args(argv)
    try:
        building, fraction, dropped = write(study_folder(args.corpus, ("www", "ispy_setting")), args.out, args.map)
    except OSError as exc:  # an --out that cannot be written, a corpus file that cannot be read
        print(f"error: {exc.filename or args.out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except (CorpusError, LoadError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    study = [n for n, loc in building.locations.items() if loc.names]
    print(f"{args.out}: {len(building.locations)} locations ({len(study)} the study's), {len(building.doors)} doors "
          f"({len(dropped)} left out: {', '.join(dropped) or 'none'}), {len(building.people)} people, "
          f"{len(building.items)} items; north {NORTH:g}: "
          f"{fraction:.2f} of the study's directional facts agree with the rooms' centres "
          f"(north 90: {agreement(read_facts(args.corpus / 'ispy_setting' / 'static_facts.txt'), building, 90):.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
