"""The coordinator on a simulated world's clock (app.fleet.rounds): a round is handled once every robot
of the world has sent its clock, in the world's order whatever order the network brought the messages
in, at the world's time; a world started again does not take the coordinator's time back."""

import itertools

from app.fleet import contract as c
from app.fleet.rounds import Rounds

WORLD = ["r1", "r2", "r3"]


def sent(robot, number, at, *kinds):
    """What `robot` sends in a round: a bid per kind named, then its clock (the payloads as on the wire)."""
    messages = [c.read(c.topic("bid", robot), c.write("bid", robot=robot, task=f"{kind}{number}", cost=1.0))
                for kind in kinds]
    return messages + [c.read(c.topic("clock", robot),
                              c.write("clock", robot=robot, round=number, time=at, world=WORLD))]


def submitted(task):
    return c.read(c.topic("submit"), c.write("submit", mission="delivery", task=task))


def test_a_round_is_the_same_however_the_robots_messages_interleave():
    per_robot = {"r2": sent("r2", 0, 0.1, "a", "b"), "r1": sent("r1", 0, 0.1, "c"), "r3": sent("r3", 0, 0.1)}
    rounds_seen = set()
    for order in itertools.permutations(per_robot):
        rounds = Rounds()
        queues = {robot: list(per_robot[robot]) for robot in order}
        done = [rounds.heard(submitted("s1"))]
        while any(queues.values()):  # one message of each robot in turn, in this order of robots
            for robot in order:
                if queues[robot]:
                    done.append(rounds.heard(queues[robot].pop(0)))
        complete = [d for d in done if d is not None]
        assert len(complete) == 1 and done[-1] is complete[0]  # only the last clock completes it
        rounds_seen.add((complete[0].number, complete[0].time,
                         tuple((m.robot, m.body["task"]) for m in complete[0].messages)))
        assert rounds.now() == 0.1
    assert rounds_seen == {(0, 0.1, (("r1", "c0"), ("r2", "a0"), ("r2", "b0"), (None, "s1")))}


def test_the_coordinators_time_goes_on_when_a_world_starts_again():
    rounds = Rounds()
    for number, at in ((0, 0.0), (1, 0.1), (2, 0.2)):
        for robot in WORLD:
            rounds.heard(sent(robot, number, at)[-1])
    assert rounds.now() == 0.2
    for robot in WORLD:  # a new world, back at its time 0
        done = rounds.heard(sent(robot, 0, 0.0)[-1])
    assert done is not None and done.number == 0 and rounds.now() == 0.2
    for robot in WORLD:
        done = rounds.heard(sent(robot, 1, 0.1)[-1])
    assert rounds.now() == 0.2 + 0.1
    assert c.read(c.topic("round"), rounds.answer(done).payload).body == {"v": 1, "round": 1, "time": 0.3}
