"""Grounding meanings in the building: each `the(P)` becomes an ASP query over the building's facts
(dialog.language.places, the names the planner uses), answered by clingo; actions become goals.

    walk(the(\\x.(office(x) & owns(p_alice,x))))   ->   Goal(walk, location=l3_508)

    the_0(X) :- office(X), owns(p_alice,X).

A description and the descriptions nested in it are one program, so a relation picks among its
noun's candidates and the nested nouns' at once ("the pod next to the lounge": of two lounges, the
one with a pod beside it). A relation with a loose reading (next to, beside, between, across from,
near: see dialog.language.relations) is read loosely only when nothing fits it strictly.

The words that choose among what the rest of the description fits, with clingo's aggregates, in
this order: the corner one (in a corner of the floor, else at an extreme both east-west and
north-south among three or more), the middle one (between two of its kind, on the line between
them: the one between the most such pairs), the north / south / east / west / upper / lower / left /
right one (the farthest that way, within TIE of it: "upper left" is the farthest north-west), the
smallest / largest (by floor area), and the one closest to X. A word that picks none of them
chooses nothing ("the middle lab next to the kitchen": the one lab next to it; items have no place). A
description several places fit is an ambiguity the dialog agent asks about; one nothing fits is no
goal.
"""

from __future__ import annotations

