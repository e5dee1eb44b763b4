"""Grounding meanings in the building: each `the(P)` becomes an ASP query over the building's facts
(dialog.language.places, the names the planner uses), answered by clingo; actions become goals.

    walk(the(\\x.(office(x) & owns(p_alice,x))))   ->   Goal(walk, location=l3_508)

    the_0(X) :- office(X), owns(p_alice,X).

Superlatives (the easternmost, the middle one, the one closest to X) choose among the answers of
the rest of the description with clingo's aggregates. A description several places fit is an
ambiguity the dialog agent asks about; one nothing fits is no goal.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import clingo
from nltk.sem.logic import (
    AbstractVariableExpression,
    AndExpression,
    ApplicationExpression,
    ConstantExpression,
    EqualityExpression,
    ExistsExpression,
    Expression,
    LambdaExpression,
)

from dialog.language.goal import Goal
from dialog.language.places import place_facts
from dialog.language.words import ITEM, PERSON, PLACE
from world.building import Building

ACTIONS = {"walk": ("location",), "bring": ("item", "recipient"), "search": ("person", "location"),
           "move": ("item", "source", "destination")}
SUPERLATIVES = {"most_east": ("east", "#max"), "most_west": ("east", "#min"),
                "most_north": ("north", "#max"), "most_south": ("north", "#min")}


class NotGrounded(Exception):
    """A meaning the building has nothing for (or that is not a goal)."""


@dataclass
class Referent:
    """The entities a noun phrase may mean: one, several (ambiguous, with what describes them) or none."""

    names: list[str]
    description: str = ""  # the head noun, for the question ("which lounge?")
    kinds: list[str] = field(default_factory=list)


class Grounder:
    """Answers descriptions over one building's facts."""

    def __init__(self, building: Building):
        self.building = building
        self.facts, self.symbols = place_facts(building)

    # -- entities ------------------------------------------------------------------------------

    def refer(self, expression: Expression) -> Referent:
        """The entities a noun phrase's meaning picks out."""
        if isinstance(expression, ConstantExpression):
            name = self.symbols.to_name.get(expression.variable.name)
            if name is None:
                raise NotGrounded(f"{expression} is nothing in {self.building.name}")
            return Referent([name], kinds=[self.symbols.kind[expression.variable.name]])
        function, args = expression.uncurry() if isinstance(expression, ApplicationExpression) else (None, [])
        if isinstance(function, ConstantExpression) and function.variable.name == "the" and len(args) == 1:
            constants = self._query(args[0])
            names = [self.symbols.to_name[c] for c in constants if c in self.symbols.to_name]
            return Referent(names, _head(args[0]), [self.symbols.kind[self.symbols.to_constant[n]] for n in names])
        raise NotGrounded(f"{expression} does not name anything")

    def kind_of(self, name: str) -> str:
        return self.symbols.kind[self.symbols.to_constant[name]]

    # -- actions ---------------------------------------------------------------------------------

    def goals(self, meaning: Expression) -> list[Goal]:
        """The goals a command's meaning may be (several when a description fits several places; none
        when it is not an action, or names or describes nothing in the building)."""
        action = head_of(meaning)
        args = meaning.uncurry()[1] if isinstance(meaning, ApplicationExpression) else []
        if action not in ACTIONS or len(args) != len(ACTIONS[action]):
            return []
        try:
            referents = [self.refer(a) if not _is(a, "anywhere") else Referent([""], kinds=[PLACE]) for a in args]
        except NotGrounded:
            return []
        goals = [self._goal(action, list(names)) for names in itertools.product(*(r.names for r in referents))]
        return [goal for goal in goals if goal is not None]

    def _goal(self, action: str, names: list[str]) -> Goal | None:
        """A goal when the arguments are of the kinds the action takes (None if not)."""
        kinds = [self.kind_of(n) if n else PLACE for n in names]
        if action == "walk":
            if kinds[0] == PLACE:
                return Goal("walk", location=names[0])
            if kinds[0] == PERSON:  # "go to alice": to her office
                return Goal("walk", location=self.building.people[names[0]].office, person=names[0])
            return None
        if action == "bring":
            if kinds[0] != ITEM:
                return None
            if kinds[1] == PERSON:
                return Goal("bring", item=names[0], person=names[1])
            if kinds[1] == PLACE:
                owners = [p.name for p in self.building.people.values() if p.office == names[1]]
                return Goal("bring", item=names[0], person=owners[0] if len(owners) == 1 else None,
                            location=names[1])
            return None
        if action == "move":
            return self._move(names, kinds)
        if kinds[0] == PERSON and kinds[1] == PLACE:
            return Goal("search", person=names[0], location=names[1] or None)
        return None

    def _move(self, names: list[str], kinds: list[str]) -> Goal | None:
        """An item from one room to another; a person's room is their office ("to alice")."""
        rooms = [n if k == PLACE else self.building.people[n].office if k == PERSON else None
                 for n, k in zip(names[1:], kinds[1:])]
        if kinds[0] != ITEM or not all(rooms) or rooms[0] == rooms[1]:
            return None
        return Goal("move", item=names[0], source=rooms[0], location=rooms[1],
                    person=names[2] if kinds[2] == PERSON else None)

    # -- ASP ---------------------------------------------------------------------------------

    def _query(self, description: Expression) -> list[str]:
        if not isinstance(description, LambdaExpression):
            raise NotGrounded(f"{description} is not a description")
        rules: list[str] = []
        top = _Translator(self, rules).description(description)
        control = clingo.Control(["--warn=none"])
        control.add("base", [], self.facts + "\n" + "\n".join(rules) + f"\n#show {top}/1.")
        control.ground([("base", [])])
        found: list[str] = []
        with control.solve(yield_=True) as handle:
            for model in handle:
                found = sorted(str(s.arguments[0]) for s in model.symbols(shown=True))
                break
        return found

    def position(self, name: str) -> tuple[float, float, str] | None:
        b = self.building
        if name in b.locations:
            return (*b.locations[name].centre, b.locations[name].floor)
        if name in b.objects:
            thing = b.objects[name]
            return thing.pose.x, thing.pose.y, thing.floor
        if name in b.people and b.people[name].office in b.locations:
            return self.position(b.people[name].office)
        return None


