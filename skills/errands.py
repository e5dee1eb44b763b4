"""Skills that ask a person for something, and recharging: open a door, collect mail, recharge.

A question goes out through the robot's Voice and is RUNNING until it is answered or times out.
What comes of it goes to `context.observe`: the door open, the mail collected, the person not
where the knowledge base said.
"""

from __future__ import annotations

from py_trees.common import Status

from hal.interfaces import Question
from skills.asking import ANSWER_TIMEOUT, Asking, not_here
from skills.base import Skill
from skills.ports import PortInformation
from world.facts import atom, term
from world.spoken import spoken_name

JAMMED = "jammed"  # the answer of someone who tried the door and it would not give


class OpenDoor(Asking, tag="open_door"):
    """Ask a person nearby to open a door, then wait until the robot sees it open."""

    INPUT_PORTS = {
        "door": PortInformation(str, description="the door's name"),
        "timeout": PortInformation(float, default_value=ANSWER_TIMEOUT, description="seconds to wait for it"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def initialise(self) -> None:
        super().initialise()
        self._agreed_at: float | None = None

    def question(self) -> Question:
        door = self.get_input("door")
        return Question(f"Could you please open {spoken_name(self.context.building, door)} for me?", kind="open_door",
                        about=door)

    def update(self) -> Status:
        if self._agreed_at is None:
            return super().update()
        door = self.get_input("door")
        if self.context.require_robot(self.TAG).doors.state(door) == "open":
            self.context.observe(atom("open", term(door)))
            return Status.SUCCESS
        if self.context.clock.now() - self._agreed_at > self.get_input("timeout"):
            return self.unanswered(f"{door} was not opened")
        return Status.RUNNING

    def answered(self, text: str) -> Status:
        door = self.get_input("door")
        if text.lower() == JAMMED:  # it will not open for anyone: the planner must find another way
            self.context.observe(atom("jammed", term(door)))
            self.emit("door_jammed", door=door)
            return self.unanswered(f"{door} is jammed")
        if text.lower() != "yes":
            return self.unanswered(f"nobody could open {door}")
        self._agreed_at = self.context.clock.now()
        return Status.RUNNING

    def unanswered(self, reason: str) -> Status:
        if reason == "nobody answered":  # nobody near it to open it: for this errand, the planner goes another way
            self.context.observe(atom("unattended", term(self.get_input("door"))))
        return super().unanswered(reason)


class CollectMail(Asking, tag="collect_mail"):
    """Ask a person for their mail. Nobody answering means they are not here."""

    INPUT_PORTS = {
        "person": PortInformation(str, description="whose mail"),
        "timeout": PortInformation(float, default_value=ANSWER_TIMEOUT, description="seconds to wait for an answer"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def question(self) -> Question:
        person = self.get_input("person")
        return Question(f"Hello {person}, do you have mail for me to take?", kind="favour", about="mail", to=person)

    def answered(self, text: str) -> Status:
        person = self.get_input("person")
        if text.lower() != "yes":
            return self.unanswered(f"{person} gave no mail")
        self.context.observe(atom("mailcollected", term(person)))
        return Status.SUCCESS

    def unanswered(self, reason: str) -> Status:
        if reason == "nobody answered":
            not_here(self, self.get_input("person"))
        return super().unanswered(reason)


DOCKING = 3.0  # seconds to settle on the charger before it must be charging


class Recharge(Skill, tag="recharge"):
    """Stand at the charger until the battery is full (`full` percent), or `seconds` pass."""

    INPUT_PORTS = {
        "seconds": PortInformation(float, default_value=600.0, description="the longest it charges"),
        "full": PortInformation(float, default_value=100.0, description="percent that counts as full"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def initialise(self) -> None:
        robot = self.context.require_robot(self.TAG)
        robot.base.stop()
        now = self.context.clock.now()
        self._until = now + self.get_input("seconds")
        self._docked_by = now + DOCKING  # the robot comes to a stop on the charger first
        self.emit("charging", level=round(robot.battery.level(), 1))

    def update(self) -> Status:
        battery = self.context.require_robot(self.TAG).battery
        if battery.level() >= self.get_input("full"):
            self.emit("charged", level=round(battery.level(), 1))
            return Status.SUCCESS
        if self.context.clock.now() >= self._until - 1e-9:
            self.feedback_message = f"the battery is at {battery.level():.0f}% after {self.get_input('seconds'):g} s"
            return Status.FAILURE
        if not battery.charging() and self.context.clock.now() >= self._docked_by:
            self.feedback_message = "not charging: the robot is not at the charger"
            return Status.FAILURE
        return Status.RUNNING
