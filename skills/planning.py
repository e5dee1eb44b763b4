"""Planning as tree nodes: `plan` and `any_plan` find a plan for a goal; `execute_plan` carries it out.

`execute_plan` dispatches each ASP action to the skill mapped to it: `DEFAULT_ACTIONS`, then the
mission file's `actions:`, then the node's own `actions:` port; `approach: approach_door door` runs
`approach_door` with its `door` port set to the action's first argument. After each action it
takes what the skill observed into the knowledge base (by the action's effects, corrected by the
observations) and checks that the rest of the plan still reaches the goal; when it does not, or an
action failed, it replans. After `max_failures` failures in a row it fails, with the reason in the
trace.

On a fleet robot with a traffic schedule (`context.traffic`), each plan is told to it (it reserves
the shared resources on the way) and an action starts only when the robot's turn at the resources
it needs has come: until then the node waits, RUNNING, the robot standing where it is. Told to wait
for others' turns, it plans again with them (world/planner.py: reserved), and waits or goes another
way, whichever the planner finds cheaper.
"""

from __future__ import annotations

import re
from typing import Any

import clingo
from py_trees.common import Status

from skills.base import Skill, skill_types
from skills.ports import PortInformation
from world.diagnostics import nearest
from world.facts import name_of, term
from world.goals import goal_facts
from world.planner import Plan, PlanningError

# The planner's actions and the skills that do them: "skill port-for-argument-1 port-for-argument-2 ..."
DEFAULT_ACTIONS = {
    "approach": "approach_door door",
    "gothrough": "go_through_door door",
    "opendoor": "open_door door",
    "goto": "go_to_object object",
    "enter": "go_to_location location",
    "collectmail": "collect_mail person",
    "recharge": "recharge",
    "callelevator": "call_elevator elevator direction",
    "changefloor": "change_floor location",
    "askploc": "ask_person_location person about",
    "searchroom": "search_room person location",
    "pickup": "pick_up item",
    "deliver": "hand_over person item",
    "putdown": "put_down item",
}


def split_action(action: str) -> tuple[str, list[str]]:
    """`approach(d1)` -> ("approach", ["d1"]), names as the building spells them."""
    symbol = clingo.parse_term(action)
    return symbol.name, [name_of(a) for a in symbol.arguments]


def check_actions(actions: Any) -> str:
    """What is wrong with an `actions:` map ('' when nothing)."""
    if not isinstance(actions, dict):
        return "actions must map planner actions to 'skill port ...'"
    known = skill_types()
    for name, spec in actions.items():
        words = str(spec).split()
        if not words or words[0] not in known:
            tag = words[0] if words else ""
            return f"action '{name}': unknown skill '{tag}'{nearest(tag, known)}"
        ports = known[words[0]].input_ports()
        for port in words[1:]:
            if port not in ports:
                return f"action '{name}': skill {words[0]} has no input port '{port}' (it has {', '.join(ports)})"
    return ""


class _GoalSkill(Skill):
    """Shared by the nodes with a goal port: the goal, checked at load time when it is a literal."""

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        problems = {}
        if "goal" in literals and "${" not in str(literals["goal"]):  # a tree checked alone: parameters unbound
            try:
                goal_facts(literals["goal"])
            except PlanningError as error:
                problems["goal"] = str(error)
        if "actions" in literals and (why := check_actions(literals["actions"])):
            problems["actions"] = why
        return problems

    def goal(self) -> str:
        return str(self.get_input("goal"))