class _Translator:
    """Turns descriptions into ASP rules, one predicate `the_N/1` per description."""

    def __init__(self, grounder: Grounder, rules: list[str]):
        self.grounder, self.rules = grounder, rules
        self.fresh = itertools.count()  # variables
        self.named = itertools.count()  # the predicates of this one program

    def description(self, expression: LambdaExpression) -> str:
        name = f"the_{next(self.named)}"
        x = self._var()
        literals, special = self.body(expression.term, {expression.variable.name: x})
        candidates = f"cand_{name}"
        self.rules.append(f"{candidates}({x}) :- {', '.join(literals or ['place(' + x + ')'])}.")
        body = f"{candidates}({x})"
        for predicate, args in special:
            if predicate in SUPERLATIVES:
                axis, aggregate = SUPERLATIVES[predicate]
                body += f", {axis}({x},V), V = {aggregate}{{W,Y : {candidates}(Y), {axis}(Y,W)}}"
            elif predicate == "middle":  # as many candidates on either side, east-west and north-south
                for axis in ("east", "north"):
                    m, below, above = f"M{axis}", f"B{axis}", f"A{axis}"
                    body += (f", {axis}({x},{m}), {below} = #count{{Y : {candidates}(Y), {axis}(Y,W), W < {m}}}, "
                             f"{above} = #count{{Y : {candidates}(Y), {axis}(Y,W), W > {m}}}, {below} = {above}")
            elif predicate == "closest":
                distance = self._distances(args[1])
                body += f", {distance}({x},D), D = #min{{E,Y : {candidates}(Y), {distance}(Y,E)}}"
        self.rules.append(f"{name}({x}) :- {body}.")
        return name

    def body(self, expression: Expression, names: dict[str, str]) -> tuple[list[str], list[tuple[str, list]]]:
        if isinstance(expression, AndExpression):
            a, sa = self.body(expression.first, names)
            b, sb = self.body(expression.second, names)
            return a + b, sa + sb
        if isinstance(expression, ExistsExpression):
            return self.body(expression.term, {**names, expression.variable.name: self._var()})
        if isinstance(expression, EqualityExpression):
            (a, la), (b, lb) = self.term(expression.first, names), self.term(expression.second, names)
            return [f"{a} = {b}", *la, *lb], []
        if isinstance(expression, ApplicationExpression):
            function, args = expression.uncurry()
            if not isinstance(function, ConstantExpression):
                raise NotGrounded(f"cannot ask the building about {expression}")
            predicate = function.variable.name
            if predicate in SUPERLATIVES or predicate in ("middle", "closest"):
                return [], [(predicate, args)]
            terms = [self.term(a, names) for a in args]
            return [f"{predicate}({','.join(t for t, _ in terms)})"] + [lit for _, more in terms for lit in more], []
        raise NotGrounded(f"cannot ask the building about {expression}")

    def term(self, expression: Expression, names: dict[str, str]) -> tuple[str, list[str]]:
        """An argument as an ASP term, with the literals a nested description adds."""
        if isinstance(expression, AbstractVariableExpression) and expression.variable.name in names:
            return names[expression.variable.name], []
        if isinstance(expression, ConstantExpression):
            return expression.variable.name, []
        if isinstance(expression, ApplicationExpression):  # a nested description: its own predicate
            function, args = expression.uncurry()
            if isinstance(function, ConstantExpression) and function.variable.name == "the" \
                    and len(args) == 1 and isinstance(args[0], LambdaExpression):
                inner, v = self.description(args[0]), self._var()
                return v, [f"{inner}({v})"]
        raise NotGrounded(f"cannot ask the building about {expression}")

    def _var(self) -> str:
        return f"X{next(self.fresh)}"

    def _distances(self, reference: Expression) -> str:
        """Facts dist_N(X, D): decimetres from each place and thing to the nearest of what `reference`
        may mean on its floor ("the office closest to the kitchen": to either floor's kitchen)."""
        referent = self.grounder.refer(reference)
        spots = [s for s in (self.grounder.position(n) for n in referent.names) if s is not None]
        if not spots:
            raise NotGrounded(f"nothing is {reference}")
        name = f"dist_{next(self.named)}"
        c, b = self.grounder.symbols.to_constant, self.grounder.building
        for place in list(b.locations) + list(b.objects):
            here = self.grounder.position(place)
            near = [math.dist(here[:2], s[:2]) for s in spots if here is not None and s[2] == here[2]]
            if near and place not in referent.names:
                self.rules.append(f"{name}({c[place]},{round(min(near) * 10)}).")
        return name


