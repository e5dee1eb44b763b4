"""`bwi validate`, `bwi skills`, `bwi schema`, `bwi replay`, `bwi render`: tools for tree and mission files."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from world.diagnostics import Diagnostic, LoadError, MissingDataError

EXIT_OK, EXIT_INVALID = 0, 2


def yaml_files(paths: list[str]) -> tuple[list[Path], list[Diagnostic]]:
    files, missing = [], []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            files.extend(sorted(q for q in p.rglob("*") if q.suffix in (".yaml", ".yml", ".xml") and q.is_file()))
        elif p.is_file():
            files.append(p)
        else:
            missing.append(Diagnostic(raw, 1, 1, "no such file or folder"))
    return files, missing


def validate_file(path: Path) -> None:
    """Check one file as a tree (it has `root:`) or as a mission; raise LoadError."""
    from app.run.mission import load_mission
    from app.trees.loader import load_tree
    from app.trees.source import is_xml
    from world.yaml_source import YMap, load_yaml

    if is_xml(path):
        load_tree(path, placeholders=True)
        return
    data = load_yaml(path)
    if isinstance(data, YMap) and "root" in data:
        load_tree(path, placeholders=True)
    else:
        load_mission(path)


def validate(args: argparse.Namespace) -> int:
    files, problems = yaml_files(args.paths)
    for f in files:
        try:
            validate_file(f)
        except MissingDataError as exc:  # the file is right; it names data this machine has not got
            for d in exc.diagnostics:
                print(f"note: {d} (checked without it)", file=sys.stderr)
        except LoadError as exc:
            problems.extend(exc.diagnostics)
    # A tree used by several missions is checked with each of them: say each problem once.
    problems = sorted(set(problems))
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


def skills(args: argparse.Namespace) -> int:
    if args.groot:
        from app.trees.btcpp.writer import skills_model

        _write(Path(args.groot), skills_model())
        print(f"wrote {args.groot}: the node models of {len(skill_listing())} skills, for Groot2's palette")
        return EXIT_OK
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


def schema(args: argparse.Namespace) -> int:
    from app.run.mission_schema import mission_schema
    from app.trees.schema import tree_schema

    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "tree.schema.json").write_text(json.dumps(tree_schema(), indent=2) + "\n")
        (out / "mission.schema.json").write_text(json.dumps(mission_schema(), indent=2) + "\n")
        print(f"wrote {out / 'tree.schema.json'} and {out / 'mission.schema.json'}")
    else:
        print(json.dumps({"tree": tree_schema(), "mission": mission_schema()}, indent=2))
    return EXIT_OK


def replay(args: argparse.Namespace) -> int:
    from app.run.trace import Trace, read_records
    from app.trees.render import DrawnNode, unicode

    records, problems = read_records(args.trace)  # as far as it is good, as bwi view --replay reads it
    for problem in problems:
        print(problem, file=sys.stderr)
    trace = Trace(records)
    tick = trace.last_tick if args.tick is None else args.tick
    if not 0 <= tick <= trace.last_tick:
        raise LoadError([Diagnostic(args.trace, 1, 1, f"--tick {tick} is outside the trace (0..{trace.last_tick}"
                                                      f"{' read' if problems else ''})")])
    record = trace.at(tick)
    statuses = trace.statuses(tick)
    print(f"tick {tick}  time {record['time']:.3f} s  mission {trace.header.get('mission', '?')}")
    print(unicode([DrawnNode(n["path"], n["kind"], statuses[n["path"]]) for n in trace.header["tree"]]))
    for event in record.get("events", []):
        print("  event:", json.dumps(event))
    return EXIT_OK


def render(args: argparse.Namespace) -> int:
    from app.run.mission import parse_overrides
    from app.trees.loader import load_tree
    from app.trees.render import FORMATS, from_spec

    tree = load_tree(args.tree, parse_overrides(args.overrides), placeholders=True)
    text = FORMATS[args.format](from_spec(tree.root))
    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text(text if text.endswith("\n") else text + "\n", encoding="utf-8")
    else:
        print(text)
    return EXIT_OK


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")


def convert(args: argparse.Namespace) -> int:
    """`bwi convert FILE --to yaml|xml [-o OUT]`: the same tree in the other format."""
    from app.trees.source import is_xml

    source = Path(args.tree)
    if not source.is_file():
        raise LoadError([Diagnostic(args.tree, 1, 1, "no such file")])
    if args.to == "xml":
        if is_xml(source):
            raise LoadError([Diagnostic(args.tree, 1, 1, "this tree is XML already (--to yaml converts it)")])
        from app.trees.btcpp.writer import tree_to_xml

        text = tree_to_xml(source)
        if args.output:
            _write(Path(args.output), text)
        else:
            sys.stdout.write(text)
        return EXIT_OK
    if not is_xml(source):
        raise LoadError([Diagnostic(args.tree, 1, 1, "this tree is YAML already (--to xml converts it)")])
    from app.trees.btcpp.to_yaml import xml_to_yaml

    files = xml_to_yaml(source)
    if not args.output:
        if len(files) > 1:
            raise LoadError([Diagnostic(args.tree, 1, 1, f"the tree uses {len(files) - 1} subtree(s), each its own "
                                        "YAML file: give -o FILE.yaml (they go beside it)")])
        sys.stdout.write(next(iter(files.values())))
        return EXIT_OK
    out = Path(args.output)
    names = list(files)
    for name, text in files.items():
        _write(out if name == names[0] else out.parent / name, text)
    print(f"wrote {out}" + (f" and {', '.join(names[1:])} beside it" if names[1:] else ""))
    return EXIT_OK
