"""`identify_request`: find out what the person in front of the robot wants, <item, room, person>,
with as few questions as CORPP can (dialog/): the logical reasoner says who may ask, the P-log
prior what people usually want at this time of day, the POMDP policy which question to ask next
and when it is sure enough. The request goes to the blackboard as a goal for `execute_plan`,
and where the person is to be found goes to the knowledge base.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from py_trees.common import Status

from dialog.corpp import Dialog, belief_of, question_text
from dialog.logic import authorized
from dialog.people_db import DEFAULT, load_people
from dialog.pomdp import Model, cached_solve
from dialog.prior import prior
from hal.interfaces import Question
from hal.request import DONE, Request
from skills.asking import ANSWER_TIMEOUT, answer_text
from skills.base import Skill
from skills.ports import PortInformation
from world.facts import atom, term
from world.spoken import spoken_name


class IdentifyRequest(Skill, tag="identify_request"):
    """Ask by the CORPP policy until the request <item, room, person> is known; SUCCESS with it as a goal."""

    INPUT_PORTS = {
        "time": PortInformation(str, default_value="morning", description="the time of day, for the prior"),
        "penalty": PortInformation(float, default_value=60.0, description="the cost of a wrong delivery"),
        "people": PortInformation(str, default_value="", description="the people database (default: shipped)"),
        "policies": PortInformation(str, default_value="",
                                    description="where solved policies are kept ('': the data folder's policies/)"),
        "timeout": PortInformation(float, default_value=ANSWER_TIMEOUT, description="seconds per answer"),
    }
    OUTPUT_PORTS = {
        "item": PortInformation(str, default_value="", description="what to bring"),
        "room": PortInformation(str, default_value="", description="where"),
        "person": PortInformation(str, default_value="", description="to whom"),
        "goal": PortInformation(str, default_value="", description="served(person,item), for execute_plan"),
        "questions": PortInformation(int, default_value=0, description="how many questions it asked"),
    }

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        return {"penalty": "penalty must not be negative"} if literals.get("penalty", 0.0) < 0 else {}

    def initialise(self) -> None:
        building = self.context.building
        db = load_people(Path(self.get_input("people") or DEFAULT),
                         rooms=set(building.locations) if building is not None else None)
        time = self.get_input("time")
        if time not in db.times:
            raise ValueError(f"{db.source}: no time of day '{time}' (times are {', '.join(db.times)})")
        model = Model((db.items, db.rooms, db.names), penalty=self.get_input("penalty"))
        start = belief_of(model, prior(db, time, authorized(db)))
        folder = self.get_input("policies") or self.context.data / "policies"

        def solving(done: int, total: int) -> None:
            self.context.progress("solving the dialog policy (CORPP, once per model; kept for next time)", done, total)

        policy = cached_solve(model, [start, belief_of(model, None)], folder, progress=solving, stop=self.context.stop)
        self.dialog = Dialog(policy, start)
        self.asked: list[tuple[str, str]] = []
        self.pending: Request | None = None
        self.emit("corpp", time=time, policy_vectors=len(policy.alphas))

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        if self.pending is not None:
            if self.pending.pending:
                return Status.RUNNING
            attribute, value = self.asked[-1]
            result = self.pending.result if self.pending.status == DONE else None
            self.pending = None
            # A Voice gives n-best hypotheses with scores: the POMDP weighs them all (a Screen, one text).
            heard = [(h.text.strip().lower(), h.score) for h in result] if isinstance(result, list) else \
                [(answer_text(result).strip().lower(), 1.0)] if result else []
            self.emit("heard", attribute=attribute, value=value, answer=heard[0][0] if heard else "",
                      hypotheses=[[t, round(s, 3)] for t, s in heard])
            self.dialog.hear_hypotheses(attribute, value, heard)
        step = self.dialog.next(len(self.asked))
        if len(step) == 3:
            item, room, person = step  # type: ignore[misc]
            for port, v in (("item", item), ("room", room), ("person", person)):
                self._set_output(port, v)
            self._set_output("goal", atom("served", term(person), term(item)))
            self._set_output("questions", len(self.asked))
            self.context.observe(atom("inside", term(person), term(room)))
            self.emit("identified", item=item, room=room, person=person, questions=len(self.asked))
            return Status.SUCCESS
        attribute, value = step  # type: ignore[misc]
        choices = self.dialog.model.values[("item", "room", "person").index(attribute)]
        question = (Question(question_text(attribute, ""), kind="request", about=attribute, choices=tuple(choices))
                    if not value else Question(question_text(attribute, spoken_name(self.context.building, value)),
                                               kind="confirm",
                                               about=f"{attribute}={value}"))
        self.asked.append((attribute, value))
        self.pending = robot.voice.ask(question, self.get_input("timeout"))
        return Status.RUNNING
