"""`bwi world info|check|render`: what a building holds, what a robot cannot do on it (app/cli/world_check.py),
and its picture."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import textwrap
from typing import Any

EXIT_OK, EXIT_INVALID = 0, 2


def add_parser(sub: argparse._SubParsersAction) -> None:
    world = sub.add_parser("world", help="inspect a building")
    wsub = world.add_subparsers(dest="world_command", required=True, metavar="WHAT")
    info = wsub.add_parser("info", help="floors, sizes and counts")
    info.add_argument("building", help="'default', a multimap, a floor's map YAML or a compact building")
    info.add_argument("--json", action="store_true")
    info.add_argument("--people", metavar="FILE", help="a people and items file for it (world/people_file.py)")
    check = wsub.add_parser("check", help="what a robot cannot do on this map, and why (exit 2 on errors)")
    check.add_argument("building", help="'default', a multimap, a floor's map YAML or a compact building")
    check.add_argument("--json", action="store_true", help="print the problems as a JSON list")
    check.add_argument("--people", metavar="FILE", help="a people and items file for it (world/people_file.py)")
    draw = wsub.add_parser("render", help="draw a floor with rooms, doors and objects labelled")
    draw.add_argument("building")
    draw.add_argument("--floor", help="floor name, or 'all' for every floor (default: the first)")
    draw.add_argument("-o", "--output", required=True, metavar="FILE", help="picture file: .png, .svg or .pdf")


def building_info(building) -> dict[str, Any]:
    """Everything a mission can name in a building, for `bwi world info` (and --json)."""
    from world.map_check import joined_groups  # here, not at the top: every `bwi` command's parser reads this module

    floors = [{"name": f.name, "cells": [f.grid.cols, f.grid.rows], "metres": [round(v, 2) for v in f.grid.size_m],
               "resolution": f.grid.resolution} for f in building.floors.values()]
    charger = building.charger
    # `floors` counts like the other keys; the sizes are under `floor_sizes`
    return {"name": building.name, **building.counts(), "floor_sizes": floors,
            "location_list": [{"name": n, "kind": loc.kind, "floor": loc.floor}
                              for n, loc in building.locations.items()],
            "door_list": [{"name": n, "floor": d.floor, "between": list(d.locations), "open": d.open_by_default}
                          for n, d in building.doors.items()],
            "elevator_list": [{"name": n, "floors": e.floors} for n, e in building.elevators.items()],
            "object_list": [{"name": n, "floor": t.floor, "at": [round(t.pose.x, 2), round(t.pose.y, 2)]}
                            for n, t in building.objects.items()],
            "person_list": [{"name": n, "office": p.office, "location": p.location or p.office}
                            for n, p in building.people.items()],
            "charger": None if charger is None else {"floor": charger.floor,
                                                     "at": [round(charger.pose.x, 2), round(charger.pose.y, 2)]},
            # joined without anyone opening a door (open connections, doors open by default, elevators)
            "groups": [{"locations": g.locations, "through": g.through} for g in joined_groups(building)],
            "warnings": [str(w) for w in building.warnings]}


def _info_lines(info: dict[str, Any], width: int) -> list[str]:
    from world.building import KINDS, ROOM_KINDS

    def listing(head: str, names: list[str]) -> list[str]:
        return textwrap.wrap(", ".join(sorted(names)), width, initial_indent=f"    {head}: ",
                             subsequent_indent=" " * (len(head) + 6)) if names else []

    out = [f"{info['name']}: {info['floors']} floor(s), {info['locations']} locations, {info['doors']} doors, "
           f"{info['objects']} objects, {info['elevators']} elevators, {info['people']} people"]
    for f in info["floor_sizes"]:
        out.append(f"  floor {f['name']}: {f['cells'][0]} x {f['cells'][1]} cells, "
                   f"{f['metres'][0]} x {f['metres'][1]} m at {f['resolution']} m/cell")
        for kinds, head in ((ROOM_KINDS, "rooms"), (("corridor",), "corridors"), (("elevator",), "elevator cabs")):
            out += listing(head, [loc["name"] for loc in info["location_list"]
                                  if loc["floor"] == f["name"] and loc["kind"] in kinds])
        out += listing("other places", [loc["name"] for loc in info["location_list"] if loc["floor"] == f["name"]
                                        and loc["kind"] not in KINDS])
        out += listing("doors", [d["name"] + ("" if d["open"] else " (closed)") for d in info["door_list"]
                                 if d["floor"] == f["name"]])
        out += listing("objects", [t["name"] for t in info["object_list"] if t["floor"] == f["name"]])
        out += listing("people", [f"{p['name']} ({p['location']})" for p in info["person_list"]
                                  if any(loc["name"] == p["location"] and loc["floor"] == f["name"]
                                         for loc in info["location_list"])])
        if info["charger"] and info["charger"]["floor"] == f["name"]:
            out.append(f"    charger: at {tuple(info['charger']['at'])}")
    for e in info["elevator_list"]:
        out.append(f"  elevator {e['name']}: floors {', '.join(e['floors'])}")
    if not info["person_list"]:
        out.append("  nobody works here: put people in places with bwi run --person NAME@LOCATION")
    if len(info["groups"]) > 1:
        out.append(f"  {len(info['groups'])} groups of locations, joined by open connections, doors open by default "
                   "and elevators (bwi world check says why):")
        for i, group in enumerate(info["groups"], 1):
            joins = (f", closed doors to another: {', '.join(group['through'])}" if group["through"] else
                     "" if i == 1 else ", nothing joins it to another")
            out.append(f"    group {i}: {len(group['locations'])} location(s){joins}")
            out += textwrap.wrap(", ".join(group["locations"]), width, initial_indent=" " * 6,
                                 subsequent_indent=" " * 6)
    out += [f"  {w}" for w in info["warnings"]]
    return out


def world(args: argparse.Namespace) -> int:
    if args.world_command == "check":  # it reads the files itself: a file it cannot use is a problem it reports
        from app.cli.world_check import check_command

        return check_command(args)
    from world.loader import load_building

    building = load_building(args.building)
    if getattr(args, "people", None):
        from world.people_file import with_people

        building = with_people(building, args.people)
    if args.world_command == "info":
        info = building_info(building)
        if args.json:
            print(json.dumps(info, indent=2))
            return EXIT_OK
        print("\n".join(_info_lines(info, shutil.get_terminal_size((100, 24)).columns)))
        return EXIT_OK
    from world.diagnostics import nearest
    from world.render import output_problem, render_floors

    if problem := output_problem(args.output):
        print(f"bwi world render: {problem}", file=sys.stderr)
        return EXIT_INVALID
    if args.floor == "all":
        floors = list(building.floors)
    elif args.floor is None:
        floors = [next(iter(building.floors))]
    elif args.floor in building.floors:
        floors = [args.floor]
    else:
        print(f"bwi world render: no floor '{args.floor}'{nearest(args.floor, building.floors)}; "
              f"floors: {', '.join(building.floors)}, or all", file=sys.stderr)
        return EXIT_INVALID
    render_floors(building, floors, args.output)
    print(f"wrote {args.output}")
    return EXIT_OK

