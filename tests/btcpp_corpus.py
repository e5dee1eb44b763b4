"""BT.CPP's own XML (the strings of its examples/ and tests/, and its .xml files), and what our reader
makes of each: read, needs its custom nodes registered, not supported yet (a BT.CPP node or
attribute we do not run), or refused for its structure, and whether BT.CPP's test expects it to throw.

The samples come from a fetched BehaviorTree.CPP repository (a bare git directory) when there is one;
tests/data/btcpp/ holds a few of them for when there is none.
"""

from __future__ import annotations

import io
import re
import subprocess
import tarfile
from dataclasses import dataclass
from pathlib import Path

from app.trees.btcpp.reader import XmlTrees
from app.trees.loader import load_tree
from world.diagnostics import Diagnostic, LoadError

MIRROR = Path("/work/.mirror/BehaviorTree+BehaviorTree.CPP/repo")
RAW_STRING = re.compile(r'R"([^(\s]{0,16})\((.*?)\)\1"', re.S)
TEST_START = re.compile(r"^\s*TEST(?:_F)?\s*\(", re.M)
THROWS = re.compile(r"\b(?:ASSERT|EXPECT)_(?:ANY_)?THROW\b|\bcatch\s*\(")
WHOLE = re.compile(r"</root>|<root[^>]*/>")  # not a piece that code around it completes
READ, REGISTER, UNSUPPORTED, REFUSED = "read", "needs registration", "not supported yet", "refused"


@dataclass(frozen=True)
class Sample:
    """One XML text of BT.CPP's: where it is written, and whether the test around it expects a throw."""

    source: str  # path in the repository
    line: int  # of the raw string; 0 for an .xml file
    text: str
    throws: bool | None  # the TEST(...) it is in expects a throw (BT.CPP refuses it somewhere); None: in no TEST

    @property
    def name(self) -> str:
        return self.source if self.line == 0 else f"{self.source}.{self.line}.xml"


def _sources(repo: Path) -> list[tuple[str, str]]:
    """(path, text) of the repository's examples/ and tests/ files that may hold XML: one `git archive`."""
    archive = subprocess.run(["git", "-C", str(repo), "archive", "HEAD", "examples", "tests"],
                             capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        return [(m.name, tar.extractfile(m).read().decode("utf-8", "replace")) for m in tar.getmembers()
                if m.isfile() and m.name.endswith((".cpp", ".hpp", ".h", ".xml"))]


def samples(repo: Path = MIRROR) -> list[Sample]:
    """Every XML string (with a <root>) of the repository's examples/ and tests/, and every .xml file there."""
    found = []
    for source, text in _sources(repo):
        if source.endswith(".xml"):
            found.append(Sample(source, 0, text, None))
            continue
        starts = [m.start() for m in TEST_START.finditer(text)] + [len(text)]
        for match in RAW_STRING.finditer(text):
            if "<root" not in match.group(2) or not WHOLE.search(match.group(2)):
                continue
            before = [s for s in starts if s <= match.start()]
            after = next(s for s in starts if s > match.start())
            throws = bool(THROWS.search(text, before[-1], after)) if before else None
            found.append(Sample(source, text.count("\n", 0, match.start()) + 1, match.group(2), throws))
    return found


def write(all_samples: list[Sample], folder: Path) -> None:
    """Each sample as a file under `folder` (the .xml files where they are, so that includes resolve)."""
    for sample in all_samples:
        path = folder / sample.name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(sample.text, encoding="utf-8")


def _kind(d: Diagnostic) -> str:
    if d.message.startswith("unknown node ID") or " names no tree" in d.message:
        return REGISTER  # BT.CPP too needs the node, or the tree another text of the test registers
    if " is not read here" in d.message:
        return UNSUPPORTED
    return REFUSED


def pick(path: Path) -> str:
    """The file, or FILE#ID of the tree a caller would pick when the file does not say: the one tree no
    other tree calls (BT.CPP's tests pick it by name: createTree("MainTree"))."""
    doc = XmlTrees(path)
    if doc.main is not None or len(doc.trees) < 2:
        return str(path)
    called = {n.attrs.get("ID") for el, _ in doc.trees.values() for n in el.iter() if n.tag == "SubTree"}
    order = getattr(doc, "order", list(doc.trees))
    roots = [t for t in order if t not in called] or order
    return f"{path}#{'MainTree' if 'MainTree' in roots else roots[0]}"


def classify(path: Path) -> tuple[str, str]:
    """What our reader makes of the file: (READ | REGISTER | UNSUPPORTED | REFUSED, the first reason)."""
    try:
        load_tree(pick(path), placeholders=True)
    except LoadError as error:
        kinds = [(_kind(d), d) for d in error.diagnostics]
        for kind in (REFUSED, UNSUPPORTED, REGISTER):
            first = next((d for k, d in kinds if k == kind), None)
            if first is not None:
                return kind, str(first)
    return READ, ""
