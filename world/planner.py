"""ASP planning over the knowledge base with the clingo Python API, multi-shot and incremental.

Each query grounds the domain's `step(t)` once per new step and asks again (the `query(t)`
external moves the goal to the last step), so a horizon of n grounds n steps, not 1 + 2 + ... + n.

- `state()`: the current state, static laws applied (who else's mail is collected, ...);
- `update(observations)`: a noop step with the observations; rejected when they are inconsistent
  (the robot in two places); accepted ones become the knowledge base's state;
- `plan(goal)`: the shortest plan; `plan(goal, optimal=True)`: the cheapest (action costs in
  world/facts.py, learned durations first), searched up to until `slack` more steps bring nothing cheaper;
- `all_plans(goal, bound)`: every plan costing at most `bound` times the cheapest, without plans
  with redundant actions (all of another plan's actions and more, in any order);
- `progress(action, observations)`: the state after an action was done, by the action's effects
  corrected by what the robot observed (a noop with the observations when the two disagree);
- `shortest_plans(goal)`: every plan of the shortest length (for picking one at random);
- `monitor(rest, goal)`: whether the rest of a plan still reaches the goal from the current state.

Other robots' reservations of shared resources (`reserved`: resource, start, end in seconds from now)
become `reserved/3` facts: a plan that comes into one while one of its windows is open (by the time
the plan's steps before take) waits there until the window ends and pays that wait
(world/asp/domain.lp), so the cheapest plan waits its turn, or goes another way when that is
cheaper; each wait is in the plan's `waits` (step: resource, seconds waited before it).

A stop request (Ctrl-C, world/stop.py) cancels the solve under way: the call then reports it was
stopped (`stopped: true` in its event; a plan not found, an update not accepted, the reason saying so).

Every call is reported to `emit` as a `planner` event. Its wall time (`ms`) is in the event only with
`timings=True`: a trace must be the same on every run and machine.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import clingo

from world import answers
from world.building import Building
from world.diagnostics import nearest
from world.facts import Arrivals, atom, building_facts, name_of, term, unreachable
from world.goals import PlanningError, goal_facts, parse_fluent
from world.knowledge import KnowledgeBase
from world.search import Budget, Search
from world.stop import Stopped, StopRequest

Emit = Callable[[dict[str, Any]], None]
# Solver conflicts per call at most when planning around others' reservations: the waits make the
# cheapest plan hard to prove, and a robot told to wait replans often; past it, the cheapest found
# (flagged best within N steps, not optimal).
RESERVED_CONFLICTS = 20_000


@dataclass
class Plan:
    """A sequence of ASP actions (as text, e.g. `approach(d1)`), or why there is none."""

    actions: list[str]
    cost: float = 0.0  # seconds, by the action costs the planner used
    horizon: int = 0
    optimal: bool = False  # proven the cheapest plan there is (see `within`)
    within: int = 0  # the cheapest of every plan of up to this many steps (searched exhaustively)
    seconds: float = 0.0  # wall time the planner took
    reason: str = ""
    found: bool = True
    states: list[frozenset[str]] = field(default_factory=list)  # the state before each action, and after the last
    step_costs: list[float] = field(default_factory=list)  # seconds, each action's estimated cost
    waits: dict[int, tuple[str, float]] = field(default_factory=dict)  # step -> (resource, seconds) waited for

    def __len__(self) -> int:
        return len(self.actions)


@dataclass
class Update:
    accepted: bool
    reason: str = ""
    state: set[str] = field(default_factory=set)
    by: str = ""  # the action whose effects it applied ("noop": the observations alone)


def _actions(symbols: Iterable[clingo.Symbol]) -> list[str]:
    steps = sorted((s.arguments[1].number, str(s.arguments[0])) for s in symbols if s.name == "occurs")
    return [a for _, a in steps if a != "noop"]


def cheapest_step(facts: Iterable[str]) -> float:
    """Seconds the cheapest action but noop can cost, by the facts' costs (0 when there are none)."""
    costs = []
    for fact in facts:
        if fact.startswith(("move_cost(", "fixed(", "learned_fixed(")):
            symbol = clingo.parse_term(fact)
            if not (symbol.name == "fixed" and str(symbol.arguments[0]) == "noop"):
                costs.append(symbol.arguments[-1].number / 10)
    return min(costs, default=0.0)


