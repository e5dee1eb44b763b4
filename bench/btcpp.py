"""Our BehaviorTree.CPP XML against the real BT.CPP 4.8.2 (tests/real_btcpp.py; scripts/build-btcpp.sh),
or against another BT.CPP (`--btcpp-source DIR`, e.g. 4.10.0 fetched from GitHub, built with the same
harness by `scripts/build-btcpp.sh DIR`; or `--btcpp BINARY`, a harness built so). The engine given is the
judge of every figure; 4.8.2 (when built) judges the outside files too, and the table shows both engines'
counts side by side and, document by document, where the two BT.CPPs differ.

Four figures, all measured in this run:

- outside files: every `.xml` file under the folders given, and every XML document in a C++ raw
  string (`R"(...)"` holding `<root`) of their `.cpp`/`.h`/`.hpp` files (BT.CPP's examples and tests
  hold most of theirs there). Each is loaded by BT.CPP (unknown node IDs registered as scripted
  placeholders, so its verdict is on the structure) and by our reader. `read`: we read it;
  `refused_as_btcpp`: both refuse; `refused_where_btcpp_accepts` (goal 0): we refuse for a reason
  other than nodes we lack; `read_where_btcpp_refuses` (goal 0); `unknown_nodes`: BT.CPP accepts,
  we refuse only for node IDs we do not have (the commonest listed as `missing_ids`).
- ours_in_btcpp: our trees (trees/*.yaml, with the values of the missions that run them) written as
  XML, loaded with every skill registered from the model we write, ticked by BT.CPP to the end with
  every leaf RUNNING then SUCCESS, no input unreadable (goal: all 13).
- differential: `--trees` random trees of BT.CPP's built-ins with pre/post conditions, drawn by the
  differential test's hypothesis strategy (tests/btcpp_trees.py, derandomized: the same trees each run;
  judged by 4.10, with its TryCatch and the update decorators over any child)
  and ticked 6 times by both engines (tests/btcpp_ticks.py); `mismatches` (goal 0), with the first few.
- ticks_per_second: one tree (a reactive sequence over fallbacks, 16 nodes, every scripted leaf
  RUNNING or FAILURE for ever) ticked `--ticks` times by each engine, `--repeats` times: median and
  spread (min, max). BT.CPP's time is measured inside the program around its tick loop (the process
  start and the file's loading not counted); ours is `Runner.tick()` on the simulated clock with no
  robot (the tree, the clock, the trace recorder), the mission's loading not counted.

    python bench/btcpp.py --outside DIR [DIR ...] [--btcpp-source DIR | --btcpp BINARY] [--trees 300]
        [--ticks 20000] [--repeats 5] [--json FILE]

JSON: engine (the judge's BT.CPP version), outside {files, read, refused_as_btcpp, refused_where_btcpp_accepts,
read_where_btcpp_refuses, unknown_nodes, missing_ids, disagreements, by_engine {version: the five counts},
engines_differ [{file, ours, VERSION: verdict, ...}]}, ours_in_btcpp {trees, ticked, failed}, differential
{trees, mismatches, first}, ticks_per_second {btcpp_median, btcpp_spread, ours_median, ours_spread, ratio}.
"""

from __future__ import annotations

import argparse
import collections
import json
import re
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from hypothesis import HealthCheck, Phase, given, settings

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.run.runner import Runner  # noqa: E402
from app.testing import tree_mission  # noqa: E402
from app.trees.btcpp.writer import skills_model, tree_to_xml  # noqa: E402
from app.trees.loader import load_tree  # noqa: E402
from tests.btcpp_ticks import disagreement, document  # noqa: E402
from tests.btcpp_trees import TREES as RANDOM_TREES  # noqa: E402
from tests.btcpp_trees import TREES_410, named  # noqa: E402
from tests.real_btcpp import BINARY, run_btcpp, version  # noqa: E402
from tests.test_btcpp import TREES, mission_values  # noqa: E402
from world.diagnostics import LoadError  # noqa: E402

