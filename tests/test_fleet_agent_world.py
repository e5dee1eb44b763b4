"""A fleet robot's world of its own, over the real Mosquitto: each task's mission starts a fresh
world of the building with the robot where the last one left it, and the doors as it left them.

The CI run that found it: a robot that had taken soda to carol in office 201 (its door closed by
default, opened for the robot) started its next delivery half a metre inside that door, closed again
in the fresh world; turning on the spot to face it, its estimate slid 0.24 m sideways (the closed
leaf is not on the map), and the open doorway then looked too narrow to pass: the task failed."""

import pytest

from app.cli.sim import robot_at
from app.fleet.agent import Agent, Job
from app.fleet.broker import start_broker
from app.fleet.link import Link
from world.loader import load_building

pytestmark = pytest.mark.needs("mosquitto")
TICKS = 6000  # a delivery's ticks at most (0.1 s each): far more than one needs


def run(agent: Agent, job: Job) -> tuple:
    """`job` from start to end, tick by tick: its runner's result, and its world's doors at the start."""
    agent._start(job)
    runner = agent.runner
    assert runner is not None
    doors = dict(runner.backend.world.door_open)
    for _ in range(TICKS):
        if agent.runner is None:
            break
        agent._tick()
    assert agent.runner is None, f"{job.task} still running after {TICKS} ticks"
    return runner.result(), doors


def test_the_next_mission_finds_the_doors_as_the_last_left_them(tmp_path):
    building = load_building("default")
    broker = start_broker(tmp_path / "broker", ["r1"])
    link = Link(broker.address, "r1", broker.credentials()["users"]["r1"], Agent.listens("r1"),
                Agent.will("r1")).connect()
    try:
        agent = Agent("r1", link, robot_at("r1", building, 1)[1])
        assert not building.doors["d2_201"].open_by_default
        first, doors = run(agent, Job("t1", "delivery", {"person": "carol", "item": "soda"}))
        assert first.outcome == "succeeded", first.reason
        assert not doors["d2_201"]
        assert agent.pose.floor == "2" and building.location_at(agent.pose.x, agent.pose.y, "2") == "l2_201"
        second, doors = run(agent, Job("t2", "delivery", {"person": "eve", "item": "tea"}))
        assert doors["d2_201"]  # opened for it in the last mission, and not closed since
        assert second.outcome == "succeeded", second.reason
    finally:
        link.close()
        broker.stop()
