"""What the YAML layer and the trace cost per tick.

Tree: root sequence -> 10 sequences -> 10 leaves (111 nodes).
- yaml_vs_hand: ticks/s of the tree built from YAML (`succeed` skills) over the same tree built
  by hand with py_trees composites and the cheapest leaf py_trees allows (a Behaviour whose
  update returns SUCCESS), measured in the same run. Goal >= 0.95.
- trace_vs_plain: ticks/s of the runner with the trace written (JSON Lines to a file) over
  the runner with tracing off. Goal >= 0.80.
- trace_vs_plain_busy (extra): the same shape with parallels, whose 111 nodes all change status
  and whose 100 leaves all write a blackboard output on every tick: the worst case for the trace.

Each figure is the median of R interleaved rounds (the best round and the spread are printed and
kept beside it, as <key>_best and <key>_spread_pct).

    python bench/tick_overhead.py [--ticks N] [--rounds R] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import py_trees

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.run.runner import Runner  # noqa: E402
from app.testing import tree_mission  # noqa: E402
from app.trees.builder import build  # noqa: E402
from app.trees.loader import load_tree_text  # noqa: E402
from skills.context import Context  # noqa: E402


def shape_yaml(leaf: str, forever: bool = False, composite: str = "sequence") -> str:
    """The 111-node tree; with `forever`, under a repeat that never ends (for whole-runner timing)."""
    pad = "      " if forever else "  "
    args = "synchronise: false" if composite == "parallel" else "memory: true"
    lines = [f"{pad}{composite}:", f"{pad}  name: root", f"{pad}  {args}", f"{pad}  children:"]
    for i in range(10):
        lines += [f"{pad}    - {composite}:", f"{pad}        name: branch_{i}", f"{pad}        {args}",
                  f"{pad}        children:"]
        lines += [f"{pad}          - {leaf}"] * 10
    head = ["root:", "  repeat:", "    times: -1", "    child:"] if forever else ["root:"]
    return "\n".join(head + lines) + "\n"


class BareSuccess(py_trees.behaviour.Behaviour):
    """The cheapest possible py_trees leaf (py_trees.behaviours.Success also logs in update)."""

    def update(self) -> py_trees.common.Status:
        return py_trees.common.Status.SUCCESS


def hand_built(leaf: type = BareSuccess) -> py_trees.behaviour.Behaviour:
    root = py_trees.composites.Sequence("root", memory=True)
    for i in range(10):
        branch = py_trees.composites.Sequence(f"branch_{i}", memory=True)
        branch.add_children([leaf(f"leaf_{j}") for j in range(10)])
        root.add_child(branch)
    return root


def ticks_per_second(tick, ticks: int) -> float:
    start = time.perf_counter()
    for _ in range(ticks):
        tick()
    return ticks / (time.perf_counter() - start)


def rounds_of(rounds: int, ticks: int, makers: dict) -> dict[str, list[float]]:
    """Interleave the variants round by round so machine noise hits them alike; keep every round's rate."""
    rates: dict[str, list[float]] = {name: [] for name in makers}
    for _ in range(rounds):
        for name, make in makers.items():
            rates[name].append(ticks_per_second(make(), ticks))
    return rates


def runner_tick(leaf: str, trace_file: Path | None, composite: str = "sequence"):
    # Under repeat-forever so the mission keeps running: the same 112 nodes with and without the trace.
    mission = tree_mission(shape_yaml(leaf, forever=True, composite=composite), robot=False)
    stream = open(trace_file, "w") if trace_file else None
    runner = Runner(mission, trace_stream=stream, keep_trace=False, trace=stream is not None)
    return runner.tick


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()

    spec = load_tree_text(shape_yaml("succeed:")).root
    assert sum(1 for _ in spec.walk()) == 111
    # Every node changes status on every tick and every leaf writes its output port.
    busy_leaf = "scripted: {statuses: [running, success], loop: true}"
    with tempfile.TemporaryDirectory() as tmp:
        trace_file = Path(tmp) / "trace.jsonl"
        py_trees.blackboard.Blackboard.clear()
        shape = rounds_of(args.rounds, args.ticks, {
            "hand": lambda: hand_built().tick_once,
            "hand_library_leaf": lambda: hand_built(py_trees.behaviours.Success).tick_once,
            "yaml": lambda: build(spec, Context()).root.tick_once,
        })
        runner = rounds_of(args.rounds, args.ticks, {
            "plain": lambda: runner_tick("succeed:", None),
            "traced": lambda: runner_tick("succeed:", trace_file),
        })
        busy = rounds_of(max(1, args.rounds // 2), args.ticks // 2, {
            "plain": lambda: runner_tick(busy_leaf, None, "parallel"),
            "traced": lambda: runner_tick(busy_leaf, trace_file, "parallel"),
        })
    samples = {"hand": shape["hand"], "hand_library_leaf": shape["hand_library_leaf"], "yaml": shape["yaml"],
               "plain": runner["plain"], "traced": runner["traced"],
               "busy_plain": busy["plain"], "busy_traced": busy["traced"]}
    median = {k: statistics.median(v) for k, v in samples.items()}
    # The reported figure is the median of the rounds; the best and the spread (max - min, as a share of
    # the median) are kept beside it.
    figures = {}
    for key, name in (("hand", "hand"), ("hand_library_leaf", "hand_library_leaf"), ("yaml", "yaml"),
                      ("plain", "plain"), ("traced", "traced"), ("busy_plain", "busy_plain"),
                      ("busy_traced", "busy_traced")):
        figures[f"{name}_ticks_per_s"] = round(median[key], 1)
        figures[f"{name}_ticks_per_s_best"] = round(max(samples[key]), 1)
        figures[f"{name}_spread_pct"] = round(100 * (max(samples[key]) - min(samples[key])) / median[key], 1)
    figures["yaml_vs_hand"] = round(median["yaml"] / median["hand"], 3)
    figures["trace_vs_plain"] = round(median["traced"] / median["plain"], 3)
    figures["trace_vs_plain_busy"] = round(median["busy_traced"] / median["busy_plain"], 3)
    figures["rounds"] = args.rounds
    rows = [
        ("by hand, bare py_trees leaves", "hand", "", "baseline"),
        ("by hand, py_trees Success leaves", "hand_library_leaf",
         round(median["hand_library_leaf"] / median["hand"], 3), "(info)"),
        ("same tree from YAML", "yaml", figures["yaml_vs_hand"], ">= 0.95"),
        ("runner, trace off", "plain", "", ""),
        ("runner, trace to file", "traced", figures["trace_vs_plain"], ">= 0.80"),
        ("busy leaves, trace off", "busy_plain", "", ""),
        ("busy leaves, trace to file", "busy_traced", figures["trace_vs_plain_busy"], "(info)"),
    ]
    print(f"ticks per second of a 111-node tree: the median of {args.rounds} interleaved rounds of {args.ticks} "
          "ticks (busy: half as many), the best round, and the spread (max - min) / median; ratios of medians")
    print(f"{'111-node tree':32} {'median':>10} {'best':>10} {'spread':>7} {'ratio':>7} {'goal':>8}")
    for label, key, ratio, goal in rows:
        print(f"{label:32} {median[key]:>10.1f} {max(samples[key]):>10.1f} "
              f"{figures[key + '_spread_pct']:>6.1f}% {ratio!s:>7} {goal:>8}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