RAW_STRING = re.compile(r'R"([A-Za-z_]{0,16})\((.*?)\)\1"', re.S)
UNKNOWN_ID = re.compile(r"unknown node ID '([^']+)'")
SPEED_TREE = """<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T"><ReactiveSequence>
{fallbacks}</ReactiveSequence></BehaviorTree></root>"""
FALLBACK = ('<Fallback><Scripted name="no{i}" statuses="failure"/><Scripted name="nay{i}" statuses="failure"/>'
            '<Scripted name="go{i}" statuses="running"/></Fallback>')


def outside_documents(folders: list[Path]) -> list[tuple[str, str]]:
    """(where, XML text) of every document under `folders`."""
    found = []
    for folder in folders:
        for path in sorted(folder.rglob("*")):
            if path.suffix == ".xml":
                found.append((str(path), path.read_text(errors="replace")))
            elif path.suffix in (".cpp", ".h", ".hpp"):
                for n, match in enumerate(RAW_STRING.finditer(path.read_text(errors="replace"))):
                    if "<root" in match.group(2):
                        found.append((f"{path}#{n}", match.group(2)))
    return found


@dataclass(frozen=True)
class Engine:
    """One BT.CPP: its release and the harness built against it."""

    version: str
    binary: Path


KINDS = ("read", "refused_as_btcpp", "refused_where_btcpp_accepts", "read_where_btcpp_refuses", "unknown_nodes")


def verdict(problems: list[str], refused: str) -> str:
    """Which of KINDS a document is: what we did with it (`problems`: why we refused it) against BT.CPP."""
    unknown = [p for p in problems if UNKNOWN_ID.search(p)]
    if not problems:
        return "read" if not refused else "read_where_btcpp_refuses"
    if refused:
        return "refused_as_btcpp"
    return "unknown_nodes" if len(unknown) == len(problems) else "refused_where_btcpp_accepts"


def outside(folders: list[Path], scratch: Path, engines: list[Engine]) -> dict:
    """Every outside document read by us and loaded by each engine; the first engine is the judge."""
    tallies = {e.version: collections.Counter() for e in engines}
    missing: collections.Counter[str] = collections.Counter()
    disagreements, differ = [], []
    documents = outside_documents(folders)
    for n, (where, text) in enumerate(documents):
        folder = scratch / f"doc{n}"
        folder.mkdir()
        xml = folder / (Path(where.split("#")[0]).stem + ".xml")
        xml.write_text(text)
        try:
            load_tree(xml, placeholders=True)
            problems: list[str] = []
        except LoadError as error:  # said without the scratch folder: `doc12/x.xml:3:4: ...` -> `x.xml:3:4: ...`
            problems = [str(d).replace(f"{folder}/", "") for d in error.diagnostics] or [str(error)]
        theirs = {e.version: run_btcpp(xml, placeholders=True, ticks=0, binary=e.binary).refused for e in engines}
        for engine in engines:
            tallies[engine.version][verdict(problems, theirs[engine.version])] += 1
        judge = engines[0].version
        kind = verdict(problems, theirs[judge])
        if kind == "unknown_nodes":
            missing.update({m.group(1) for p in problems if (m := UNKNOWN_ID.search(p))})
        if kind in ("read_where_btcpp_refuses", "refused_where_btcpp_accepts"):
            disagreements.append({"file": where, "ours": problems[:3], "btcpp": theirs[judge]})
        if len({bool(r) for r in theirs.values()}) > 1:
            differ.append({"file": where, "ours": "read" if not problems else problems[0],
                           **{v: f"refuses: {r}" if r else "accepts" for v, r in theirs.items()}})
    return {"files": len(documents), **{k: tallies[engines[0].version][k] for k in KINDS},
            "missing_ids": dict(missing.most_common(25)), "disagreements": disagreements,
            "by_engine": {v: {k: t[k] for k in KINDS} for v, t in tallies.items()}, "engines_differ": differ}


