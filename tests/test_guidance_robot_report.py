"""The robot's side of guiding a visitor (issue 45), over the real Mosquitto: a fleet robot (a real
Agent running the shipped `guide` mission in its own simulated world) stands at the decision point
the coordinator sent it to, shows the way, and watches the person who comes near walk off the
wrong way, into a room by the robot (skills/guiding.py); the agent says so on `bwi/v1/r1/visitor`, and the coordinator
re-plans from where they went: r1's task is aborted and it is sent to show the way again, from the
side the visitor comes back by. Nobody feeds the sighting by hand."""

import pytest

from app.fleet import contract as c
from app.fleet.agent import Agent
from app.fleet.board import Board
from app.fleet.broker import start_broker
from app.fleet.coordinator import Coordinator
from app.fleet.link import Link
from app.fleet.serve import LISTENS, send
from hal.interfaces import Pose2D
from world.loader import load_building

pytestmark = pytest.mark.needs("mosquitto")
TICKS = 20_000  # the robot's ticks at most (0.1 s each): far more than it needs
WRONG = "l1_101"  # the room by the robot's point the visitor walks into
IDLE_LOOKS = 400  # looks for an order (0.05 s each) before the test gives up


class Clock:
    def __init__(self, agent: Agent):
        self.agent = agent

    def __call__(self) -> float:
        return self.agent.time()  # the coordinator on the robot's clock: the test does not hang on the wall


def relay(hub: Link, coordinator: Coordinator) -> None:
    """The coordinator takes what has come and sends its answers."""
    while (message := hub.take(0)) is not None:
        send(hub, coordinator.heard(message))


def node_status(agent: Agent, name: str) -> str | None:
    runner = agent.runner
    if runner is None:
        return None
    return next((n.status.name for path, n in runner.built.nodes if path.endswith(name)), None)


def test_a_guide_robots_sighting_of_a_wrong_turn_reaches_the_coordinator_and_is_re_planned(tmp_path):
    building = load_building("default")
    broker = start_broker(tmp_path / "broker", ["r1"])
    users = broker.credentials()["users"]
    hub = Link(broker.address, "coordinator", users["coordinator"], LISTENS).connect()
    link = Link(broker.address, "r1", users["r1"], Agent.listens("r1"), Agent.will("r1")).connect()
    x, y = building.locations["l1_110"].centre
    agent = Agent("r1", link, Pose2D(x, y, 0.0, "1"))
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), Clock(agent), building=building)
    submitter = Link(broker.address, "submit", users["submit"]).connect()
    try:
        agent.come_online()
        while "r1" not in coordinator.states:  # its connection and its state, over the broker
            message = hub.take(20.0)
            assert message is not None, "r1 never said where it is"
            send(hub, coordinator.heard(message))
        submitter.publish(c.topic("submit"), c.write("submit", mission="guide", task="ask1",
                                                     params={"to": "l1_lab", "visitor": "ann", "from": "l1_110",
                                                             "escort": False}))
        walked, idle = False, 0
        for _ in range(TICKS):
            relay(hub, coordinator)
            idle += agent.runner is None
            assert idle < IDLE_LOOKS, f"r1 was given no task: {[(t.task, t.status) for t in coordinator.board.tasks()]}"
            agent.step(wait=0.05 if agent.runner is None else None)
            history = coordinator.board.guidance_history("ann")
            if "re-planned" in [what for what, _ in history] and agent.job is not None and agent.job.task != "ask1.1":
                break
            if not walked and node_status(agent, "watch_visitor") == "RUNNING":
                # the way said, the person in the corridor (dan) comes up to the robot and walks off into l1_101
                dan, door = agent.runner.backend.world.people["dan"], building.door_between("l1_cor", WRONG)
                here = agent.runner.robots[0].navigator.pose()
                dan.walk_to(here.x + 1.5, here.y)
                dan.waypoints += [(door.approach["l1_cor"].x, door.approach["l1_cor"].y),
                                  (door.approach[WRONG].x, door.approach[WRONG].y),
                                  building.locations[WRONG].centre]  # through the door, as people walk
                walked = True
        else:
            pytest.fail(f"no re-plan: {coordinator.board.guidance_history('ann')}")
        assert walked and hub.received[c.topic("visitor", "r1")] == 1  # over the broker, said once
        history = coordinator.board.guidance_history("ann")
        assert history[:4] == [("planned", history[0][1]), ("stands", "r1: ask1.1"),
                               ("wrong_turn", f"r1 at l1_cor, into {WRONG}"), ("re-planned", history[3][1])]
        first, again = coordinator.board.get("ask1.1"), coordinator.board.get(agent.job.task)
        assert (first.status, first.reason) == ("failed", "ann's way changed")
        assert first.params["toward"] != WRONG and first.params["destination"] == "l1_lab"
        assert again.robot == "r1" and again.params["point"] == "l1_cor"
        assert again.params["direction"] != first.params["direction"]  # from the side they come back by
        assert coordinator.guiding.visits["ann"].at == WRONG
    finally:
        for each in (hub, link, submitter):
            each.close(linger=1.0)
        if agent.runner is not None:
            agent.runner.backend.close()
        coordinator.board.close()
        broker.stop()
