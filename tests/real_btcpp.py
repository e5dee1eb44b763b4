"""The real BehaviorTree.CPP 4.8.2 from Python: load an XML file in it and tick it with scripted leaves.

The program is `build/btcpp/bwi-btcpp` (scripts/btcpp/bwi_btcpp.cpp; scripts/build-btcpp.sh builds it
from BT.CPP's unchanged source), or the one `BWI_BTCPP` names (the same harness built against another
BT.CPP, e.g. `BWI_BTCPP=build/btcpp410/bwi-btcpp` for 4.10: `scripts/build-btcpp.sh SOURCE_DIR`).
Every node of a `<TreeNodesModel>` given to it is registered with its ports, types and defaults, and
answers from a script: node name (or ID) -> statuses, one per tick. What it reports is BT.CPP's own:
whether the file loads, each tick's status, every status change (with SKIPPED) and what each scripted
node read from its input ports.
"""

from __future__ import annotations

import json
import os
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BINARY = ROOT / os.environ["BWI_BTCPP"] if os.environ.get("BWI_BTCPP") else ROOT / "build" / "btcpp" / "bwi-btcpp"


def version(binary: Path = BINARY) -> str:
    """The BT.CPP release the harness `binary` was built with ("4.8.2"; "" for a harness too old to say)."""
    done = subprocess.run([str(binary), "--version"], capture_output=True, text=True, timeout=30)
    return json.loads(done.stdout.splitlines()[-1])["btcpp"] if done.returncode == 0 and done.stdout else ""


@dataclass
class Tick:
    n: int
    status: str  # RUNNING, SUCCESS, FAILURE, SKIPPED
    changes: list[tuple[str, str, str]]  # (node's full path, status before, status after) in order
    reads: list[dict[str, str]]  # {node, port, value} or {node, port, error}
    ticked: list[tuple[str, str]]  # each scripted leaf ticked, in order: (full path, what it returned)


@dataclass
class BtcppRun:
    """What BT.CPP did with one file: refused it (why), or loaded it and ticked it."""

    refused: str = ""
    error: str = ""  # BT.CPP threw while ticking
    halt_error: str = ""  # BT.CPP threw halting the tree at the end (an _onHalted script, run on every node)
    nodes: list[dict[str, str]] = field(default_factory=list)  # path, id, name of every node
    ticks: list[Tick] = field(default_factory=list)

    @property
    def statuses(self) -> list[str]:
        return [t.status for t in self.ticks]

    @property
    def read_errors(self) -> list[str]:
        return [f"{r['node']}.{r['port']}: {r['error']}" for t in self.ticks for r in t.reads if "error" in r]


def run_btcpp(xml: Path, *, models: tuple[Path, ...] = (), script: dict[str, list[str]] | None = None,
              ticks: int = 100, tree: str | None = None, placeholders: bool = False,
              binary: Path = BINARY) -> BtcppRun:
    """Load `xml` in BT.CPP (nodes of `models` and of its own `<TreeNodesModel>` registered) and tick it
    up to `ticks` times, stopping when the root is no longer RUNNING."""
    command = [str(binary), "--ticks", str(ticks), "--script", json.dumps(script or {})]
    for model in models:
        command += ["--models", str(model)]
    if tree:
        command += ["--tree", tree]
    if placeholders:
        command.append("--placeholders")
    try:  # BT.CPP can loop in one tick for ever (a retry of -1 over a child that fails at once)
        done = subprocess.run([*command, str(Path(xml).resolve())], capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        return BtcppRun(error="BT.CPP did not come back from its ticks within 60 s")
    if done.returncode == 2:
        raise ValueError(done.stderr.strip())
    run = BtcppRun()
    if done.returncode < 0:
        run.refused = f"BT.CPP crashed (signal {-done.returncode})"
    for line in done.stdout.splitlines():
        if not line.startswith("{"):
            continue  # BT.CPP's own warnings
        event = json.loads(line)
        if event["event"] == "refused":
            run.refused = event["message"]
        elif event["event"] == "error":
            run.error = event["message"]
        elif event["event"] == "halt_error":
            run.halt_error = event["message"]
        elif event["event"] == "loaded":
            run.nodes = event["nodes"]
        else:
            run.ticks.append(Tick(event["tick"], event["status"], [tuple(c) for c in event["changes"]],
                                  event["reads"], [tuple(t) for t in event["ticked"]]))
    return run