def ours_in_btcpp(scratch: Path, engine: Engine) -> dict:
    values = mission_values()
    failed = {}
    for source in TREES:
        xml = scratch / f"{source.stem}.xml"
        xml.write_text(tree_to_xml(source, values.get(source.stem)))
        run = run_btcpp(xml, ticks=400, binary=engine.binary)
        why = run.refused or run.error or "; ".join(run.read_errors[:2])
        if not why and (not run.statuses or run.statuses[-1] != "SUCCESS"):
            why = f"ended {run.statuses[-1:]}"
        if why:
            failed[source.stem] = why
    return {"trees": len(TREES), "ticked": len(TREES) - len(failed), "failed": failed}


def differential(trees: int, scratch: Path, engine: Engine) -> dict:
    bad: list[dict[str, str]] = []
    drawn = [0]

    @settings(max_examples=trees, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck), phases=[Phase.generate])
    @given(TREES_410 if engine.version.startswith("4.10") else RANDOM_TREES)
    def tick_both(body: str) -> None:
        drawn[0] += 1
        path = scratch / "t.xml"
        path.write_text(document('<Sequence><Script code="k := 0"/>' + named(body) + "</Sequence>"))
        if why := disagreement(path, 6, engine.binary):
            bad.append({"tree": path.read_text(), "why": why})

    tick_both()
    return {"trees": drawn[0], "mismatches": len(bad), "first": bad[:5]}


def speed(ticks: int, repeats: int, scratch: Path, engine: Engine) -> dict:
    xml = scratch / "speed.xml"
    xml.write_text(SPEED_TREE.format(fallbacks="".join(FALLBACK.format(i=i) for i in range(4))))
    models = scratch / "palette.xml"
    models.write_text(skills_model())
    script = {f"{kind}{i}": [status] for i in range(4) for kind, status in
              (("no", "failure"), ("nay", "failure"), ("go", "running"))}
    theirs, ours = [], []
    for _ in range(repeats):
        done = subprocess.run([str(engine.binary), "--quiet", "--ticks", str(ticks), "--script", json.dumps(script),
                               "--models", str(models), str(xml)], capture_output=True, text=True, check=True)
        last = json.loads(done.stdout.splitlines()[-1])
        theirs.append(last["ticks"] / last["seconds"])
        runner = Runner(tree_mission(xml, robot=False))
        start = time.perf_counter()
        for _ in range(ticks):
            runner.tick()
        ours.append(ticks / (time.perf_counter() - start))
    return {"btcpp_median": round(statistics.median(theirs)), "btcpp_spread": [round(min(theirs)), round(max(theirs))],
            "ours_median": round(statistics.median(ours)), "ours_spread": [round(min(ours)), round(max(ours))],
            "ratio": round(statistics.median(ours) / statistics.median(theirs), 3)}


def engines(parser: argparse.ArgumentParser, args: argparse.Namespace) -> list[Engine]:
    """The judge (the BT.CPP given, else 4.8.2's harness), then 4.8.2's when it is another and is built."""
    default = Engine(version(BINARY) or "4.8.2", BINARY) if BINARY.exists() else None
    if args.btcpp_source:
        built = subprocess.run(["bash", str(ROOT / "scripts/build-btcpp.sh"), str(args.btcpp_source)],
                               capture_output=True, text=True)
        if built.returncode != 0:
            parser.error(f"--btcpp-source {args.btcpp_source}: the build failed:\n{built.stderr.strip()}")
        args.btcpp = Path(built.stdout.split()[-1])
    if args.btcpp:
        if not args.btcpp.exists():
            parser.error(f"--btcpp {args.btcpp}: no such program")
        judge = Engine(version(args.btcpp) or args.btcpp.parent.name, args.btcpp.resolve())
        return [judge] + ([default] if default and default.binary.resolve() != judge.binary else [])
    if default is None:
        parser.error(f"{BINARY} is not built (bash scripts/build-btcpp.sh)")
    return [default]


