"""CORPP's probabilistic reasoner (PR): a prior over requests <item, room, person> in P-log, solved
with plingo (the `plog` frontend: `&random`, `&pr`, `&obs`, `&do`).

The program says what people usually want and where: a request's room is the person's office
with probability 0.8, and the item depends on the time of day (coffee in the morning, 0.8). What
is known now enters as the seed describes: the current time, a fact, by `&do`; the logical
reasoner's verdict that someone may not ask, a value of a random attribute, by `&obs(...) = false`.
The prior is read off plingo's answer sets and their probabilities.
"""

from __future__ import annotations

from collections.abc import Iterable

import clingo
from clingo.application import Flag

from dialog.people_db import PeopleDB

ROOM_OF_PERSON = "8/10"  # pr(req_room = office of the person who asks)
ITEM_BY_TIME = {"morning": ("coffee", "8/10"), "noon": ("sandwich", "7/10"), "afternoon": ("soda", "6/10")}

Request = tuple[str, str, str]  # (item, room, person)


class PlogError(ValueError):
    """The P-log program does not parse or ground."""


def program(db: PeopleDB, time: str, allowed: Iterable[str] | None = None,
            item_by_time: dict[str, tuple[str, str]] | None = None) -> str:
    """The P-log program for `db` at `time`; people not in `allowed` are observed not to ask."""
    table = ITEM_BY_TIME if item_by_time is None else item_by_time
    lines = [f"item({i}). " for i in db.items] + [f"room({r})." for r in db.rooms]
    lines += [f"person({p.name}). place({p.name},{p.office})." for p in db.people]
    lines += [f"time({t})." for t in db.times]
    lines += [
        "&random { curr_time(T) : time(T) }.",
        "&random { req_item(X) : item(X) }.",
        "&random { req_room(X) : room(X) }.",
        "&random { req_person(X) : person(X) }.",
        f'&pr {{ req_room(R) }} = "{ROOM_OF_PERSON}" :- req_person(P), place(P, R).',
    ]
    for t, (item, p) in table.items():
        if t in db.times and item in db.items:
            lines.append(f'&pr {{ req_item({item}) }} = "{p}" :- curr_time({t}).')
    lines.append(f"&do {{ curr_time({time}) }}.")
    if allowed is not None:
        lines += [f"&obs {{ req_person({p}) }} = false." for p in db.names if p not in set(allowed)]
    lines.append("#show req_item/1. #show req_room/1. #show req_person/1.")
    return "\n".join(lines) + "\n"


def solve(text: str, source: str = "<p-log>") -> dict[Request, float]:
    """The distribution over requests a P-log program defines (requests with probability 0 left out)."""
    from plingo.plingo_app import PlingoApp
    from plingo.probability import ProbabilityModule

    app = PlingoApp()
    app.frontend = "plog"
    messages: list[str] = []
    control = clingo.Control(["--warn=none"], logger=lambda code, message: messages.append(message))
    try:
        app.evidence_file = ""
        observer = _preprocess(app, control, text)
        control.ground([("base", [])])
    except RuntimeError as error:
        detail = "; ".join(m.strip() for m in messages) or str(error)
        raise PlogError(f"{source}: the P-log program has an error: {detail}") from None
    control.configuration.solve.opt_mode = f"enum,{2**63 - 1},{2**63 - 1}"
    control.configuration.solve.models = 0
    worlds: list[tuple[Request, list[int]]] = []

    def keep(model: clingo.Model) -> None:
        values = {s.name: str(s.arguments[0]) for s in model.symbols(shown=True)}
        worlds.append(((values["req_item"], values["req_room"], values["req_person"]), list(model.cost)))

    control.solve(on_model=keep)
    if not worlds:
        raise PlogError(f"{source}: the P-log program has no possible world")
    probabilities = ProbabilityModule([c for _, c in worlds], observer.priorities,
                                      ["plog", Flag(False), app.power_of_ten]).model_probs
    prior: dict[Request, float] = {}
    for (request, _), p in zip(worlds, probabilities):
        if p > 0:
            prior[request] = prior.get(request, 0.0) + p
    return dict(sorted(prior.items()))


def _preprocess(app, control: clingo.Control, text: str):
    """plingo's own front end, on a program given as text (its application reads files)."""
    import os
    import tempfile

    handle, path = tempfile.mkstemp(suffix=".lp")
    try:
        with os.fdopen(handle, "w") as out:
            out.write(text)
        return app._preprocessing(control, [path])  # plingo 1.1's translation of &random/&pr/&obs/&do
    finally:
        os.unlink(path)


def prior(db: PeopleDB, time: str, allowed: Iterable[str] | None = None) -> dict[Request, float]:
    """P(request) from commonsense at `time`, knowing who may ask (`allowed`, from the logical reasoner)."""
    return solve(program(db, time, allowed), f"{db.source} (P-log)")
