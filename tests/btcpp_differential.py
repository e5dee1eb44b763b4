"""Random trees of BT.CPP's built-in nodes, ticked by the real BT.CPP and by us, tick by tick.

A tree is drawn from a seed: controls and decorators of BT.CPP 4 over leaves that answer from a
script (`Scripted`, the same statuses for both engines), `AlwaysSuccess` and `AlwaysFailure`. Each
engine ticks it until the root is done or `TICKS` ticks have passed; what is compared on every tick
is the root's status and how many times each scripted leaf has been ticked so far. The first tick
where they differ is the mismatch. tests/test_btcpp_differential.py and bench/btcpp.py use it.
"""

from __future__ import annotations

import random
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from app.run.runner import Runner
from app.testing import tree_mission
from app.trees.btcpp.writer import skills_model
from skills.basic import Scripted
from tests.real_btcpp import run_btcpp

TICKS = 12
STATUSES = ("success", "failure", "running")


def _parallel(rng: random.Random, children: int) -> dict[str, str]:
    return {"success_count": str(rng.choice([-1, 1, children])), "failure_count": str(rng.choice([1, -1, children]))}


# ID -> its ports, drawn for a node of n children
CONTROLS = {"Sequence": None, "ReactiveSequence": None, "SequenceWithMemory": None, "Fallback": None,
            "ReactiveFallback": None, "Parallel": _parallel}
DECORATORS = {"Inverter": None, "ForceSuccess": None, "ForceFailure": None, "KeepRunningUntilFailure": None,
              "RetryUntilSuccessful": lambda rng, _: {"num_attempts": str(rng.randint(1, 3))},
              "Repeat": lambda rng, _: {"num_cycles": str(rng.randint(1, 3))}}


@dataclass
class Drawn:
    """A drawn tree: its XML and each scripted leaf's statuses."""

    xml: str
    script: dict[str, list[str]]


def draw(seed: int, depth: int = 3) -> Drawn:
    rng = random.Random(seed)
    script: dict[str, list[str]] = {}

    def node(level: int) -> ET.Element:
        kind = rng.random()
        if level >= depth or kind < 0.35:
            if rng.random() < 0.15:
                return ET.Element(rng.choice(["AlwaysSuccess", "AlwaysFailure"]))
            name = f"leaf{len(script)}"
            script[name] = [rng.choice(STATUSES) for _ in range(rng.randint(1, 3))]
            return ET.Element("Scripted", {"name": name, "statuses": ";".join(script[name])})
        if kind < 0.7:
            tag = rng.choice(sorted(CONTROLS))
            children = [node(level + 1) for _ in range(rng.randint(1, 3))]
            ports = CONTROLS[tag](rng, len(children)) if CONTROLS[tag] else {}
        else:
            tag = rng.choice(sorted(DECORATORS))
            children = [node(level + 1)]
            ports = DECORATORS[tag](rng, 1) if DECORATORS[tag] else {}
        element = ET.Element(tag, ports)
        element.extend(children)
        return element

    root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": "T"})
    ET.SubElement(root, "BehaviorTree", {"ID": "T"}).append(node(0))
    return Drawn(ET.tostring(root, encoding="unicode"), script)


Step = tuple[str, tuple[tuple[str, int], ...]]  # root status, (leaf, ticks so far) for each leaf


def theirs(drawn: Drawn, folder: Path) -> list[Step] | str:
    """BT.CPP's steps, or why it refused the tree or threw."""
    xml = folder / "drawn.xml"
    xml.write_text(drawn.xml)
    models = folder / "palette.xml"
    if not models.exists():
        models.write_text(skills_model())
    run = run_btcpp(xml, models=(models,), script=drawn.script, ticks=TICKS)
    if run.refused or run.error:
        return run.refused or run.error
    counts = {name: 0 for name in drawn.script}
    steps = []
    for tick in run.ticks:
        for path, _ in tick.ticked:
            counts[path.split("/")[-1]] += 1
        steps.append((tick.status, tuple(sorted(counts.items()))))
    return steps


def ours(drawn: Drawn, folder: Path) -> list[Step]:
    xml = folder / "drawn.xml"
    xml.write_text(drawn.xml)
    runner = Runner(tree_mission(xml, robot=False))
    leaves = [(runner.built.specs[path].name, node) for path, node in runner.built.nodes if isinstance(node, Scripted)]
    steps = []
    while runner.ticks < TICKS and not runner.lifecycle.finished:
        status = runner.tick()
        counts = {name: node._ticks for name, node in leaves}
        steps.append((status.name, tuple(sorted(counts.items()))))
        if status.name != "RUNNING":
            break
    return steps


@dataclass
class Mismatch:
    seed: int
    xml: str
    tick: int  # the first tick that differs (1-based), 0: BT.CPP refused or threw
    ours: list[Step]
    theirs: list[Step] | str


def compare(seed: int, folder: Path) -> Mismatch | None:
    drawn = draw(seed)
    bt = theirs(drawn, folder)
    us = ours(drawn, folder)
    if isinstance(bt, str):
        return Mismatch(seed, drawn.xml, 0, us, bt)
    for i, (a, b) in enumerate(zip(us, bt)):
        if a != b:
            return Mismatch(seed, drawn.xml, i + 1, us, bt)
    if len(us) != len(bt):
        return Mismatch(seed, drawn.xml, min(len(us), len(bt)) + 1, us, bt)
    return None
