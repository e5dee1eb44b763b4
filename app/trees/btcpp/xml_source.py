"""Read an XML file into elements that remember where they and each attribute were written.

The standard library's ElementTree forgets positions, so the file is parsed with expat directly;
an attribute's position is found by scanning the element's start tag. Document type declarations
are refused: a tree file has no use for entities, and refusing them shuts out entity expansion
attacks. Malformed XML is a `LoadError` at the parser's line and column. What tinyxml2 (BT.CPP's
parser) reads and expat would refuse is read as tinyxml2 reads it (`tolerance`). Comments are kept
with the element they come before (or, at the end of an element, with it as `end_comments`), for
the conversion to YAML to write them.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from app.trees.btcpp.tolerance import tolerate
from world.diagnostics import Diagnostic, LoadError

Pos = tuple[int, int]
_ATTRIBUTE = re.compile(rb"\s+([^\s=/>]+)\s*=\s*(\"[^\"]*\"|'[^']*')")


@dataclass
class Element:
    """One XML element: its tag, attributes (in the order written), children and positions."""

    tag: str
    attrs: dict[str, str]
    pos: Pos
    attr_pos: dict[str, Pos] = field(default_factory=dict)
    children: list["Element"] = field(default_factory=list)
    text: str = ""
    comments: list[str] = field(default_factory=list)  # written just before it
    end_comments: list[str] = field(default_factory=list)  # written after its last child
    written_name: str | None = None  # its name as written, where the reader gave it one our paths take

    def where(self, attr: str) -> Pos:
        return self.attr_pos.get(attr, self.pos)

    def iter(self) -> Iterator["Element"]:
        """This element and every one beneath it, in document order."""
        yield self
        for child in self.children:
            yield from child.iter()


def _refuse_doctype(*_args: object) -> None:
    raise ValueError("a document type declaration (<!DOCTYPE ...>) is not allowed in a tree file")


def parse_xml(text: str, path: str) -> Element:
    """Parse XML text; raise LoadError naming `path`, line and column on any problem."""
    tolerated = tolerate(text)
    restore = tolerated.restore
    data = tolerated.text.encode("utf-8")
    line_starts = [0] + [m.end() for m in re.finditer(rb"\n", data)]
    parser = expat.ParserCreate()
    parser.StartDoctypeDeclHandler = _refuse_doctype
    parser.EntityDeclHandler = _refuse_doctype
    root: list[Element] = []
    stack: list[Element] = []
    pending: list[str] = []  # comments not yet given to the element they precede

    def position(offset: int) -> Pos:
        line = bisect.bisect_right(line_starts, offset) - 1
        return line + 1, len(data[line_starts[line]:offset].decode("utf-8", "replace")) + 1

    def start(tag: str, attrs: dict[str, str]) -> None:
        offset = parser.CurrentByteIndex
        element = Element(tag, {k: restore(v) for k, v in attrs.items()},
                          (parser.CurrentLineNumber, parser.CurrentColumnNumber + 1), comments=pending[:])
        pending.clear()
        at = offset + 1 + len(tag.encode("utf-8"))
        while match := _ATTRIBUTE.match(data, at):  # a value may hold '>': read name="value" after name="value"
            element.attr_pos.setdefault(match.group(1).decode("utf-8", "replace"), position(match.start(1)))
            at = match.end()
        (stack[-1].children if stack else root).append(element)
        stack.append(element)

    parser.StartElementHandler = start

    def end(_tag: str) -> None:
        element = stack.pop()
        element.end_comments.extend(pending)
        element.text = restore(element.text)
        pending.clear()

    parser.EndElementHandler = end

    def characters(text: str) -> None:
        if stack:
            stack[-1].text += text

    parser.CommentHandler = lambda comment: pending.append(comment)

    parser.CharacterDataHandler = characters
    try:
        parser.Parse(data, True)
    except expat.ExpatError as error:
        message = expat.ErrorString(error.code)
        raise LoadError([Diagnostic(path, error.lineno, error.offset + 1, f"XML syntax error: {message}")]) from None
    except LookupError as error:  # <?xml encoding="..."?> naming no encoding Python knows
        raise LoadError([Diagnostic(path, 1, 1, f"XML declaration: {error}")]) from None
    except ValueError as error:
        raise LoadError([Diagnostic(path, parser.CurrentLineNumber, parser.CurrentColumnNumber + 1,
                                    str(error))]) from None
    except RecursionError:
        raise LoadError([Diagnostic(path, 1, 1, "XML nested too deeply")]) from None
    root[0].end_comments.extend(pending)  # after the root element: the file's last words
    return root[0]


def load_xml(path: Path, referenced_from: tuple[str, Pos] | None = None) -> Element:
    """Read and parse an XML file. A missing file is reported where it was referenced."""
    try:
        text = path.read_text(encoding="utf-8")
    except (FileNotFoundError, IsADirectoryError):
        where, pos = referenced_from or (str(path), (1, 1))
        raise LoadError([Diagnostic(where, pos[0], pos[1], f"file not found: {path}")]) from None
    except (UnicodeDecodeError, OSError) as exc:
        raise LoadError([Diagnostic(str(path), 1, 1, f"cannot read file: {exc}")]) from None
    return parse_xml(text, str(path))
