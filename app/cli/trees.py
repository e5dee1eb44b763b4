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
    val.add_argument("paths", nargs="+", metavar="PATH", help="files or folders; FILE.xml#ID checks one tree of a "
                     "BT.CPP file (without it, every tree of a file that names no main tree)")
    val.add_argument("--tree", metavar="ID", help="check this tree of each BT.CPP XML file named")

    sk = sub.add_parser("skills", help="list the skills with their ports")
    sk.add_argument("--json", action="store_true", help="machine-readable output")
    sk.add_argument("--groot", metavar="FILE.xml", help="write every skill's BT.CPP node model here, for Groot2's "
                    "palette")

    cv = sub.add_parser("convert", help="convert a tree between YAML and BehaviorTree.CPP v4 XML (Groot2)")
    cv.add_argument("tree", help="tree file (.yaml or .xml, or FILE.xml#ID: that tree as the main one)")
    cv.add_argument("--tree", dest="tree_id", metavar="ID", help="of a BT.CPP XML file, the tree that is the main one")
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
    rd.add_argument("tree", help="tree file (trees/*.yaml, or BT.CPP .xml, FILE.xml#ID for one of its trees)")
    rd.add_argument("--tree", dest="tree_id", metavar="ID", help="of a BT.CPP XML file, the tree to draw")
    rd.add_argument("--format", choices=["unicode", "dot", "svg"], default="unicode")
    rd.add_argument("-o", "--output", metavar="FILE", help="write here instead of standard output")
    rd.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")


def pick_tree(raw: str, tree_id: str | None) -> str:
    """The tree a command is given: FILE, FILE.xml#ID, or FILE.xml with --tree ID (as FILE.xml#ID).
    Raise LoadError for a file that is not there, --tree on a YAML file, or two different picks."""
    from app.trees.source import is_xml, tree_ref

    file, picked = tree_ref(raw)
    if not Path(file).is_file():
        raise LoadError([Diagnostic(file, 1, 1, "no such file")])
    if tree_id is None:
        return raw
    if not is_xml(file):
        raise LoadError([Diagnostic(file, 1, 1, f"--tree {tree_id}: a YAML file holds one tree; --tree picks one "
                                                "of a BT.CPP XML file")])
    if picked is not None and picked != tree_id:
        raise LoadError([Diagnostic(raw, 1, 1, f"two trees picked: #{picked} and --tree {tree_id}")])
    return f"{file}#{tree_id}"


def yaml_files(paths: list[str], tree_id: str | None = None) -> tuple[list[Path], list[Diagnostic]]:
    """The tree and mission files of `paths` (folders recursively); --tree goes with each XML file named."""
    from app.trees.source import is_xml, tree_ref

    files, missing = [], []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            files.extend(sorted(q for q in p.rglob("*") if q.suffix in (".yaml", ".yml", ".xml") and q.is_file()))
        elif Path(tree_ref(raw)[0]).is_file():
            try:
                files.append(Path(pick_tree(raw, tree_id if is_xml(raw) else None)))
            except LoadError as exc:
                missing.extend(exc.diagnostics)
        else:
            missing.append(Diagnostic(raw, 1, 1, "no such file or folder"))
    if tree_id is not None and not any(is_xml(raw) and not Path(raw).is_dir() for raw in paths):
        missing.append(Diagnostic("<command line>", 1, 1, f"--tree {tree_id}: no BT.CPP XML file is named"))
    return files, missing


def xml_trees_to_check(path: Path) -> list[str]:
    """A BT.CPP file as `validate` checks it: every tree written in it, each as the main tree (BT.CPP
    checks them all, called or not), or the one tree its name picks (FILE.xml#ID)."""
    from app.trees.btcpp.reader import XmlTrees
    from app.trees.source import display_path, tree_ref

    file, picked = tree_ref(path)
    if picked is not None:
        return [str(path)]
    doc = XmlTrees(Path(file))
    if doc.diagnostics:
        return [str(path)]  # the loader reports what is wrong with the file
    own = [t for t in doc.order if doc.trees[t][1] == display_path(Path(file))]
    return [f"{file}#{tree_id}" for tree_id in own] or [str(path)]


def validate_file(path: Path) -> None:
    """Check one file as a tree (it has `root:`) or as a mission; raise LoadError."""
    from app.run.mission import load_mission
    from app.trees.loader import load_tree
    from app.trees.source import is_xml
    from world.yaml_source import YMap, load_yaml

    if is_xml(path):
        problems: list[Diagnostic] = []
        for tree in xml_trees_to_check(path):
            try:
                load_tree(tree, placeholders=True)
            except LoadError as exc:
                problems.extend(d for d in exc.diagnostics if d not in problems)
        if problems:
            raise LoadError(problems)
        return
    data = load_yaml(path)
    if isinstance(data, YMap) and "root" in data:
        load_tree(path, placeholders=True)
    else:
        load_mission(path)


def validate(args: argparse.Namespace) -> int:
    files, problems = yaml_files(args.paths, args.tree)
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

    tree = load_tree(pick_tree(args.tree, args.tree_id), parse_overrides(args.overrides), placeholders=True)
    text = FORMATS[args.format](from_spec(tree.root))
    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text(text if text.endswith("\n") else text + "\n", encoding="utf-8")
    else:
        print(text)
    return EXIT_OK


def refuse_mission(path: Path) -> None:
    """A mission is not a tree: say which tree file it runs, to convert that. (Its building, robots and
    parameters have no place in BT.CPP XML: converting its tree in its stead would lose them unsaid.)"""
    from app.trees.source import display_path
    from world.yaml_source import YMap, load_yaml

    data = load_yaml(path)
    if not isinstance(data, YMap) or "root" in data or "mission" not in data:
        return
    tree = data.get("tree")
    if isinstance(tree, str):
        target = display_path(path.parent / tree)
        raise LoadError([Diagnostic(str(path), *data.key_pos["mission"], f"this is a mission, not a tree; its tree "
                                    f"is {target} (line {data.where('tree')[0]}): bwi convert {target} --to xml")])
    raise LoadError([Diagnostic(str(path), *data.key_pos["mission"], "this is a mission, not a tree, and it names "
                                "no tree: nothing to convert")])


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")


def convert(args: argparse.Namespace) -> int:
    """`bwi convert FILE --to yaml|xml [-o OUT]`: the same tree in the other format."""
    from app.trees.source import is_xml

    picked = pick_tree(args.tree, args.tree_id)
    source = Path(picked)
    if args.to == "xml":
        if is_xml(source):
            raise LoadError([Diagnostic(args.tree, 1, 1, "this tree is XML already (--to yaml converts it)")])
        refuse_mission(source)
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

    files = xml_to_yaml(picked, Path(args.output).name if args.output else None)
    if not args.output:
        if len(files) > 1:
            raise LoadError([Diagnostic(args.tree, 1, 1, f"the file has {len(files)} trees ({', '.join(files)}), "
                                        "each its own YAML file: give -o FILE.yaml (the others go beside it)")])
        sys.stdout.write(next(iter(files.values())))
        return EXIT_OK
    out = Path(args.output)
    names = list(files)
    for name, text in files.items():
        _write(out.parent / name, text)
    print(f"wrote {out}" + (f" and {', '.join(names[1:])} beside it" if names[1:] else ""))
    return EXIT_OK