def _fluents(symbols: Iterable[clingo.Symbol], at: int) -> set[str]:
    return {str(s.arguments[0]) for s in symbols if s.name == "holds" and s.arguments[1].number == at}


def _plan_of(symbols: Sequence[clingo.Symbol], horizon: int, **fields: Any) -> Plan:
    """A plan and the states it passes through (noop steps at the end left out)."""
    actions = _actions(symbols)
    by_step: dict[int, set[str]] = {}
    for s in symbols:
        if s.name == "holds":
            by_step.setdefault(s.arguments[1].number, set()).add(str(s.arguments[0]))
    states = [frozenset(by_step.get(t, ())) for t in range(len(actions) + 1)]
    costs = {s.arguments[1].number: s.arguments[0].number / 10 for s in symbols if s.name == "step_cost"}
    steps = [costs.get(t, 0.0) for t in range(1, len(actions) + 1)]
    # waits_for(R, End, t): before step t it waits for R until End (from now), having got there when
    # the steps and the waits before it are done
    waits, clock = {}, 0.0
    ends: dict[int, tuple[str, float]] = {}
    for s in sorted((s for s in symbols if s.name == "waits_for"), key=lambda s: (s.arguments[1].number, str(s))):
        ends[s.arguments[2].number - 1] = (name_of(s.arguments[0]), s.arguments[1].number / 10)  # the latest
    for step, cost in enumerate(steps):
        if step in ends and ends[step][1] > clock + 1e-9:
            waits[step] = (ends[step][0], round(ends[step][1] - clock, 2))
            clock = ends[step][1]
        clock += cost
    return Plan(actions, horizon=horizon, states=states, step_costs=steps, waits=waits, **fields)


