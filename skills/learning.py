"""The learning executor: carry out a goal while learning which of its good plans is fastest.

Like `execute_plan` (it is one, with another way of choosing actions), but instead of following
one plan it follows the partial policy of every plan within `bound` of the cheapest estimate,
choosing each next action epsilon-greedily on values learned by SARSA(lambda) from the measured
durations (world/sarsa.py). Values are kept per goal in `values` (a folder), written atomically
after every action and read back on the next run, so a robot improves episode after episode.
"""

from __future__ import annotations

from py_trees.common import Status

from skills.planning import ExecutePlan
from skills.ports import PortInformation
from world.diagnostics import LoadError
from world.planner import Plan
from world.sarsa import PartialPolicy, Sarsa, situation, values_file


class LearningExecutor(ExecutePlan, tag="execute_learning"):
    """Execute a goal along the partial policy of near-optimal plans, learning action values (SARSA(lambda))."""

    INPUT_PORTS = {
        "goal": ExecutePlan.INPUT_PORTS["goal"],
        "actions": ExecutePlan.INPUT_PORTS["actions"],
        "max_failures": ExecutePlan.INPUT_PORTS["max_failures"],
        "bound": PortInformation(float, default_value=1.5, description="plans up to this times the cheapest"),
        "values": PortInformation(str, default_value="",
                                  description="folder for the learned values ('': the data folder's values/, "
                                              "'none': kept for this run only)"),
        "epsilon": PortInformation(float, default_value=0.2, description="how often to explore"),
    }
    OUTPUT_PORTS = {
        **ExecutePlan.OUTPUT_PORTS,
        "chosen": PortInformation(list, default_value=[], description="the plan it now thinks fastest"),
    }

    @classmethod
    def check_literals(cls, literals: dict) -> dict[str, str]:
        problems = super().check_literals(literals)
        if literals.get("bound", 1.5) < 1.0:
            problems["bound"] = "bound must be at least 1 (1.5: plans up to half as costly again)"
        if not 0.0 <= literals.get("epsilon", 0.2) <= 1.0:
            problems["epsilon"] = "epsilon is a probability, 0 to 1"
        return problems

    def initialise(self) -> None:
        super().initialise()
        self.policy: PartialPolicy | None = None
        folder = self.get_input("values") or self.context.data / "values"
        self.file = values_file(folder, self.goal()) if folder != "none" else None
        self.sarsa = self._kept_values() if self.file else Sarsa(epsilon=self.get_input("epsilon"))
        self.sarsa.begin_episode()
        self.taken: list[str] = []
        self.seconds = 0.0

    def _kept_values(self) -> Sarsa:
        """The values learned so far; if their file cannot be read, it is put aside (not overwritten:
        nothing is lost) and learning starts again, with an event that names it."""
        assert self.file is not None
        try:
            return Sarsa.load(self.file, epsilon=self.get_input("epsilon"))
        except LoadError as exc:
            aside = self.file.with_name(f"{self.file.name}.unreadable")
            self.file.replace(aside)
            self.emit("learned_data_unreadable", file=str(self.file), kept_as=str(aside),
                      reason="; ".join(d.message for d in exc.diagnostics))
            return Sarsa(epsilon=self.get_input("epsilon"))

    # -- choosing actions: the partial policy instead of one plan ---------------------------------

    def initial_plan(self) -> list[str]:
        return []  # the first action comes from the policy

    def next_plan(self) -> Plan:
        planner = self.context.require_planner(self.TAG)
        here = situation(planner.knowledge.state)
        if self.policy is None or here not in self.policy.choices:
            plans = planner.all_plans(self.goal(), bound=self.get_input("bound"))
            if not plans:
                return Plan([], found=False, reason=f"no plan for {self.goal()}")
            self.policy = PartialPolicy.of(plans)
            self.emit("policy", plans=[p.actions for p in plans], costs=[p.cost for p in plans])
        if here not in self.policy.choices:  # the goal holds already
            return Plan([])
        first = self.sarsa.choose(here, self.policy, self.context.rng)
        return Plan(self.sarsa.greedy_path(here, self.policy, first))

    def learn(self, before: frozenset[str], action: str, seconds: float, succeeded: bool) -> None:
        self.seconds += seconds
        if self.policy is None:
            return
        state, after = situation(before), situation(self.context.require_planner(self.TAG).knowledge.state)
        expected = self.policy.leads_to.get((state, action))
        if not succeeded or expected != after:
            self.rest = []  # off the policy: replan from where the robot is
            return
        self.taken.append(action)
        following = self.sarsa.choose(after, self.policy, self.context.rng)
        error = self.sarsa.update(state, action, seconds, self.policy, after, following)
        self.rest = self.sarsa.greedy_path(after, self.policy, following) if following else []
        self.emit("learn", action=action, seconds=seconds, td_error=round(error, 3), next=following)
        if self.file is not None:
            self.sarsa.save(self.file, self.goal())

    def update(self) -> Status:
        status = super().update()
        if status != Status.RUNNING and self.policy is not None:
            chosen = self.sarsa.greedy_path(self.policy.start(), self.policy)
            self._set_output("chosen", chosen)
            costs = [round(self.sarsa.plan_cost(p), 2) for p in self.policy.plans]
            self.emit("episode", episode=self.sarsa.episodes, taken=list(self.taken), seconds=round(self.seconds, 2),
                      chosen=chosen, plans=[p.actions for p in self.policy.plans], learned_costs=costs,
                      planner_costs=[p.cost for p in self.policy.plans],
                      succeeded=status == Status.SUCCESS)
        return status