class MakePlan(_GoalSkill, tag="plan"):
    """Plan for a goal over the knowledge base (cost-optimal by default); FAILURE when there is none."""

    INPUT_PORTS = {
        "goal": PortInformation(str, description="fluents, e.g. served(alice,coffee) or loc(o1) and open(d2)"),
        "optimal": PortInformation(bool, default_value=True, description="cheapest rather than shortest"),
    }
    OUTPUT_PORTS = {
        "plan": PortInformation(list, default_value=[], description="ASP actions, e.g. approach(d1)"),
        "cost": PortInformation(float, default_value=0.0, description="estimated seconds"),
    }

    def find(self) -> Plan:
        return self.context.require_planner(self.TAG).plan(self.goal(), optimal=self.get_input("optimal"))

    def update(self) -> Status:
        plan = self.find()
        if not plan.found:
            self.feedback_message = plan.reason
            return Status.FAILURE
        self._set_output("plan", list(plan.actions))
        self._set_output("cost", float(plan.cost))
        return Status.SUCCESS


class AnyPlan(MakePlan, tag="any_plan"):
    """A plan picked at random among all the shortest plans for a goal."""

    INPUT_PORTS = {"goal": MakePlan.INPUT_PORTS["goal"]}
    OUTPUT_PORTS = MakePlan.OUTPUT_PORTS

    def find(self) -> Plan:
        plans = self.context.require_planner(self.TAG).shortest_plans(self.goal())
        if not plans:
            return Plan([], found=False, reason=f"no plan for {self.goal()}")
        chosen = plans[int(self.context.rng.integers(len(plans)))]
        self.emit("chosen", plan=chosen.actions, among=len(plans))
        return chosen


