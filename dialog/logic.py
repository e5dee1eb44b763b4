"""CORPP's logical reasoner (LR): who may ask for a delivery, as ASP over the people database.

    authorized(P) :- paid(P), prof(P).
    authorized(P) :- registered(P), student(P).

with defaults for what the database leaves out (not paid, not registered) and a closed world for
`authorized`. The possible worlds are the answer sets of one request <item, room, person> by an
authorized person; the reasoner returns them as tuples. Contradictory facts (paid and -paid) make
the program unsatisfiable, which is reported with the database's name.
"""

from __future__ import annotations

import clingo

from dialog.people_db import PeopleDB
from world.diagnostics import nearest

LAWS = """
authorized(P) :- paid(P), prof(P).
authorized(P) :- registered(P), student(P).
-paid(P) :- person(P), not paid(P).
-registered(P) :- person(P), not registered(P).
-authorized(P) :- person(P), not authorized(P).
:- paid(P), -paid(P).
:- registered(P), -registered(P).
"""
REQUEST = """
1 { request(I, R, P) : item(I), room(R), authorized(P) } 1.
#show request/3.
"""


class ReasoningError(ValueError):
    """The database's facts cannot all be true."""


def facts(db: PeopleDB) -> list[str]:
    out = [f"item({i})." for i in db.items] + [f"room({r})." for r in db.rooms]
    for p in db.people:
        out += [f"person({p.name}).", f"{p.role}({p.name}).", f"place({p.name},{p.office})."]
        for key, value in (("paid", p.paid), ("registered", p.registered)):
            if value is not None:
                out.append(f"{'' if value else '-'}{key}({p.name}).")
    out += [f if f.endswith(".") else f + "." for f in db.facts]
    return out


def check_facts(db: PeopleDB) -> None:
    """The database's extra facts may only be about its people."""
    for fact in db.facts:
        try:
            symbol = clingo.parse_term(fact.rstrip(".").lstrip("-"))
        except RuntimeError as error:
            raise ReasoningError(f"{db.source}: fact '{fact}' does not parse: {error}") from None
        for arg in symbol.arguments:
            name = str(arg)
            if symbol.name in ("paid", "registered", "prof", "student", "staff", "authorized") and name not in db.names:
                raise ReasoningError(f"{db.source}: fact '{fact}' is about '{name}', who is not in the database"
                                     f"{nearest(name, db.names)}")


def possible_requests(db: PeopleDB) -> list[tuple[str, str, str]]:
    """Every <item, room, person> the logic allows (one per answer set), sorted."""
    check_facts(db)
    control = clingo.Control(["--warn=none", "0"])
    try:
        control.add("base", [], "\n".join(facts(db)) + LAWS + REQUEST)
        control.ground([("base", [])])
    except RuntimeError as error:
        raise ReasoningError(f"{db.source}: the facts do not parse: {error}") from None
    worlds: list[tuple[str, str, str]] = []
    result = control.solve(on_model=lambda m: worlds.extend(
        tuple(str(a) for a in s.arguments) for s in m.symbols(shown=True)))
    if result.unsatisfiable and not _consistent(db):
        raise ReasoningError(f"{db.source}: contradictory facts (something is said to be and not to be)")
    return sorted(worlds)  # type: ignore[arg-type]


def authorized(db: PeopleDB) -> set[str]:
    return {p for _, _, p in possible_requests(db)}


def _consistent(db: PeopleDB) -> bool:
    control = clingo.Control(["--warn=none"])
    control.add("base", [], "\n".join(facts(db)) + LAWS)
    control.ground([("base", [])])
    return bool(control.solve().satisfiable)
