"""Our BehaviorTree.CPP XML against the real BT.CPP 4.8.2 (tests/real_btcpp.py; scripts/build-btcpp.sh).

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
  differential test's hypothesis strategy (tests/btcpp_trees.py, derandomized: the same trees each run)
  and ticked 6 times by both engines (tests/btcpp_ticks.py); `mismatches` (goal 0), with the first few.
- ticks_per_second: one tree (a reactive sequence over fallbacks, 16 nodes, every scripted leaf
  RUNNING or FAILURE for ever) ticked `--ticks` times by each engine, `--repeats` times: median and
  spread (min, max). BT.CPP's time is measured inside the program around its tick loop (the process
  start and the file's loading not counted); ours is `Runner.tick()` on the simulated clock with no
  robot (the tree, the clock, the trace recorder), the mission's loading not counted.

    python bench/btcpp.py --outside DIR [DIR ...] [--trees 300] [--ticks 20000] [--repeats 5] [--json FILE]

JSON: outside {files, read, refused_as_btcpp, refused_where_btcpp_accepts, read_where_btcpp_refuses,
unknown_nodes, missing_ids, disagreements}, ours_in_btcpp {trees, ticked, failed}, differential {trees,
mismatches, first}, ticks_per_second {btcpp_median, btcpp_spread, ours_median, ours_spread, ratio}.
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
from pathlib import Path

from hypothesis import HealthCheck, Phase, given, settings

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.run.runner import Runner  # noqa: E402
from app.testing import tree_mission  # noqa: E402
from app.trees.btcpp.writer import skills_model, tree_to_xml  # noqa: E402
from app.trees.loader import load_tree  # noqa: E402
from tests.btcpp_ticks import disagreement, document  # noqa: E402
from tests.btcpp_trees import TREES as RANDOM_TREES  # noqa: E402
from tests.btcpp_trees import named  # noqa: E402
from tests.real_btcpp import BINARY, run_btcpp  # noqa: E402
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


def outside(folders: list[Path], scratch: Path) -> dict:
    tally: collections.Counter[str] = collections.Counter()
    missing: collections.Counter[str] = collections.Counter()
    disagreements = []
    documents = outside_documents(folders)
    for n, (where, text) in enumerate(documents):
        folder = scratch / f"doc{n}"
        folder.mkdir()
        xml = folder / (Path(where.split("#")[0]).stem + ".xml")
        xml.write_text(text)
        theirs = run_btcpp(xml, placeholders=True, ticks=0)
        try:
            load_tree(xml, placeholders=True)
            problems: list[str] = []
        except LoadError as error:
            problems = [str(d) for d in error.diagnostics] or [str(error)]
        unknown = [m.group(1) for p in problems if (m := UNKNOWN_ID.search(p))]
        if not problems:
            kind = "read" if not theirs.refused else "read_where_btcpp_refuses"
        elif theirs.refused:
            kind = "refused_as_btcpp"
        elif len(unknown) == len(problems):
            kind = "unknown_nodes"
            missing.update(set(unknown))
        else:
            kind = "refused_where_btcpp_accepts"
        tally[kind] += 1
        if kind in ("read_where_btcpp_refuses", "refused_where_btcpp_accepts"):
            disagreements.append({"file": where, "ours": problems[:3], "btcpp": theirs.refused})
    return {"files": len(documents), **{k: tally[k] for k in ("read", "refused_as_btcpp", "refused_where_btcpp_accepts",
                                                              "read_where_btcpp_refuses", "unknown_nodes")},
            "missing_ids": dict(missing.most_common(25)), "disagreements": disagreements}


def ours_in_btcpp(scratch: Path) -> dict:
    values = mission_values()
    failed = {}
    for source in TREES:
        xml = scratch / f"{source.stem}.xml"
        xml.write_text(tree_to_xml(source, values.get(source.stem)))
        run = run_btcpp(xml, ticks=400)
        why = run.refused or run.error or "; ".join(run.read_errors[:2])
        if not why and (not run.statuses or run.statuses[-1] != "SUCCESS"):
            why = f"ended {run.statuses[-1:]}"
        if why:
            failed[source.stem] = why
    return {"trees": len(TREES), "ticked": len(TREES) - len(failed), "failed": failed}


def differential(trees: int, scratch: Path) -> dict:
    bad: list[dict[str, str]] = []
    drawn = [0]

    @settings(max_examples=trees, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck), phases=[Phase.generate])
    @given(RANDOM_TREES)
    def tick_both(body: str) -> None:
        drawn[0] += 1
        path = scratch / "t.xml"
        path.write_text(document('<Sequence><Script code="k := 0"/>' + named(body) + "</Sequence>"))
        if why := disagreement(path, 6):
            bad.append({"tree": path.read_text(), "why": why})

    tick_both()
    return {"trees": drawn[0], "mismatches": len(bad), "first": bad[:5]}


def speed(ticks: int, repeats: int, scratch: Path) -> dict:
    xml = scratch / "speed.xml"
    xml.write_text(SPEED_TREE.format(fallbacks="".join(FALLBACK.format(i=i) for i in range(4))))
    models = scratch / "palette.xml"
    models.write_text(skills_model())
    script = {f"{kind}{i}": [status] for i in range(4) for kind, status in
              (("no", "failure"), ("nay", "failure"), ("go", "running"))}
    theirs, ours = [], []
    for _ in range(repeats):
        done = subprocess.run([str(BINARY), "--quiet", "--ticks", str(ticks), "--script", json.dumps(script),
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--outside", type=Path, nargs="+", default=[], help="folders of XML from other projects")
    parser.add_argument("--trees", type=int, default=300, help="random trees for the differential test")
    parser.add_argument("--ticks", type=int, default=20000, help="ticks per speed run")
    parser.add_argument("--repeats", type=int, default=5, help="speed runs per engine")
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args(argv)
    if not BINARY.exists():
        parser.error(f"{BINARY} is not built (bash scripts/build-btcpp.sh)")
    for folder in args.outside:
        if not folder.is_dir():
            parser.error(f"--outside {folder}: no such folder")
    with tempfile.TemporaryDirectory() as scratch_dir:
        scratch = Path(scratch_dir)
        for name in ("outside", "ours", "diff", "speed"):
            (scratch / name).mkdir()
        figures = {"outside": outside(args.outside, scratch / "outside"),
                   "ours_in_btcpp": ours_in_btcpp(scratch / "ours"),
                   "differential": differential(args.trees, scratch / "diff"),
                   "ticks_per_second": speed(args.ticks, args.repeats, scratch / "speed")}
    o, b, d, s = figures["outside"], figures["ours_in_btcpp"], figures["differential"], figures["ticks_per_second"]
    print("| figure | value | goal |\n| --- | --- | --- |")
    print(f"| outside XML documents | {o['files']} | |")
    print(f"| read | {o['read']} | |")
    print(f"| refused, as BT.CPP refuses | {o['refused_as_btcpp']} | |")
    print(f"| refused where BT.CPP accepts | {o['refused_where_btcpp_accepts']} | 0 |")
    print(f"| read where BT.CPP refuses | {o['read_where_btcpp_refuses']} | 0 |")
    print(f"| refused only for nodes we lack | {o['unknown_nodes']} | |")
    print(f"| our trees loaded and ticked by BT.CPP | {b['ticked']} of {b['trees']} | all |")
    print(f"| differential: status mismatches | {d['mismatches']} of {d['trees']} trees | 0 |")
    for engine, label in (("btcpp", "BT.CPP"), ("ours", "ours")):
        low, high = s[f"{engine}_spread"]
        print(f"| ticks/s, {label} (median; spread) | {s[f'{engine}_median']} ({low}-{high}) | |")
    print(f"| ours / BT.CPP | {s['ratio']} | |")
    if o["missing_ids"]:
        print("nodes we lack, by documents that use them:", ", ".join(f"{k} {v}" for k, v in o["missing_ids"].items()))
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
