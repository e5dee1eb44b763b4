"""The person at this computer: what they type at the terminal or on the robot's touchscreen page
(`/screen/<robot>` of `bwi view`) arrives in one queue, so either answers the robot.

Two kinds of asker use it. On simulated time the world can wait for a person (`bwi run
--interactive`: a human answers for the simulated people), so `wait` blocks until a line comes.
On a real robot's time nobody may block the tick loop (hal.terminal), so `take` only looks.

While something is asked, `asking` describes it and every observer (the touchscreen's server) is
told; when it is settled they are told again with None. Observers are called on the asker's
thread and must not block.
"""

from __future__ import annotations

import queue
import sys
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import IO

from hal.interfaces import Question

YES_NO = ("favour", "identity", "confirm", "heard_right", "open_door")  # kinds answered yes or no


@dataclass(frozen=True)
class Asking:
    """A question waiting for the person here: who it is for (a simulated person's name, or the
    robot's own screen), its text and the answers it offers (none: free text)."""

    number: int
    robot: str
    person: str
    text: str
    kind: str
    choices: tuple[str, ...]
    channel: str

    def as_dict(self) -> dict[str, object]:
        return {"number": self.number, "robot": self.robot, "person": self.person, "text": self.text,
                "kind": self.kind, "choices": list(self.choices), "channel": self.channel}


def offered(question: Question) -> tuple[str, ...]:
    """The answers a touchscreen shows as buttons."""
    if question.choices:
        return tuple(question.choices)
    return ("yes", "no") if question.kind in YES_NO else ()


class Keyboard:
    """Lines typed here, from the terminal (`read_terminal`) and from any page (`type`)."""

    def __init__(self) -> None:
        self._lines: queue.Queue[tuple[str, str | None]] = queue.Queue()  # (source, line; None: source ended)
        self._sources: set[str] = set()
        self._lock = threading.Lock()
        self._count = 0
        self.asking: Asking | None = None
        self.observers: list[Callable[[Asking | None], None]] = []
        self.reader: threading.Thread | None = None

    def read_terminal(self, lines: IO[str] | None = None) -> None:
        """Take the lines of `lines` (standard input) as typed answers, on a thread of their own."""
        if self.reader is not None:
            return
        self._sources.add("terminal")
        self.reader = threading.Thread(target=self._read, args=(lines or sys.stdin,), daemon=True)
        self.reader.start()

    def _read(self, lines: IO[str]) -> None:
        for line in lines:
            self._lines.put(("terminal", line.strip()))
        self._lines.put(("terminal", None))

    def open_page(self) -> None:
        """A page (the touchscreen) can type from now on: the end of the terminal's input is no longer
        the end of the person."""
        self._sources.add("page")

    def type(self, line: str) -> None:
        """A line typed on the page (any thread)."""
        self._lines.put(("page", line.strip()))

    # -- asking ----------------------------------------------------------------------------------

    def ask(self, robot: str, person: str, question: Question, channel: str) -> Asking:
        with self._lock:
            self._count += 1
            self.asking = Asking(self._count, robot, person, question.text, question.kind, offered(question), channel)
        self._tell(self.asking)
        return self.asking

    def settle(self) -> None:
        self.asking = None
        self._tell(None)

    def _tell(self, asking: Asking | None) -> None:
        for observer in list(self.observers):
            observer(asking)

    def take(self) -> tuple[str, str | None] | None:
        """The next line typed, if there is one: (source, line), line None when that source ended."""
        try:
            source, line = self._lines.get_nowait()
        except queue.Empty:
            return None
        if line is None:
            self._sources.discard(source)
        return source, line

    def wait(self) -> str | None:
        """Block until a line is typed; None when nobody is left to type one."""
        while self._sources:
            try:
                source, line = self._lines.get(timeout=0.5)  # in slices, so that Ctrl-C gets through
            except queue.Empty:
                continue
            if line is not None:
                return line
            self._sources.discard(source)
        return None

    @property
    def present(self) -> bool:
        """Somebody can still type: the terminal has not ended, or a page is open."""
        return bool(self._sources)
