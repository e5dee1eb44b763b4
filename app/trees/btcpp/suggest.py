"""Which known node an unknown XML node ID may have meant: by what its name says and the ports it
is given, not only by spelling. `ControllerSelector default_controller="FollowPath"` (were it unknown)
is nearest to a node whose name means choosing a controller and whose ports overlap, not to
`CallElevator`, which merely shares letters with it.

A name is split into words (ControllerSelector: controller, selector), each word brought to one
spelling of its meaning by `SYNONYMS` (selector, picker, chooser: select), and candidates are
ranked by the words they share, then the ports they share, then spelling."""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable

# Words that node names use for one meaning: each row's first word stands for the rest.
SYNONYMS: tuple[tuple[str, ...], ...] = (
    ("select", "selector", "choose", "chooser", "pick", "picker", "switch"),
    ("control", "controller", "follow", "follower", "track", "tracker"),
    ("plan", "planner", "planning", "compute", "route", "path"),
    ("costmap", "map", "obstacle", "obstacles", "layer"),
    ("clear", "clearing", "reset", "forget", "erase", "wipe"),
    ("spin", "turn", "rotate", "rotation"),
    ("back", "backup", "reverse", "backwards"),
    ("drive", "heading", "move", "travel", "straight"),
    ("wait", "sleep", "pause", "delay"),
    ("goal", "goals", "target", "destination", "pose", "poses"),
    ("reach", "reached", "arrive", "arrived", "nearby", "near"),
    ("update", "updated", "updater", "changed", "new"),
    ("battery", "charge", "charging", "power"),
    ("stuck", "blocked", "jammed"),
    ("recovery", "recover", "retry", "fallback"),
    ("rate", "hz", "frequency", "speed", "distance", "throttle"),
    ("check", "checker", "validate", "valid", "is", "would"),
    ("navigate", "go", "goto", "navigation"),
    ("say", "speak", "talk", "announce"),
    ("ask", "question", "query"),
    ("door", "doorway"),
    ("elevator", "lift"),
)
_MEANING = {word: row[0] for row in SYNONYMS for word in row}
_FILLER = {"to", "a", "an", "the", "of", "on", "and", "if", "id"}


def meaning(name: str) -> set[str]:
    """The meanings of the words of a node or port name (camelCase, snake_case or kebab-case)."""
    words = re.findall(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+|\d+", name)
    return {_MEANING.get(w.lower(), w.lower()) for w in words if w.lower() not in _FILLER}


def suggestions(node_id: str, ports: Iterable[str], candidates: dict[str, Iterable[str]], n: int = 3) -> list[str]:
    """The `n` candidate IDs nearest `node_id` given with `ports`: those sharing meaning or ports first."""
    wanted = meaning(node_id)
    given = {meaning_word for port in ports for meaning_word in meaning(port)} | set(ports)
    scored = []
    for cand, cand_ports in candidates.items():
        cand_ports = list(cand_ports)
        words = len(wanted & meaning(cand))
        shared = len(given & ({w for p in cand_ports for w in meaning(p)} | set(cand_ports)))
        spelling = difflib.SequenceMatcher(None, node_id.lower(), cand.lower()).ratio()
        if words or shared or spelling >= 0.6:
            scored.append((-(2 * words + shared + spelling), cand))
    return [cand for _, cand in sorted(scored)[:n]]


def did_you_mean(node_id: str, ports: Iterable[str], candidates: dict[str, Iterable[str]]) -> str:
    close = suggestions(node_id, ports, candidates)
    return " (did you mean " + ", ".join(f"'{c}'" for c in close) + "?)" if close else ""


def known_nodes(skills: dict) -> dict[str, list[str]]:
    """Every ID the reader knows, with the ports a file gives it: skills by their BT.CPP ID, the controls."""
    from app.trees.btcpp import catalog

    known: dict[str, list[str]] = {node_id: [] for node_id in catalog.known_ids(skills)}
    for node_id, dec in catalog.DECORATORS.items():
        known[node_id] = list(dec.ports)
    for node_id, (_, renamed, _) in catalog.ACTIONS.items():
        known[node_id] = list(renamed)
    for tag, cls in skills.items():
        known[catalog.camel(tag)] = [*cls.input_ports(), *cls.output_ports()]
    return known
