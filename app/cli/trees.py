"""`bwi validate`, `bwi skills`, `bwi schema`, `bwi replay`, `bwi render`: tools for tree and mission files."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from world.diagnostics import Diagnostic, LoadError, MissingDataError

EXIT_OK, EXIT_INVALID = 0, 2


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """validate, skills, convert, schema, replay, render."""
    val = sub.add_parser("validate", help="check tree and mission files (folders recursively)")
    val.add_argument("paths", nargs="+", metavar="PATH")

    sk = sub.add_parser("skills", help="list the skills with their ports")
    sk.add_argument("--json", action="store_true", help="machine-readable output")
    sk.add_argument("--groot", metavar="FILE.xml", help="write every skill's BT.CPP node model here, for Groot2's "
                    "palette")

    cv = sub.add_parser("convert", help="convert a tree between YAML and BehaviorTree.CPP v4 XML (Groot2)")
    cv.add_argument("tree", help="tree file (.yaml or .xml)")
    cv.add_argument("--to", choices=["yaml", "xml"], required=True, help="the format to write")
    cv.add_argument("-o", "--output", metavar="FILE", help="write here (to YAML: the main tree; each subtree it uses "
                    "goes beside it as ID.yaml) instead of standard output")

    sc = sub.add_parser("schema", help="write JSON Schemas for tree and mission files")
    sc.add_argument("--out", metavar="DIR", help="write tree.schema.json and mission.schema.json here "
                    "(default: print both as one JSON document)")

    rp = sub.add_parser("replay", help="show the tree with each node's status at a tick of a trace")
    rp.add_argument("trace", help="trace file (.jsonl) from bwi run --trace")
    rp.add_argument("--tick", type=int, help="tick to show (default: the last)")

    rd = sub.add_parser("render", help="draw a tree file")
    rd.add_argument("tree", help="tree file (trees/*.yaml, or BT.CPP .xml)")
    rd.add_argument("--format", choices=["unicode", "dot", "svg"], default="unicode")
    rd.add_argument("-o", "--output", metavar="FILE", help="write here instead of standard output")
    rd.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")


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


def skills(args: argparse.Namespace) -> int:
    from app.trees.palette import skill_listing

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