class Planner:
    def __init__(self, building: Building, knowledge: KnowledgeBase, max_horizon: int = 30,
                 time_limit: float = 10.0, slack: int = 2, emit: Emit | None = None, timings: bool = True,
                 conflicts: int | None = None, out_of_reach: Iterable[tuple[str, str]] = (),
                 arrivals: Arrivals | None = None, stop: StopRequest | None = None,
                 reserved: Iterable[tuple[str, float, float]] = ()):
        """`time_limit`: wall seconds per call (a real robot); `conflicts`, when given, replaces it with a
        deterministic budget of solver conflicts per call (the simulation: same trace on any machine).
        `out_of_reach`: (door, side) whose approach point the robot's navigation cannot drive to.
        `arrivals`: where the robot arrives in the locations whose centre its navigation cannot drive to
        (world/arrival.py), None for those it can reach no cell of (never entered).
        `stop`: the run's stop request; a call under way when it is set is cancelled.
        `reserved`: other robots' reservations (resource, start, end: seconds from now), see above."""
        self.building, self.knowledge = building, knowledge
        self.out_of_reach = sorted(out_of_reach)
        self.arrivals = dict(arrivals or {})
        self.unreachable = sorted(name for name in self.arrivals if unreachable(name, self.arrivals))
        self.max_horizon, self.time_limit, self.slack = max_horizon, time_limit, slack
        self.conflicts = conflicts
        self.emit = emit or (lambda event: None)
        self.timings = timings
        self.stop = stop
        self.reserved = list(reserved)

    def reservation_facts(self) -> list[str]:
        """`resource(R)` and `reserved(R, Start, End)` (deciseconds) for the reservations the planner is given."""
        facts = sorted({atom("resource", term(r)) for r, _, _ in self.reserved})
        return facts + [atom("reserved", term(r), str(max(0, round(s * 10))), str(max(0, round(e * 10))))
                        for r, s, e in self.reserved]

    def budget(self) -> Budget:
        """What one call may spend (none at all once a stop is requested)."""
        conflicts = self.conflicts if not self.reserved or self.conflicts is None else min(self.conflicts,
                                                                                            RESERVED_CONFLICTS)
        budget = Budget.deterministic(conflicts) if conflicts is not None else Budget(self.time_limit)
        budget.stop = self.stop
        return budget

    @property
    def stopped(self) -> bool:
        return self.stop is not None and self.stop.requested

    def _facts(self, *extra: str) -> list[str]:
        return [*building_facts(self.building, self.knowledge.learned, self.arrivals), *self.knowledge.facts(),
                *(atom("out_of_reach", term(door), term(side)) for door, side in self.out_of_reach),
                *(atom("out_of_reach", term(location)) for location in self.unreachable),
                *self.reservation_facts(), *extra]

    def _record(self, call: str, goal: Any, started: float, **details: Any) -> float:
        seconds = time.perf_counter() - started
        timing = {"ms": round(seconds * 1000, 1)} if self.timings else {}
        about = {"goal": goal} if goal is not None else {}
        stopped = {"stopped": True} if self.stopped else {}
        self.emit({"kind": "planner", "call": call, **about, **timing, **details, **stopped})
        return seconds

    # -- the current state -----------------------------------------------------------------

    def state(self) -> set[str]:
        search = Search(self._facts(), self.budget())
        model = search.solve_at(0, "ignore")
        if model is None and search.budget.stopped:
            raise Stopped(self.stop.why)  # type: ignore[union-attr]
        if model is None:
            raise PlanningError("the knowledge base is inconsistent: " + ", ".join(sorted(self.knowledge.state)))
        return _fluents(model[0], 0)

    def update(self, observations: Sequence[str]) -> Update:
        """Take in what the robot observed; keep it only if it is consistent with the domain."""
        started = time.perf_counter()
        update = self._step("noop", observations, started)
        if not update.accepted:
            update.reason = self._refused(observations)
        self._record("update", list(observations), started, accepted=update.accepted)
        return update

    def progress(self, action: str, observations: Sequence[str] = ()) -> Update:
        """The state after `action` was done: its effects, with what the robot observed on top. When the
        two disagree (the door did not open, the robot is elsewhere), the observations win alone."""
        started = time.perf_counter()
        update = self._step(action, observations, started)
        if not update.accepted and not self.stopped:
            update = self._step("noop", observations, started)
        if not update.accepted:
            update.reason = self._refused(observations)
        self._record("progress", None, started, action=action, observations=list(observations),
                     accepted=update.accepted, by=update.by)
        return update

    def _refused(self, observations: Sequence[str]) -> str:
        """Why an update was not taken in: the observations contradict the domain, or a stop came first."""
        if self.stopped:
            return f"the planner was stopped ({self.stop.why})"  # type: ignore[union-attr]
        return "inconsistent observations: " + ", ".join(observations)

    def _step(self, action: str, observations: Sequence[str], started: float) -> Update:
        facts = [f"planned({action},1)"]
        for text in observations:
            positive, fluent = parse_fluent(text)
            facts.append(f"{'obs' if positive else 'obs_not'}({fluent},1)")
        all_facts = self._facts(*facts)
        key = answers.question("step", all_facts, self.conflicts)
        state = self._remembered(key, lambda: self._stepped(all_facts))
        if state is None:
            return Update(False)
        update = Update(True, state=set(state), by=action)
        self.knowledge.state = update.state
        return update

    def _stepped(self, facts: list[str]) -> frozenset[str] | None:
        search = Search(facts, self.budget())
        search.extend(1, observe=True)
        model = search.solve_at(1, "ignore")
        return None if model is None else frozenset(_fluents(model[0], 1))

    def _remembered(self, key: str, work: Callable[[], Any]) -> Any:
        """`work()`, or what it answered for `key` before (world/answers.py): only with a budget of solver
        conflicts, where the answer is a function of the facts alone, and never after a stop request."""
        if self.conflicts is None or self.stopped:
            return work()
        return answers.remembered(key, work, keep=lambda: not self.stopped)

    # -- planning ------------------------------------------------------------------------------

    def unknown_names(self, goal: str | Sequence[str]) -> str:
        """What in a goal names nothing the planner knows (a person, room, door, item ...): '' if all is known."""
        b, kb = self.building, self.knowledge
        known = {*b.locations, *b.doors, *b.people, *b.objects, *b.elevators, *(i for i, _ in kb.item_at), *kb.items,
                 *(["charger"] if b.charger else [])}
        for fact in goal_facts(goal):
            for arg in clingo.parse_term(fact).arguments[0].arguments:
                for name in _names(arg):
                    if name not in known:
                        return f"the goal names '{name}', which is nothing in {b.name}{nearest(name, known)}"
        return ""

    def plan(self, goal: str | Sequence[str], optimal: bool = False) -> Plan:
        started = time.perf_counter()
        if why := self.unknown_names(goal):
            plan = Plan([], reason=why, found=False)
            plan.seconds = self._record("plan", goal, started, optimal=optimal, found=False, reason=why)
            return plan
        facts = self._facts(*goal_facts(goal))
        key = answers.question("plan", facts, optimal, self.max_horizon, self.slack, self.conflicts)
        kept = self._remembered(key, lambda: self._search(goal, facts, optimal))
        plan = replace(kept, actions=list(kept.actions), states=list(kept.states), step_costs=list(kept.step_costs),
                       waits=dict(kept.waits))
        cheapest = {"cheapest": "proven" if plan.optimal else f"within {plan.within} steps"} \
            if optimal and plan.found else {}
        plan.seconds = self._record("plan", goal, started, optimal=optimal, horizon=plan.horizon,
                                    plan=plan.actions, cost=plan.cost, found=plan.found, reason=plan.reason,
                                    **cheapest)
        return plan

    def _search(self, goal: str | Sequence[str], facts: list[str], optimal: bool) -> Plan:
        budget = self.budget()
        search = Search(facts, budget)
        shortest, horizon = None, 0
        for horizon in range(0, self.max_horizon + 1):
            shortest = search.solve_at(horizon, "ignore")
            if shortest is not None or not budget.left():
                break
        if shortest is None:
            why = (self._refused(()) if budget.stopped
                   else f"no plan within {horizon} steps{self._beyond_reach(goal)}" if budget.left()
                   else f"no plan found within the planner's budget ({budget.describe()}, {horizon} steps)")
            plan = Plan([], horizon=horizon, reason=why, found=False)
        elif not optimal:
            plan = _plan_of(shortest[0], horizon)
        else:
            plan = self._cheapest(search, horizon, _plan_of(shortest[0], horizon), facts)
        return plan

    def _beyond_reach(self, goal: str | Sequence[str]) -> str:
        """Why a goal may have no plan: it names a location the robot's navigation can reach no part of."""
        places = [name_of(f.arguments[0].arguments[0]) for f in map(clingo.parse_term, goal_facts(goal))
                  if f.name == "goal" and f.arguments[0].name == "loc"]
        out = [place for place in places if place in self.unreachable]
        return f" ({', '.join(out)}: the robot's navigation can reach no part of it)" if out else ""

    def _cheapest(self, search: Search, shortest: int, fallback: Plan, facts: Sequence[str]) -> Plan:
        """The cheapest plan, from the shortest horizon on, until `slack` horizons bring nothing cheaper
        (a longer plan is cheaper when it avoids a slow action, such as asking for a door to be opened).

        A solve at horizon h that clasp finished is the cheapest of every plan of up to h steps (noops
        pad shorter ones), so the plan is the cheapest `within` the last horizon searched. It is proven
        `optimal` only when no longer plan can be cheaper: every step costs at least the cheapest action,
        so a plan of more than `within` steps costs more than `within` times that; or when `within` is
        the planner's whole horizon. Out of budget: the cheapest found so far, within the horizons done."""
        best: Plan | None = None
        since, searched = 0, shortest - 1
        for horizon in range(shortest, self.max_horizon + 1):
            model = search.solve_at(horizon, "opt")
            finished = search.budget.left()  # else the search was cut short: the model may not be its cheapest
            cost = model[1][0] / 10 if model is not None and model[1] else 0.0  # nothing to minimise at horizon 0
            if model is not None and (best is None or cost < best.cost):
                best = _plan_of(model[0], horizon, cost=cost)
                since = 0
            else:
                since += 1
            if not finished:
                break
            searched = horizon
            if since >= self.slack:
                break
        if best is None:
            return fallback
        best.within = searched
        best.optimal = searched >= self.max_horizon or best.cost <= searched * cheapest_step(facts) + 1e-9
        return best

    def all_plans(self, goal: str | Sequence[str], bound: float = 1.5, limit: int = 2000) -> list[Plan]:
        """Every plan costing at most `bound` x the cheapest, cheapest first, none a padded copy of another."""
        started = time.perf_counter()
        best = self.plan(goal, optimal=True)
        if not best.found:
            return []
        search = Search(self._facts(*goal_facts(goal)), self.budget())
        horizon = min(best.horizon + self.slack, self.max_horizon)
        limit_cost = int(best.cost * 10 * bound + 1e-6)
        models = search.models(horizon, f"enum,{limit_cost}", limit)
        plans: dict[tuple[str, ...], Plan] = {}
        for symbols, _ in models:
            actions = tuple(_actions(symbols))
            cost = sum(s.arguments[0].number for s in symbols if s.name == "step_cost") / 10
            if actions not in plans or cost < plans[actions].cost:
                plans[actions] = _plan_of(symbols, horizon, cost=cost)
        kept = [p for p in plans.values() if not any(_redundant(p.actions, q.actions) for q in plans.values()
                                                     if q is not p)]
        kept.sort(key=lambda p: (p.cost, len(p), p.actions))
        self._record("all_plans", goal, started, bound=bound, horizon=horizon, plans=len(kept),
                     enumerated=len(models))
        return kept

    def shortest_plans(self, goal: str | Sequence[str], limit: int = 1000) -> list[Plan]:
        """Every plan of the shortest length (as found; the cost is not minimised), sorted by actions."""
        started = time.perf_counter()
        first = self.plan(goal)
        if not first.found:
            return []
        search = Search(self._facts(*goal_facts(goal)), self.budget())
        models = search.models(first.horizon, "ignore", limit)
        plans: dict[tuple[str, ...], Plan] = {}
        for symbols, _ in models:
            cost = sum(s.arguments[0].number for s in symbols if s.name == "step_cost") / 10
            plans.setdefault(tuple(_actions(symbols)), _plan_of(symbols, first.horizon, cost=cost))
        shortest = sorted(plans.values(), key=lambda p: p.actions)
        self._record("shortest_plans", goal, started, horizon=first.horizon, plans=len(shortest))
        return shortest

    def monitor(self, rest: Sequence[str], goal: str | Sequence[str]) -> bool:
        """Whether `rest` is still executable from the current state and reaches the goal."""
        started = time.perf_counter()
        facts = self._facts(*goal_facts(goal), *[f"planned({a},{t})" for t, a in enumerate(rest, start=1)])
        valid = self._remembered(answers.question("monitor", facts, len(rest), self.conflicts),
                                 lambda: Search(facts, self.budget()).solve_at(len(rest), "ignore") is not None)
        self._record("monitor", goal, started, plan=list(rest), valid=valid)
        return valid


def _names(symbol: clingo.Symbol) -> list[str]:
    """The building names inside a term: ploc(dan) -> [dan]; numbers are not names."""
    if symbol.type == clingo.SymbolType.String:
        return [symbol.string]
    if symbol.type != clingo.SymbolType.Function:
        return []
    if not symbol.arguments:
        return [symbol.name]
    return [n for a in symbol.arguments for n in _names(a)]


def _redundant(longer: Sequence[str], shorter: Sequence[str]) -> bool:
    """Whether `longer` does all that `shorter` does and more: `shorter`'s actions are some of its
    actions (counted, in any order). Such a plan has redundant actions: it goes through a door and
    back to do later what it could have done on the way."""
    if len(shorter) >= len(longer):
        return False
    return not Counter(shorter) - Counter(longer)
