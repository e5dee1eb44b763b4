"""Goals and observations in the planner's words: fluents of the domain (world/asp/domain.lp) read
with clingo's parser, checked by name, and misspellings explained in plain words
(`parse_fluent`); a goal of one fluent or a conjunction turned into `goal`/`goal_not` facts
(`goal_facts`).

    goal_facts("served(alice,coffee) and -open(d3_414a)")   # ["goal(served(alice,coffee))", "goal_not(open(d3_414a))"]
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import clingo

from world.diagnostics import nearest

FLUENTS = ("loc", "beside", "facing", "open", "battery", "inside", "knows", "mailcollected", "holding",
           "served", "visited", "near", "called", "jammed", "out_of_service", "unattended", "impassable",
           "carried_from", "carried_to")


class PlanningError(ValueError):
    """A goal or an observation that is not a fluent of the domain."""



def parse_fluent(text: str) -> tuple[bool, str]:
    """(positive, fluent) from `served(alice,coffee)` or `-open(d1)` / `not open(d1)`; clingo's spelling."""
    raw = text.strip()
    positive = not (raw.startswith("-") or raw.startswith("not "))
    raw = raw[1:] if raw.startswith("-") else raw[4:] if raw.startswith("not ") else raw
    try:
        symbol = clingo.parse_term(raw, logger=lambda code, message: None)
    except RuntimeError:
        raise PlanningError(f"'{text}' is not a fluent: {_misspelt(raw)}") from None
    if symbol.type != clingo.SymbolType.Function or symbol.name not in FLUENTS:
        name = symbol.name if symbol.type == clingo.SymbolType.Function else raw
        raise PlanningError(f"'{text}': unknown fluent '{name}'{nearest(name, FLUENTS)}; "
                            f"fluents are {', '.join(FLUENTS)}")
    return positive, str(symbol)


def _misspelt(raw: str) -> str:
    """What is wrong with a fluent clingo could not read, in our words rather than the parser's."""
    if capital := re.search(r"(?<![\w\"])[A-Z_]\w*", raw):
        return (f"'{capital.group()}' starts with a capital letter or _, which ASP reads as a variable; "
                "names are lower case (e.g. served(alice,coffee))")
    if re.search(r"\(\s*,|,\s*[,)]|\(\s*\)", raw):
        return "an argument is missing (e.g. served(alice,coffee))"
    if raw.count("(") != raw.count(")"):
        return "the brackets do not match"
    return "write it as name(argument, ...), e.g. served(alice,coffee) or loc(l1_101)"


def goal_facts(goal: str | Sequence[str]) -> list[str]:
    """Goal facts from one fluent or a conjunction (a list, or text joined by ' and ' / ',' between fluents)."""
    parts = [goal] if isinstance(goal, str) else list(goal)
    facts = []
    for part in parts:
        for fluent in _split(part):
            positive, atom = parse_fluent(fluent)
            facts.append(f"{'goal' if positive else 'goal_not'}({atom})")
    if not facts:
        raise PlanningError("an empty goal")
    return facts


def _split(text: str) -> list[str]:
    """Top-level ' and ' / ',' separated fluents (commas inside parentheses stay)."""
    out, depth, current = [], 0, ""
    for ch in text.replace(" and ", ";"):
        depth += ch == "("
        depth -= ch == ")"
        if ch in ",;" and depth == 0:
            out.append(current)
            current = ""
        else:
            current += ch
    return [p.strip() for p in [*out, current] if p.strip()]