def table(figures: dict, versions: list[str]) -> None:
    """The figures as a Markdown table: one column per engine for the outside files, the judge's for the rest."""
    o, b, d, s = figures["outside"], figures["ours_in_btcpp"], figures["differential"], figures["ticks_per_second"]
    heads = [f"BT.CPP {v}" + (" (judge)" if i == 0 and len(versions) > 1 else "") for i, v in enumerate(versions)]
    print(f"| figure | {' | '.join(heads)} | goal |\n| --- |{' --- |' * len(versions)} --- |")

    def row(label: str, cells: list[object], goal: str = "") -> None:
        print(f"| {label} | {' | '.join(map(str, cells))} | {goal} |")

    by = o["by_engine"]
    row("outside XML documents", [o["files"]] * len(versions))
    for kind, label, goal in (("read", "read", ""), ("refused_as_btcpp", "refused, as BT.CPP refuses", ""),
                              ("refused_where_btcpp_accepts", "refused where BT.CPP accepts", "0"),
                              ("read_where_btcpp_refuses", "read where BT.CPP refuses", "0"),
                              ("unknown_nodes", "refused only for nodes we lack", "")):
        row(label, [by[v][kind] for v in versions], goal)
    blank = [""] * (len(versions) - 1)
    row("our trees loaded and ticked by BT.CPP", [f"{b['ticked']} of {b['trees']}", *blank], "all")
    row("differential: status mismatches", [f"{d['mismatches']} of {d['trees']} trees", *blank], "0")
    for engine, label in (("btcpp", "BT.CPP"), ("ours", "ours")):
        low, high = s[f"{engine}_spread"]
        row(f"ticks/s, {label} (median; spread)", [f"{s[f'{engine}_median']} ({low}-{high})", *blank])
    row("ours / BT.CPP", [s["ratio"], *blank])
    if o["missing_ids"]:
        print("nodes we lack, by documents that use them:", ", ".join(f"{k} {v}" for k, v in o["missing_ids"].items()))
    if len(versions) > 1:
        print(f"\ndocuments BT.CPP {' and '.join(versions)} judge differently: {len(o['engines_differ'])}\n")
        print(f"| document | {' | '.join(versions)} | ours |\n| --- |{' --- |' * len(versions)} --- |")
        for doc in o["engines_differ"]:
            cells = [doc[v].replace("|", "/").replace("\n", " ")[:110] for v in versions]
            print(f"| {doc['file']} | {' | '.join(cells)} | {doc['ours'].replace('|', '/')[:110]} |")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--outside", type=Path, nargs="+", default=[], help="folders of XML from other projects")
    judge = parser.add_mutually_exclusive_group()
    judge.add_argument("--btcpp-source", type=Path, help="a BehaviorTree.CPP source folder to build and judge by")
    judge.add_argument("--btcpp", type=Path, help="a bwi-btcpp harness (built by scripts/build-btcpp.sh) to judge by")
    parser.add_argument("--trees", type=int, default=300, help="random trees for the differential test")
    parser.add_argument("--ticks", type=int, default=20000, help="ticks per speed run")
    parser.add_argument("--repeats", type=int, default=5, help="speed runs per engine")
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args(argv)
    for folder in args.outside:
        if not folder.is_dir():
            parser.error(f"--outside {folder}: no such folder")
    found = engines(parser, args)
    with tempfile.TemporaryDirectory() as scratch_dir:
        scratch = Path(scratch_dir)
        for name in ("outside", "ours", "diff", "speed"):
            (scratch / name).mkdir()
        figures = {"engine": found[0].version,
                   "outside": outside(args.outside, scratch / "outside", found),
                   "ours_in_btcpp": ours_in_btcpp(scratch / "ours", found[0]),
                   "differential": differential(args.trees, scratch / "diff", found[0]),
                   "ticks_per_second": speed(args.ticks, args.repeats, scratch / "speed", found[0])}
    table(figures, [e.version for e in found])
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
