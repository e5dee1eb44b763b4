"""The `bwi` command: run missions, check and draw trees, list skills, replay traces.

Input mistakes print `file:line:col: message` lines and exit 2; a wrong argument prints
usage and exits 2. Exit codes of `bwi run`: 0 succeeded, 1 failed, 2 invalid input,
130 interrupted (the robot is stopped first).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from world.diagnostics import Diagnostic, LoadError

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_INTERRUPTED = 0, 1, 2, 130


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="bwi", description="bwibots: building-wide service robots.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="run a mission (in simulation by default)")
    run.add_argument("mission", help="mission file (missions/*.yaml)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="override a tree parameter (repeatable)")
    run.add_argument("--building", help="use this building instead of the mission's")
    run.add_argument("--seed", type=int, help="random seed (default: the mission's)")
    run.add_argument("--person", dest="people", action="append", default=[], metavar="NAME@LOCATION",
                     help="put a person in a location (repeatable); new people join the building")
    run.add_argument("--start", metavar="LOCATION", help="start the robot in this location (default: at the charger)")
    run.add_argument("--trace", metavar="FILE", help="write the trace as JSON Lines")
    run.add_argument("--quiet", action="store_true", help="print nothing but errors")
    run.add_argument("--gui", action="store_true", help="open the simulation's window to watch (needs a display)")
    run.add_argument("--interactive", action="store_true",
                     help="answer the robot's questions yourself, at the terminal, for whoever it asks")
    run.add_argument("--speech", action="store_true",
                     help="speak and listen for real: Festival and pocketsphinx (scripts/install-debian.sh)")
    run.add_argument("--plot", metavar="FILE.png", help="draw the robot's route and where it asked on the floor maps")
    run.add_argument("--timings", action="store_true",
                     help="put planner wall times (ms) into the trace (it is then no longer the same on every run)")

    val = sub.add_parser("validate", help="check tree and mission files (folders recursively)")
    val.add_argument("paths", nargs="+", metavar="PATH")

    sk = sub.add_parser("skills", help="list the skills with their ports")
    sk.add_argument("--json", action="store_true", help="machine-readable output")

    sc = sub.add_parser("schema", help="write JSON Schemas for tree and mission files")
    sc.add_argument("--out", metavar="DIR", help="write tree.schema.json and mission.schema.json here "
                    "(default: print both as one JSON document)")

    rp = sub.add_parser("replay", help="show the tree with each node's status at a tick of a trace")
    rp.add_argument("trace", help="trace file (.jsonl) from bwi run --trace")
    rp.add_argument("--tick", type=int, help="tick to show (default: the last)")

    rd = sub.add_parser("render", help="draw a tree file")
    rd.add_argument("tree", help="tree file (trees/*.yaml)")
    rd.add_argument("--format", choices=["unicode", "dot", "svg"], default="unicode")
    rd.add_argument("-o", "--output", metavar="FILE", help="write here instead of standard output")
    rd.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    world = sub.add_parser("world", help="inspect a building")
    wsub = world.add_subparsers(dest="world_command", required=True, metavar="WHAT")
    info = wsub.add_parser("info", help="floors, sizes and counts")
    info.add_argument("building", help="'default', a multimap, a floor's map YAML or a compact building")
    info.add_argument("--json", action="store_true")
    draw = wsub.add_parser("render", help="draw a floor with rooms, doors and objects labelled")
    draw.add_argument("building")
    draw.add_argument("--floor", help="floor name (default: the first)")
    draw.add_argument("-o", "--output", required=True, metavar="FILE", help="image file (.png)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    handler = {"run": _run, "validate": _validate, "skills": _skills, "schema": _schema,
               "replay": _replay, "render": _render, "world": _world}[args.command]
    try:
        return handler(args)
    except LoadError as exc:
        for d in exc.diagnostics:
            print(d, file=sys.stderr)
        return EXIT_INVALID
    except OSError as exc:  # an output path that cannot be written, say
        print(f"bwi {args.command}: {exc.strerror or exc}: {exc.filename or ''}", file=sys.stderr)
        return EXIT_INVALID


def _run(args: argparse.Namespace) -> int:
    from app.mission import load_mission, parse_overrides
    from app.progress import StatusLine
    from app.runner import MissionAborted, Runner
    from hal.sim.world import SimulationError

    mission = load_mission(args.mission, parse_overrides(args.overrides), args.building, args.seed, args.people,
                           args.start)
    if args.interactive:
        mission.world = {**mission.world, "interactive": True}
    if args.speech:
        from dialog.speech import available

        if missing := available():
            print(f"bwi run: --speech needs {missing}", file=sys.stderr)
            return EXIT_INVALID
        mission.world = {**mission.world, "speech": True}
    stream = open(args.trace, "w", encoding="utf-8") if args.trace else None
    try:
        try:
            runner = Runner(mission, trace_stream=stream, keep_trace=False, trace=stream is not None, gui=args.gui,
                            timings=args.timings)
        except SimulationError as exc:
            print(f"bwi run: {exc}", file=sys.stderr)
            return EXIT_INVALID
        started = time.perf_counter()
        status = StatusLine(runner, enabled=not args.quiet)
        try:
            result = runner.run(after_tick=status.tick)
        finally:
            status.close()
        wall = time.perf_counter() - started
    except MissionAborted as exc:
        print(f"bwi: {exc} (the robot was stopped)", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("bwi: interrupted; the robot was stopped", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        if stream is not None:
            stream.close()
    if not args.quiet:
        why = f" ({result.reason})" if result.reason else ""
        print(f"mission {mission.name} {result.outcome}{why} after {result.ticks} ticks, "
              f"{result.time:.1f} s of mission time")
        print("\n".join(runner.summary.lines(result.time, wall)))
    if args.plot:
        from app.route_plot import plot_route

        plot_route(runner.context.building, runner.summary.route, runner.summary.asked, args.plot)
        if not args.quiet:
            print(f"  route: {args.plot}")
    return result.exit_code


def yaml_files(paths: list[str]) -> tuple[list[Path], list[Diagnostic]]:
    files, missing = [], []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            files.extend(sorted(q for q in p.rglob("*") if q.suffix in (".yaml", ".yml") and q.is_file()))
        elif p.is_file():
            files.append(p)
        else:
            missing.append(Diagnostic(raw, 1, 1, "no such file or folder"))
    return files, missing


def validate_file(path: Path) -> None:
    """Check one file as a tree (it has `root:`) or as a mission; raise LoadError."""
    from app.mission import load_mission
    from app.tree_loader import load_tree
    from world.yaml_source import YMap, load_yaml

    data = load_yaml(path)
    if isinstance(data, YMap) and "root" in data:
        load_tree(path, placeholders=True)
    else:
        load_mission(path)


def _validate(args: argparse.Namespace) -> int:
    files, problems = yaml_files(args.paths)
    for f in files:
        try:
            validate_file(f)
        except LoadError as exc:
            problems.extend(exc.diagnostics)
    for d in problems:
        print(d, file=sys.stderr)
    if not problems:
        print(f"{len(files)} file(s) OK")
    return EXIT_INVALID if problems else EXIT_OK


def skill_listing() -> list[dict[str, Any]]:
    from skills.base import skill_types
    from skills.ports import type_name

    out = []
    for tag, cls in skill_types().items():
        def ports(table: dict, direction: str) -> list[dict[str, Any]]:
            return [{"name": n, "direction": direction, "type": type_name(i.data_type),
                     "required": bool(i.required and not i.has_default),
                     "default": i.default_value, "doc": i.description} for n, i in table.items()]
        out.append({"name": tag, "doc": cls.summary(),
                    "ports": ports(cls.input_ports(), "in") + ports(cls.output_ports(), "out")})
    return out


def _skills(args: argparse.Namespace) -> int:
    listing = skill_listing()
    if args.json:
        print(json.dumps(listing, indent=2))
        return EXIT_OK
    for s in listing:
        print(f"{s['name']}: {s['doc']}")
        for p in s["ports"]:
            default = "" if p["default"] is None else f" = {p['default']!r}"
            need = " (required)" if p["required"] else ""
            print(f"    {p['direction']:3} {p['name']}: {p['type']}{default}{need}  {p['doc']}")
    return EXIT_OK


def _schema(args: argparse.Namespace) -> int:
    from app.schema import mission_schema, tree_schema

    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "tree.schema.json").write_text(json.dumps(tree_schema(), indent=2) + "\n")
        (out / "mission.schema.json").write_text(json.dumps(mission_schema(), indent=2) + "\n")
        print(f"wrote {out / 'tree.schema.json'} and {out / 'mission.schema.json'}")
    else:
        print(json.dumps({"tree": tree_schema(), "mission": mission_schema()}, indent=2))
    return EXIT_OK


def _replay(args: argparse.Namespace) -> int:
    from app.render import DrawnNode, unicode
    from app.trace import Trace

    try:
        trace = Trace.load(args.trace)
    except FileNotFoundError:
        raise LoadError([Diagnostic(args.trace, 1, 1, "file not found")]) from None
    except (ValueError, KeyError, TypeError) as exc:
        raise LoadError([Diagnostic(args.trace, 1, 1, f"not a bwi trace: {exc}")]) from None
    tick = trace.last_tick if args.tick is None else args.tick
    if not 0 <= tick <= trace.last_tick:
        raise LoadError([Diagnostic(args.trace, 1, 1, f"--tick {tick} is outside the trace (0..{trace.last_tick})")])
    record = trace.at(tick)
    statuses = trace.statuses(tick)
    print(f"tick {tick}  time {record['time']:.3f} s  mission {trace.header.get('mission', '?')}")
    print(unicode([DrawnNode(n["path"], n["kind"], statuses[n["path"]]) for n in trace.header["tree"]]))
    for event in record.get("events", []):
        print("  event:", json.dumps(event))
    return EXIT_OK


def _render(args: argparse.Namespace) -> int:
    from app.mission import parse_overrides
    from app.render import FORMATS, from_spec
    from app.tree_loader import load_tree

    tree = load_tree(args.tree, parse_overrides(args.overrides), placeholders=True)
    text = FORMATS[args.format](from_spec(tree.root))
    if args.output:
        Path(args.output).write_text(text if text.endswith("\n") else text + "\n", encoding="utf-8")
    else:
        print(text)
    return EXIT_OK


def building_info(building) -> dict[str, Any]:
    floors = [{"name": f.name, "cells": [f.grid.cols, f.grid.rows], "metres": [round(v, 2) for v in f.grid.size_m],
               "resolution": f.grid.resolution} for f in building.floors.values()]
    # `floors` counts like the other keys; the sizes are under `floor_sizes`
    return {"name": building.name, **building.counts(), "floor_sizes": floors}


def _world(args: argparse.Namespace) -> int:
    from world.loader import load_building

    building = load_building(args.building)
    if args.world_command == "info":
        info = building_info(building)
        if args.json:
            print(json.dumps(info, indent=2))
            return EXIT_OK
        print(f"{info['name']}: {info['floors']} floor(s), {info['locations']} locations, {info['doors']} doors, "
              f"{info['objects']} objects, {info['elevators']} elevators, {info['people']} people")
        for f in info["floor_sizes"]:
            print(f"  floor {f['name']}: {f['cells'][0]} x {f['cells'][1]} cells, "
                  f"{f['metres'][0]} x {f['metres'][1]} m at {f['resolution']} m/cell")
        return EXIT_OK
    import cv2

    from world.render import render_floor

    floor = args.floor if args.floor is not None else next(iter(building.floors))
    if floor not in building.floors:
        from world.diagnostics import nearest

        print(f"bwi world render: no floor '{floor}'{nearest(floor, building.floors)}; "
              f"floors: {', '.join(building.floors)}", file=sys.stderr)
        return EXIT_INVALID
    if not cv2.imwrite(args.output, render_floor(building, floor)):
        print(f"bwi world render: cannot write {args.output}", file=sys.stderr)
        return EXIT_INVALID
    print(f"wrote {args.output}")
    return EXIT_OK


def entry() -> None:
    """Console-script entry point."""
    sys.exit(main())
