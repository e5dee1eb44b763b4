"""The terminal of the computer the mission runs on (a real robot's laptop) as the robot's voice and
screen (through hal.channels); with `bwi view`, its touchscreen page too (hal.keyboard).

What the robot says or shows is printed; a question is printed and the next line typed (at the
terminal or on the page) is the answer. Lines are read on a thread of their own, so the tick loop
never waits for the keyboard: a question not answered within its timeout fails, as one nobody
answers does anywhere. Typed answers count as heard with certainty (score 1.0).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import IO, Any

from hal.interfaces import Hypothesis, Question
from hal.keyboard import Keyboard
from hal.request import Request


class Terminal:
    """One keyboard and one screen, shared by the robot's voice and screen."""

    def __init__(self, now: Callable[[], float], robot: str, emit: Callable[[dict[str, Any]], None],
                 out: IO[str] | None = None, lines: IO[str] | None = None):
        self.now, self.robot, self.emit, self.out = now, robot, emit, out or sys.stdout
        self.keyboard = Keyboard()
        self.keyboard.read_terminal(lines)
        self._asking: list[tuple[Request, str, float, Question | None]] = []  # (request, channel, deadline, q)

    def say(self, channel: str, text: str, image: str = "") -> None:
        command = "say" if channel == "voice" else "show"
        self.emit({"kind": "hal", "robot": self.robot, "command": command, "text": text,
                   **({"image": image} if image else {})})
        print(f"[robot] {text}" + (f" (picture: {image})" if image else ""), file=self.out, flush=True)

    def ask(self, channel: str, question: Question | None, timeout: float) -> Request[Any]:
        request: Request[Any] = Request(f"{channel}: {question.text if question else 'listen'}")
        if question is not None:
            self.emit({"kind": "hal", "robot": self.robot, "command": f"ask_{channel}", "text": question.text,
                       "question": question.kind, **({"about": question.about} if question.about else {})})
            options = f" [{'/'.join(question.choices)}]" if question.choices else ""
            print(f"[robot asks] {question.text}{options}\n> ", end="", file=self.out, flush=True)
        self._asking.append((request, channel, self.now() + timeout, question))
        self._show_oldest()
        return request

    def _show_oldest(self) -> None:
        """The touchscreen shows the oldest question waiting (the one the next line answers)."""
        if not self._asking:
            if self.keyboard.asking is not None:
                self.keyboard.settle()
            return
        _, channel, _, question = self._asking[0]
        shown = question or Question("(listening)")
        if self.keyboard.asking is None or self.keyboard.asking.text != shown.text:
            self.keyboard.ask(self.robot, self.robot, shown, channel)

    def close(self) -> None:
        """Nothing to let go of: the reading thread ends with the process."""

    def step(self) -> None:
        """Give typed lines to the oldest question waiting; fail those past their time."""
        while self._asking and (typed := self.keyboard.take()) is not None:
            line = typed[1]
            if line is None:
                if not self.keyboard.present:
                    for request, *_ in self._asking:
                        request.fail("nobody at the terminal")
                    self._asking.clear()
                continue
            request, channel, _, _ = self._asking.pop(0)
            request.feedback["person"] = "terminal"
            self.emit({"kind": "person", "person": "terminal", "robot": self.robot, "says": line})
            request.finish(line if channel == "screen" else [Hypothesis(line, 1.0)] if line else [])
        now = self.now()
        for entry in list(self._asking):
            if now > entry[2]:
                entry[0].fail("nobody answered at the terminal")
                self._asking.remove(entry)
        self._show_oldest()
