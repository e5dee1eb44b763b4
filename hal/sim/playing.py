"""The person at this computer plays the simulated people the robot meets (`bwi run --interactive`).

Every question the robot puts to someone near it comes here: the prompt names whom the robot asks
and who is near enough to hear it, and the answer is typed as one of them. A plain answer is the
addressee's when they are near, else the nearest hearer's; "NAME: answer" answers as NAME (one of
those near); "nobody" leaves the question unanswered, as if nobody were there. What is typed is
what that person said, word for word: no simulated recognizer hears it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from hal.interfaces import Question
from hal.keyboard import Keyboard, offered

NOBODY = "nobody"


@dataclass(frozen=True)
class Played:
    """One typed answer: who said it (a name of the simulated people) and what they said."""

    person: str
    text: str


def prompt(question: Question, near: list[str], default: str) -> str:
    """The lines the question is shown in, the answer's prompt last on a line of its own."""
    options = offered(question)
    asked = question.to or "whoever is near"
    lines = [f"\n[{asked} is asked] {question.text}" + (f" [{'/'.join(options)}]" if options else "")]
    others = [n for n in near if n != default]
    if question.to and question.to not in near:
        lines.append(f"  {question.to} is not near the robot.")
    how = f"  Near the robot: {', '.join(near)}. You answer as {default}"
    how += f"; \"{others[0]}: ...\" answers as {others[0]}" if others else ""
    lines.append(how + f"; \"{NOBODY}\" for no answer.")
    return "\n".join(lines) + "\n> "


def answerer(question: Question, near: list[str]) -> str:
    """Whom a plain answer comes from: the one asked, when near, else the nearest of those near."""
    return question.to if question.to in near else near[0]


def parse(line: str, near: list[str], default: str, people: list[str]) -> Played | str | None:
    """A typed line as an answer (Played), as nobody's answer (None), or a problem to show (str)."""
    text = line.strip()
    if text.lower() == NOBODY:
        return None
    named = re.match(r"^\s*([A-Za-z][\w-]*)\s*:\s*(.*)$", line)
    if named is not None:
        who = next((n for n in people if n.lower() == named.group(1).lower()), None)
        if who is not None and who not in near:
            return f"{who} is not near the robot (near: {', '.join(near)}); answer again> "
        if who is not None:
            return Played(who, named.group(2).strip())
    return Played(default, text)  # not a person's name before the colon: the words themselves


def play(keyboard: Keyboard, robot: str, question: Question, channel: str, near: list[str],
         people: list[str]) -> Played | None:
    """Ask the person here to answer as one of `near` (names, nearest first; never empty); the
    simulated world waits for them. None: nobody answers (they said so, or nobody is left to type)."""
    default = answerer(question, near)
    print(prompt(question, near, default), end="", flush=True)
    keyboard.ask(robot, default, question, channel)
    try:
        while True:
            line = keyboard.wait()
            if line is None:
                return None
            answer = parse(line, near, default, people)
            if not isinstance(answer, str):
                return answer
            print(answer, end="", flush=True)
    finally:
        keyboard.settle()
