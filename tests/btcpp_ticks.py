"""Tick a BT.CPP XML tree in our engine and, when it is built, in the real BehaviorTree.CPP (`bwi-btcpp`, the
lead's harness; `BWI_BTCPP` names it, else build/btcpp/bwi-btcpp), and say per tick what both did: the root's
status and which scripted leaves were ticked. Leaves are our `Scripted` (`statuses="running;success"`);
BT.CPP gets the same lists through the harness's --script, so both trees answer alike."""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

from app.testing import run_tree

ROOT = Path(__file__).resolve().parents[1]
SMALL = str(ROOT / "tests/buildings/island.yaml")  # the trees drive no robot: the smallest building is quickest
LEAF = re.compile(r'<Scripted name="([^"]+)" statuses="([^"]*)"')


def harness() -> Path | None:
    for candidate in (os.environ.get("BWI_BTCPP", ""), str(ROOT / "build/btcpp/bwi-btcpp")):
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return Path(candidate)
    return None


def document(body: str) -> str:
    head = '<root BTCPP_format="4" main_tree_to_execute="t">\n<BehaviorTree ID="t">\n'
    return f"{head}{body}\n</BehaviorTree>\n</root>\n"


Ticks = list[tuple[str, list[str]]]  # per tick: the root's status, the leaves ticked (sorted names, once a tick)


def ours(path: Path, ticks: int, blackboard: dict | None = None, btcpp: bool = False) -> Ticks:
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


def theirs(binary: Path, path: Path, ticks: int) -> Ticks:
    script = {name: [w.lower() for w in statuses.split(";") if w] for name, statuses in LEAF.findall(path.read_text())}
    run = subprocess.run([str(binary), "--placeholders", "--ticks", str(ticks), "--script", json.dumps(script),
                          str(path.resolve())], capture_output=True, text=True, timeout=60)
    out = []
    for line in run.stdout.splitlines():
        event = json.loads(line)
        if event["event"] == "refused" or event["event"] == "error":
            raise AssertionError(f"BT.CPP: {event['message']}")
        if event["event"] == "tick":
            out.append((event["status"], sorted(node.split("/")[-1] for node, _ in event["ticked"])))
    return out


def both(tmp_path: Path, body: str, ticks: int, more: str = "") -> Ticks:
    """Our ticks of the tree (`more`: other trees and models of the file); checked equal to BT.CPP's when the
    harness is there."""
    path = tmp_path / "t.xml"
    path.write_text(document(body).replace("</root>", more + "</root>"))
    mine = ours(path, ticks)
    binary = harness()
    if binary is not None:
        assert mine == theirs(binary, path, ticks), "our ticks differ from BT.CPP's"
    return mine