class ExecutePlan(_GoalSkill, tag="execute_plan"):
    """Carry out a plan action by action, monitoring and replanning, until the goal holds."""

    INPUT_PORTS = {
        "goal": PortInformation(str, description="what the plan is for"),
        "plan": PortInformation(list, default_value=[], description="the plan to start with (empty: plan first)"),
        "actions": PortInformation(dict, default_value={}, description="action: skill port ... (adds to the defaults)"),
        "max_failures": PortInformation(int, default_value=3, description="failures in a row before giving up"),
        "optimal": PortInformation(bool, default_value=True, description="replan for the cheapest plan"),
    }
    OUTPUT_PORTS = {
        "done": PortInformation(list, default_value=[], description="the actions carried out"),
        "replans": PortInformation(int, default_value=0, description="how often it replanned"),
    }

    def initialise(self) -> None:
        self._begin_goal()
        self.replans = 0
        self.done: list[str] = []
        self.action = ""
        self.started = 0.0
        self.actions = {**DEFAULT_ACTIONS, **self.context.actions, **(self.get_input("actions") or {})}
        battery = getattr(self.context.robot, "battery", None)
        if battery is not None and self.context.gauge.last is None:  # what later readings are checked against
            self.context.gauge.read(battery.level(), self.context.clock.now(), battery.charging())

    def _told(self, plan: Plan) -> None:
        """A new plan, its steps counted from 0, told to the traffic schedule (if any)."""
        self.step, self.waiting = 0, False
        if self.context.traffic is not None:
            self.context.traffic.planned(list(plan.actions), list(plan.step_costs), list(plan.states))

    def _begin_goal(self) -> None:
        """Start on a goal: its given plan (if any), no failures yet, and the doors nobody opened or the
        robot could not get through on the last errand worth trying again."""
        self.rest: list[str] = self.initial_plan()
        self.fresh = bool(self.rest)  # a given plan is checked before its first action
        self.step, self.waiting = 0, False
        self.around: list[str] = []  # the resources others had reserved that the last plan went around
        self.planned = self.fresh  # whether a plan for this goal was given or made (else the next is the first)
        self.failures = 0
        self.child: Skill | None = None
        self.context.require_planner(self.TAG).knowledge.forget("unattended", "impassable")

    # -- the loop ------------------------------------------------------------------------------

    def update(self) -> Status:
        for _ in range(8):  # finishing one action and starting the next happen in the same tick
            if self.child is None:
                status = self._start_next()
                if status is not None:
                    return status
            assert self.child is not None
            self.child.tick_once()
            if self.child.status == Status.RUNNING:
                if self.context.traffic is not None:
                    self.context.traffic.during(self.step)
                return Status.RUNNING
            status = self._finish(self.child.status == Status.SUCCESS)
            if status is not None:
                return status
        return Status.RUNNING

    def _start_next(self) -> Status | None:
        planner = self.context.require_planner(self.TAG)
        if self.fresh and self.context.traffic is not None:
            # A given plan has no costs or states to reserve by: the same plan, again, with them (remembered).
            self.fresh = False
            status = self._replan("a fleet robot reserves the resources on its way", first=True)
            if status is not None:
                return status
        if self.fresh or not self.rest:
            # A given plan, or the end of the plan: is the goal (still) reached by what is left?
            self.fresh = False
            if not planner.monitor(self.rest, self.goal()):
                status = self._replan("the plan no longer reaches the goal", first=not self.planned)
                if status is not None:
                    return status
            elif not self.rest:
                self._publish()
                self.emit("reached", goal=self.goal(), actions=len(self.done), replans=self.replans)
                return Status.SUCCESS
        traffic = self.context.traffic
        if traffic is not None and not traffic.may_start(self.step):
            in_way = traffic.reserved()
            names = sorted({resource for resource, _, _ in in_way})
            if names and names != self.around:  # others' turns it did not know of: wait, or another way
                self.around, planner.reserved = names, in_way
                try:
                    status = self._replan(f"{', '.join(names)} reserved by others: waiting, or another way")
                finally:
                    planner.reserved = []  # what the turns are now is the schedule's, asked again
                return status or Status.RUNNING
            if not self.waiting:
                self.waiting = True
                self.emit("action", action=self.rest[0], event="waits its turn")
            return Status.RUNNING
        self.waiting = False
        self.action = self.rest.pop(0)
        child = self.dispatch(self.action)
        if isinstance(child, str):
            return self._give_up(child)
        self.child = child
        self.started = self.context.clock.now()
        seen = self.context.take_observations()  # what was learnt before this action, by other nodes
        if seen:
            planner.update(seen)
        self.emit("action", action=self.action, event="start")
        return None

    def _finish(self, succeeded: bool) -> Status | None:
        planner = self.context.require_planner(self.TAG)
        seconds = round(self.context.clock.now() - self.started, 3)
        observed = self.context.take_observations() + self.battery_reading()
        reason = "" if succeeded else (self.child.feedback_message if self.child else "")
        self.child = None
        if self.context.traffic is not None:
            self.context.traffic.finished(self.step, succeeded)
        self.step += 1
        self.emit("action", action=self.action, event="done" if succeeded else "failed", seconds=seconds,
                  **({"reason": reason} if reason else {}))
        before = frozenset(planner.knowledge.state)
        update = planner.progress(self.action, observed) if succeeded else planner.update(observed)
        took = succeeded and update.by == self.action  # not contradicted by what the robot saw
        self.learn(before, self.action, seconds, took)
        self.context.checkpoint()  # before the next tick: a crash now loses nothing this action did
        if took:
            self.done.append(self.action)
            self.failures = 0
        else:
            self.failures += 1
            reason = reason or update.reason or f"what the robot saw after {self.action} contradicts it: {observed}"
            if self.failures >= self.get_input("max_failures"):
                return self._give_up(f"{self.failures} failures in a row, the last: {reason}")
            return self._replan(f"{self.action} failed: {reason}")
        if self.rest and not planner.monitor(self.rest, self.goal()):
            return self._replan(f"after {self.action} the rest of the plan no longer reaches the goal")
        return None

    def _replan(self, why: str, first: bool = False) -> Status | None:
        """A new plan from the current state (`first`: the first plan, when none was given)."""
        faded = self.context.require_planner(self.TAG).knowledge.fade(self.context.clock.now())
        if faded:
            self.emit("faded", notinside=[list(k) for k in faded])
        plan = self.next_plan()
        self.planned = True
        if first:
            self.emit("planned", plan=plan.actions, found=plan.found)
            if not plan.found:
                return self._give_up(plan.reason)
        else:
            self.replans += 1
            self.emit("replan", reason=why, plan=plan.actions, found=plan.found)
            if not plan.found:
                return self._give_up(f"{why}; and no new plan: {plan.reason}")
        self.rest = list(plan.actions)
        self._told(plan)
        if not self.rest:
            self._publish()
            self.emit("reached", goal=self.goal(), actions=len(self.done), replans=self.replans)
            return Status.SUCCESS
        return None

    def _give_up(self, reason: str) -> Status:
        self.feedback_message = reason
        self._publish()
        self.emit("gave_up", goal=self.goal(), reason=reason)
        return Status.FAILURE

    def _publish(self) -> None:
        self._set_output("done", list(self.done))
        self._set_output("replans", self.replans)

    def battery_reading(self) -> list[str]:
        """The robot's battery level as a fluent, if it has a battery to read."""
        robot = self.context.robot
        battery = getattr(robot, "battery", None) if robot is not None else None
        if battery is None:
            return []
        reading = self.context.gauge.read(battery.level(), self.context.clock.now(), battery.charging())
        if not reading.accepted:  # a glitch: believed, it would make the robot flat or full
            self.emit("battery_reading_refused", reading=round(reading.level, 1),
                      believed=None if reading.kept is None else round(reading.kept, 1))
            return []
        return [f"battery({int(round(reading.level))})"]

    # -- what subclasses change -----------------------------------------------------------------

    def initial_plan(self) -> list[str]:
        return list(self.get_input("plan") or [])

    def next_plan(self) -> Plan:
        """A plan from the current state (the learning executor picks by learned values instead)."""
        return self.context.require_planner(self.TAG).plan(self.goal(), optimal=self.get_input("optimal"))

    def learn(self, before: frozenset[str], action: str, seconds: float, succeeded: bool) -> None:
        """Hook after each action: the state it started in, and how long it took."""

    # -- actions to skills ----------------------------------------------------------------------

    def dispatch(self, action: str) -> Skill | str:
        """The skill for an ASP action, its ports set from the action's arguments (or why there is none)."""
        name, args = split_action(action)
        spec = self.actions.get(name)
        if spec is None:
            return f"no skill does '{name}' ({action}); map it under actions: of execute_plan"
        tag, *ports = str(spec).split()
        if len(ports) != len(args):
            return f"{action} has {len(args)} arguments but actions maps {len(ports)} ports ({spec})"
        cls = skill_types()[tag]
        child = cls(name=f"{self.name}/{action}", context=self.context)
        storage = f"/_plan/{tag}"
        child.wire({p: f"{storage}/{p}" for p in [*cls.input_ports(), *cls.output_ports()]},
                   dict(zip(ports, args)), "/")
        return child

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "child", None) is not None:
            self.child.stop(Status.INVALID)
            self.child = None


class ForEveryone(Skill, tag="for_everyone"):
    """Write a goal about every person in the building: `mailcollected(P)` -> one fluent per person, joined by 'and'."""

    INPUT_PORTS = {"fluent": PortInformation(str, description="a fluent with P for the person, e.g. mailcollected(P)")}
    OUTPUT_PORTS = {"goal": PortInformation(str, default_value="", description="the goal for everyone")}

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        fluent = str(literals.get("fluent", "P"))
        return {} if "P" in fluent else {"fluent": f"'{fluent}' has no P to stand for each person"}

    def update(self) -> Status:
        building = self.context.building
        people = sorted(building.people) if building is not None else []
        if not people:
            self.feedback_message = "there is nobody in this building"
            return Status.FAILURE
        template = self.get_input("fluent")
        goal = " and ".join(re.sub(r"\bP\b", term(p), template) for p in people)
        self._set_output("goal", goal)
        self.emit("goal", goal=goal)
        return Status.SUCCESS