def body_of(meaning: Expression) -> Expression:
    """A meaning without its leading lambdas: `\\i p.bring(i,p)` -> `bring(i,p)`."""
    while isinstance(meaning, LambdaExpression):
        meaning = meaning.term
    return meaning


def head_of(meaning: Expression) -> str:
    """The name of what a meaning applies (`bring` of `bring(i_coffee,p_bob)`), or ""."""
    function = meaning.uncurry()[0] if isinstance(meaning, ApplicationExpression) else meaning
    return function.variable.name if isinstance(function, ConstantExpression) else ""


def _is(expression: Expression, constant: str) -> bool:
    return isinstance(expression, ConstantExpression) and expression.variable.name == constant


def _head(description: Expression) -> str:
    """The description's noun, for questions: \\x.(lounge(x) & on(x, f2)) -> "lounge"."""
    term = description.term if isinstance(description, LambdaExpression) else description
    while isinstance(term, AndExpression):
        term = term.first
    if isinstance(term, ApplicationExpression):
        function, args = term.uncurry()
        name = function.variable.name
        if name == "is_thing" and isinstance(args[1], ConstantExpression):
            return args[1].variable.name.removeprefix("k_").replace("_", " ")
        if name == "titled":
            return "person"
        return name.replace("_", " ")
    return "one"

