"""What tinyxml2 (BT.CPP's XML parser) reads and expat refuses, made acceptable to expat.

tinyxml2 keeps a `&` that starts no entity it knows (`&amp; &lt; &gt; &quot; &apos;` or a character
reference) as a plain `&`, so `code="a && b"` and `code="x &foo; y"` load; it takes `<` inside an
attribute value as a character; it skips an XML declaration preceded by blanks and text outside the
root element. Expat refuses all four. `tolerate` rewrites the text so that expat reads what
tinyxml2 reads: a bare `&` and a `<` in a value become private-use characters (`restore` turns them
back), a misplaced declaration and text outside the root become blanks. Each replacement is one
character for one character and newlines stay, so every line and column expat reports is the
one of the file as written.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

_ENTITY = re.compile(r"&(?:amp|lt|gt|quot|apos);|&#[0-9]+;|&#x[0-9A-Fa-f]+;")
_NAME = re.compile(r"[^\s/>=<!?\"']+")
_SPACE = re.compile(r"\s*")
_PLACEHOLDERS = [chr(c) for c in range(0xF8FF, 0xE000, -1)]


@dataclass(frozen=True)
class Tolerated:
    """The text expat is given, and the characters that stand for a bare `&` and an attribute's `<`."""

    text: str
    amp: str
    lt: str

    def restore(self, value: str) -> str:
        """A value or text as tinyxml2 gives it."""
        if self.amp in value or self.lt in value:
            return value.replace(self.amp, "&").replace(self.lt, "<")
        return value


def _blank(text: str) -> str:
    return "".join(c if c in "\r\n" else " " for c in text)


def tolerate(text: str) -> Tolerated:
    """The text with tinyxml2's leniencies rewritten for expat (see the module's docstring)."""
    free = [c for c in _PLACEHOLDERS if c not in text]
    amp, lt = free[0], free[1]
    out: list[str] = []
    depth, at, n, seen_root = 0, 0, len(text), False

    def bare_amps(part: str) -> str:
        pieces, i = [], 0
        for m in re.finditer("&", part):
            pieces.append(part[i:m.start()])
            pieces.append("&" if _ENTITY.match(part, m.start()) else amp)
            i = m.start() + 1
        return "".join(pieces) + part[i:]

    while at < n:
        lt_at = text.find("<", at)
        chunk = text[at:lt_at if lt_at >= 0 else n]
        if depth == 0:
            out.append(_blank(chunk))  # tinyxml2 reads text beside the root element and ignores it
        else:
            out.append(bare_amps(chunk))
        if lt_at < 0:
            break
        at = lt_at
        for opener, closer in (("<!--", "-->"), ("<![CDATA[", "]]>"), ("<?", "?>"), ("<!", ">")):
            if text.startswith(opener, at):
                end = text.find(closer, at + len(opener))
                end = n if end < 0 else end + len(closer)
                part = text[at:end]
                if opener == "<?" and at > 0 and part[2:5].lower() == "xml" and not text[:at].strip():
                    part = _blank(part)  # a declaration after blanks: tinyxml2 takes it, expat refuses it
                out.append(part)
                at = end
                break
        else:
            at, depth, seen_root = _tag(text, at, out, bare_amps, lt, depth, seen_root)
    return Tolerated("".join(out), amp, lt)


def _tag(text: str, start: int, out: list[str], bare_amps: Callable[[str], str], lt: str, depth: int,
         seen_root: bool) -> tuple[int, int, bool]:
    """Copy the tag at `at`, with its attribute values made acceptable; where it ends, the depth after it
    and whether the root has been met. A tag that is malformed is copied as it is, for expat to report."""
    closing = text.startswith("</", start)
    i = start + (2 if closing else 1)
    name = _NAME.match(text, i)
    if name is None:
        out.append("<")
        return start + 1, depth, seen_root
    i = name.end()
    pieces = [text[start:i]]
    while True:
        space = _SPACE.match(text, i)
        pieces.append(space.group())
        i = space.end()
        if text.startswith("/>", i) or text.startswith(">", i):
            end = i + (2 if text.startswith("/>", i) else 1)
            pieces.append(text[i:end])
            out.append("".join(pieces))
            if closing:
                return end, max(depth - 1, 0), seen_root
            if depth == 0 and seen_root:  # a second top-level element: leave it for expat to refuse
                return end, depth, seen_root
            return end, depth + (0 if text[end - 2] == "/" else 1), True
        attr = _NAME.match(text, i)
        eq = re.compile(r"\s*=\s*").match(text, attr.end()) if attr else None
        quote = text[eq.end()] if eq and eq.end() < len(text) else ""
        close = text.find(quote, eq.end() + 1) if quote in ("'", '"') else -1
        if close < 0:  # not name="value": expat says what is wrong
            out.append("".join(pieces))
            return i, depth + (0 if closing else 1), True
        value = text[eq.end() + 1:close]
        pieces.append(text[i:eq.end() + 1] + bare_amps(value).replace("<", lt) + quote)
        i = close + 1
