"""Tick a BT.CPP XML tree in our engine and, when it is built, in the real BehaviorTree.CPP (tests/real_btcpp.py),
and say per tick what both did: the root's status and which scripted leaves were ticked. Leaves are our
`Scripted` (`statuses="running;success"`); BT.CPP gets the same lists through the harness's --script, so both
trees answer alike. Under CI=true the harness must be there (scripts/install-debian.sh builds it)."""

from __future__ import annotations

import os
import re
from pathlib import Path

from app.testing import run_tree
from tests.real_btcpp import BINARY, run_btcpp

ROOT = Path(__file__).resolve().parents[1]
SMALL = str(ROOT / "tests/buildings/island.yaml")  # the trees drive no robot: the smallest building is quickest
LEAF = re.compile(r'<Scripted name="([^"]+)" statuses="([^"]*)"')


def harness() -> Path | None:
    """The harness, None where it is not built (never under CI=true: that fails)."""
    if BINARY.exists():
        return BINARY
    assert os.environ.get("CI") != "true", f"{BINARY} is not built (scripts/build-btcpp.sh): under CI=true it must be"
    return None


def document(body: str) -> str:
    head = '<root BTCPP_format="4" main_tree_to_execute="t">\n<BehaviorTree ID="t">\n'
    return f"{head}{body}\n</BehaviorTree>\n</root>\n"


Ticks = list[tuple[str, list[str]]]  # per tick: the root's status, the leaves ticked (sorted names, once a tick)


def ours(path: Path, ticks: int, blackboard: dict | None = None, btcpp: bool | None = None) -> Ticks:
    trace = run_tree(path, ticks, blackboard=blackboard, robot=False, btcpp=btcpp, building=SMALL)
    root = trace.paths[0]
    out, seen = [], {}
    for tick in range(1, trace.last_tick + 1):
        leaves = []
        for key, count in trace.records[tick].get("blackboard", {}).items():
            if key.endswith("/ticks"):
                leaves += [key.split("/")[-2]] * (count - seen.get(key, 0))
                seen[key] = count
        out.append((trace.status(root, tick), sorted(leaves)))
    return out


def theirs(path: Path, ticks: int, binary: Path = BINARY) -> Ticks:
    script = {name: [w.lower() for w in statuses.split(";") if w] for name, statuses in LEAF.findall(path.read_text())}
    run = run_btcpp(path.resolve(), script=script, ticks=ticks, placeholders=True, binary=binary)
    if run.refused or run.error:
        raise AssertionError(f"BT.CPP: {run.refused or run.error}")
    return [(tick.status, sorted(node.split("/")[-1] for node, _ in tick.ticked)) for tick in run.ticks]


def both(tmp_path: Path, body: str, ticks: int, more: str = "") -> Ticks:
    """Our ticks of the tree (`more`: other trees and models of the file); checked equal to BT.CPP's when the
    harness is there."""
    path = tmp_path / "t.xml"
    path.write_text(document(body).replace("</root>", more + "</root>"))
    mine = ours(path, ticks)
    if harness() is not None:
        assert mine == theirs(path, ticks), "our ticks differ from BT.CPP's"
    return mine


def disagreement(path: Path, ticks: int, binary: Path = BINARY) -> str:
    """'' when both engines tick the tree alike, tick by tick (or both refuse it: BT.CPP when it throws, ours by
    raising), else the first tick that differs and what each did there. `binary`: the BT.CPP harness."""
    try:
        real = theirs(path, ticks, binary)
    except AssertionError as refused:  # e.g. an IfThenElse whose condition is SKIPPED: ours must refuse it too
        try:
            ours(path, ticks, btcpp=True)
        except Exception:  # noqa: BLE001 - any refusal of ours matches BT.CPP's
            return ""
        return f"BT.CPP refused it ({refused}), we ticked it"
    mine = ours(path, ticks, btcpp=True)
    for n, (a, b) in enumerate(zip(mine, real), start=1):
        if a != b:
            return f"tick {n}: ours {a}, BT.CPP's {b}"
    return "" if len(mine) == len(real) else f"ours ran {len(mine)} ticks, BT.CPP {len(real)}"
