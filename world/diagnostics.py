"""Load-time diagnostics: every input mistake becomes a `path:line:col: message` line.

It lives in `world`, the bottom layer, so that every reader of user files (buildings here,
trees and missions in `app`) reports problems the same way.

Loaders collect diagnostics instead of stopping at the first one, so a user sees all the
problems of a file in one pass. `LoadError` carries the list; the CLI prints it and exits 2.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass, field


@dataclass(frozen=True, order=True)
class Diagnostic:
    """One problem in one input file. Lines and columns are 1-based."""

    path: str
    line: int
    col: int
    message: str

    def __str__(self) -> str:
        if self.path.startswith("<"):  # not a file: the command line, say
            return f"{self.path.strip('<>')}: {self.message}"
        return f"{self.path}:{self.line}:{self.col}: {self.message}"


class LoadError(Exception):
    """Raised when an input file (tree, mission, building, ...) cannot be used as written."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics = sorted(set(diagnostics))
        super().__init__("\n".join(str(d) for d in self.diagnostics))


class MissingDataError(LoadError):
    """The files are as they should be, but data they name (a reference data set) is not on this
    machine: running stops (exit 2) while checking files (`bwi validate`) passes them."""


@dataclass
class Diagnostics:
    """A collector that loaders append to while they walk a file. `missing` holds data that is absent
    (not a mistake in the file): alone, they raise MissingDataError; with other problems, a LoadError."""

    items: list[Diagnostic] = field(default_factory=list)
    missing: list[Diagnostic] = field(default_factory=list)

    def add(self, path: str, line: int, col: int, message: str) -> None:
        self.items.append(Diagnostic(path, line, col, message))

    def add_missing(self, path: str, line: int, col: int, message: str) -> None:
        self.missing.append(Diagnostic(path, line, col, message))

    def take(self, error: LoadError) -> None:
        """The problems of a LoadError raised by a reader this loader called."""
        (self.missing if isinstance(error, MissingDataError) else self.items).extend(error.diagnostics)

    def raise_if_any(self) -> None:
        if self.items:
            raise LoadError(self.items + self.missing)
        if self.missing:
            raise MissingDataError(self.missing)

    def __bool__(self) -> bool:
        return bool(self.items)


def closest(name: str, candidates: Iterable[str], n: int = 3) -> list[str]:
    """The valid names closest to `name`, closest first (none when none is close)."""
    return difflib.get_close_matches(name, sorted(set(candidates)), n=n, cutoff=0.5)


def nearest(name: str, candidates: Iterable[str], n: int = 3) -> str:
    """A 'did you mean' suffix naming the closest valid names (empty when none is close)."""
    close = closest(name, candidates, n)
    if not close:
        return ""
    return " (did you mean " + ", ".join(f"'{c}'" for c in close) + "?)"


def choices(name: str, candidates: Iterable[str], what: str, limit: int = 12) -> str:
    """A 'did you mean' suffix, then the valid names themselves (the first `limit`, and how many in all)."""
    names = sorted(set(candidates))
    if not names:
        return f"{nearest(name, names)}; there are no {what}"
    listing = ", ".join(names[:limit]) + (f", ... ({len(names)} in all)" if len(names) > limit else "")
    return f"{nearest(name, names)}; {what}: {listing}"