import itertools
import math
import re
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
DIRECTIONS = {"most_east": (1, 0), "most_west": (-1, 0), "most_north": (0, 1), "most_south": (0, -1)}
CHOOSERS = ("corner", "middle", *DIRECTIONS, "smallest", "largest", "closest")
LOOSE = ("next_to", "beside", "between", "across_from", "near")  # with a loose reading (dialog.language.relations)
TIE = 8  # decimetres within the farthest one that way that are as far
TIE_SPREAD = 25  # thousandths of the candidates' spread, the same for two ways at once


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
            referents = [self._argument(a) for a in args]
        except NotGrounded:
            return []
        goals = [self._goal(action, [n for n, _ in pairs], [k for _, k in pairs])
                 for pairs in itertools.product(*(list(zip(r.names, r.kinds)) for r in referents))]
        return [goal for goal in goals if goal is not None]

    def _argument(self, argument: Expression) -> Referent:
        """What a verb's argument may be: `anywhere` (search's place not said), `something` (an item
        not yet said: "move the container to 101", a word the lexicon lacks after "the"), or what it names."""
        if _is(argument, "anywhere"):
            return Referent([""], kinds=[PLACE])
        if _is(argument, "something"):
            return Referent([""], "something", kinds=[ITEM])
        return self.refer(argument)

    def _goal(self, action: str, names: list[str], kinds: list[str]) -> Goal | None:
        """A goal when the arguments are of the kinds the action takes (None if not); a name "" is a
        part not yet said."""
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
                return Goal("bring", item=names[0] or None, person=names[1])
            if kinds[1] == PLACE:
                owners = self.building.owners_of(names[1])
                return Goal("bring", item=names[0] or None, person=owners[0] if len(owners) == 1 else None,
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
        return Goal("move", item=names[0] or None, source=rooms[0], location=rooms[1],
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
        body = ", ".join(literals or [f"place({x})"])
        loose = _loosened(body)
        if loose == body:
            self.rules.append(f"{candidates}({x}) :- {body}.")
        else:  # the loose reading only when nothing fits the strict one
            self.rules += [f"strict_{name}({x}) :- {body}.", f"any_{name} :- strict_{name}(_).",
                           f"{candidates}({x}) :- strict_{name}({x}).",
                           f"{candidates}({x}) :- {loose}, not any_{name}."]
        chosen, present = candidates, [p for p, _ in special]
        stages = [c for c in ("corner", "middle") if c in present]
        stages += ["farthest"] * any(p in DIRECTIONS for p in present)
        stages += [c for c in ("smallest", "largest", "closest") if c in present]
        for stage, chooser in enumerate(stages):
            tag = f"{name}_{stage}"
            if chooser == "farthest":
                picked = self._farthest(chosen, [p for p in present if p in DIRECTIONS], tag)
            elif chooser in ("smallest", "largest"):
                picked = self._size(chosen, "#min" if chooser == "smallest" else "#max", tag)
            elif chooser == "closest":
                picked = self._closest(chosen, next(a for p, a in special if p == "closest")[1], tag)
            else:
                picked = getattr(self, f"_{chooser}")(chosen, tag)
            # A word that picks none keeps them all: the middle lab next to the kitchen is the one next to it,
            # the right mug one with no place (items have no position or floor area).
            self.rules += [f"got_{tag} :- {picked}(_).", f"out_{tag}(X) :- {picked}(X).",
                           f"out_{tag}(X) :- {chosen}(X), not got_{tag}."]
            chosen = f"out_{tag}"
        self.rules.append(f"{name}(X) :- {chosen}(X).")
        return name

    def _farthest(self, among: str, directions: list[str], tag: str) -> str:
        """The ones farthest that way, within TIE. Two ways at once ("upper left") are summed as a plan is
        read: each over the candidates' spread that way, so a wide floor does not make one way count more."""
        east = sum(DIRECTIONS[d][0] for d in directions)
        north = sum(DIRECTIONS[d][1] for d in directions)
        score, rules = f"score_{tag}", []
        if east and north:
            for axis in ("east", "north"):
                rules += [f"lo_{axis}_{tag}(M) :- M = #min{{V,Y : {among}(Y), {axis}(Y,V)}}, {among}(_).",
                          f"hi_{axis}_{tag}(M) :- M = #max{{V,Y : {among}(Y), {axis}(Y,V)}}, {among}(_)."]
            rules.append(f"{score}(Y,({east})*(E-LE)*1000/(HE-LE+1)+({north})*(N-LN)*1000/(HN-LN+1)) :- "
                         f"{among}(Y), east(Y,E), north(Y,N), lo_east_{tag}(LE), hi_east_{tag}(HE), "
                         f"lo_north_{tag}(LN), hi_north_{tag}(HN).")
            tie = TIE_SPREAD
        else:
            rules.append(f"{score}(Y,({east})*E+({north})*N) :- {among}(Y), east(Y,E), north(Y,N).")
            tie = TIE
        rules.append(f"far_{tag}(X) :- {score}(X,S), M = #max{{T,Y : {score}(Y,T)}}, S >= M - {tie}.")
        self.rules += rules
        return f"far_{tag}"

    def _size(self, among: str, aggregate: str, tag: str) -> str:
        self.rules.append(f"size_{tag}(X) :- {among}(X), area(X,A), A = {aggregate}{{B,Y : {among}(Y), area(Y,B)}}.")
        return f"size_{tag}"

    def _closest(self, among: str, reference: Expression, tag: str) -> str:
        """The closest on each floor where what `reference` may mean is: "the office closest to the kitchen"
        of two floors' kitchens is one office on each (the agent asks which), not the one nearer its own."""
        distance = self._distances(reference)
        self.rules.append(f"close_{tag}(X) :- {among}(X), {distance}(X,D), on(X,F), "
                          f"D = #min{{E,Y : {among}(Y), {distance}(Y,E), on(Y,F)}}.")
        return f"close_{tag}"

    def _corner(self, among: str, tag: str) -> str:
        """In a corner of the floor; if none is, at an extreme both ways among three or more."""
        rules = [f"geo_{tag}(X) :- {among}(X), corner(X).", f"any_{tag} :- geo_{tag}(_).",
                 f"corner_{tag}(X) :- geo_{tag}(X).",
                 f"corner_{tag}(X) :- {among}(X), ext_east_{tag}(X), ext_north_{tag}(X), not any_{tag}, "
                 f"#count{{Y : {among}(Y)}} >= 3."]
        for axis in ("east", "north"):
            for aggregate, sign in (("#max", "-"), ("#min", "+")):
                compare = ">=" if aggregate == "#max" else "<="
                rules.append(f"ext_{axis}_{tag}(X) :- {among}(X), {axis}(X,V), "
                             f"M = {aggregate}{{W,Y : {among}(Y), {axis}(Y,W)}}, V {compare} M {sign} {TIE}.")
        self.rules += rules
        return f"corner_{tag}"

    def _middle(self, among: str, tag: str) -> str:
        """Between two of its kind on its floor, within a quarter of their distance of the line joining
        them, and next to both if any is: of those, the one between the most such pairs (the middle of
        a row)."""
        self.rules += [
            f"mid_{tag}(X,A,B) :- {among}(X), {among}(A), {among}(B), A < B, X != A, X != B, "
            "on(X,F), on(A,F), on(B,F), floor(F), "
            "east(X,XE), north(X,XN), east(A,AE), north(A,AN), east(B,BE), north(B,BN), "
            "D = (XE-AE)*(BE-AE) + (XN-AN)*(BN-AN), L = (BE-AE)*(BE-AE) + (BN-AN)*(BN-AN), D > 0, D < L, "
            "C = (XE-AE)*(BN-AN) - (XN-AN)*(BE-AE), 4*|C| <= L.",
            f"flanked_{tag}(X,A,B) :- mid_{tag}(X,A,B), next_to(X,A), next_to(X,B).",
            f"any_{tag} :- flanked_{tag}(_,_,_).",
            f"pool_{tag}(X,A,B) :- flanked_{tag}(X,A,B).",
            f"pool_{tag}(X,A,B) :- mid_{tag}(X,A,B), not any_{tag}.",
            f"pairs_{tag}(X,N) :- {among}(X), N = #count{{A,B : pool_{tag}(X,A,B)}}, N > 0.",
            f"middle_{tag}(X) :- pairs_{tag}(X,N), N = #max{{K,Y : pairs_{tag}(Y,K)}}."]
        return f"middle_{tag}"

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
            if predicate in CHOOSERS:
                return [], [(predicate, args)]
            terms = [self.term(a, names) for a in args]
            for a, (t, _) in zip(args, terms):  # what the rules computing a relation consider
                if isinstance(a, ConstantExpression):
                    self.rules.append(f"ref({t}).")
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
                self.rules.append(f"ref(Y) :- {inner}(Y).")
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


def _loosened(body: str) -> str:
    """A candidates' rule body with each relation that has a loose reading read loosely."""
    for relation in LOOSE:
        body = re.sub(rf"\b{relation}\(", f"{relation}_loose(", body)
    return body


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

