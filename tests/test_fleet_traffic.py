"""The traffic schedule over the real Mosquitto (a free loopback port), tick by tick on the
coordinator's own clock: robots take turns at a resource by reservation, and a robot that drops off
the broker keeps its reservations until LOST_AFTER seconds have passed, not a tick longer, when the
next robot's turn is brought forward."""

import pytest

from app.fleet import contract as c
from app.fleet.agent import Agent
from app.fleet.board import Board
from app.fleet.broker import start_broker
from app.fleet.coordinator import Coordinator
from app.fleet.link import Link
from app.fleet.passage import Passage
from app.fleet.reservations import LOST_AFTER
from app.fleet.serve import LISTENS, send

pytestmark = pytest.mark.needs("mosquitto")
WAIT = 20.0  # seconds for a message to arrive (a slow machine); a queue wait, never a sleep
TICK = 0.5  # seconds of the coordinator's clock per tick


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def fleet(tmp_path):
    broker = start_broker(tmp_path / "broker", ["r1", "r2"])
    users = broker.credentials()["users"]
    clock = Clock()
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), clock)
    hub = Link(broker.address, "coordinator", users["coordinator"], LISTENS).connect()
    links = {name: Link(broker.address, name, users[name], Agent.listens(name), Agent.will(name)).connect()
             for name in ("r1", "r2")}
    yield clock, coordinator, hub, links, users
    for link in [hub, *links.values()]:
        link.close(linger=1.0)
    coordinator.board.close()
    broker.stop()


def relay(hub: Link, coordinator: Coordinator, count: int = 1) -> list:
    """The coordinator takes the next `count` messages and sends its answers; the messages."""
    taken = []
    for _ in range(count):
        message = hub.take(WAIT)
        assert message is not None, "a message never came"
        taken.append(message)
        send(hub, coordinator.heard(message))
    return taken


def answer(link: Link, passage: Passage) -> dict:
    """The next reservation answer to the robot, taken in."""
    while (message := link.take(WAIT)) is not None:
        if passage.heard(message):
            return message.body
    raise AssertionError("no answer came")


def test_a_robot_that_drops_off_loses_its_reservations_after_the_timeout(fleet):
    clock, coordinator, hub, links, users = fleet
    passages = {name: Passage(name, link.publish, clock) for name, link in links.items()}
    for name, link in links.items():
        link.publish(c.topic("connection", name), c.write("connection", robot=name, state="online"), retain=True)
    relay(hub, coordinator, 2)
    passages["r1"].ask("elev_east", 0.0, 60.0)
    relay(hub, coordinator)
    assert answer(links["r1"], passages["r1"])["answer"] == "granted"
    passages["r2"].ask("elev_east", 5.0, 20.0)
    relay(hub, coordinator)
    told = answer(links["r2"], passages["r2"])
    assert (told["answer"], told["start"], told["holder"]) == ("wait", 60.0, "r1")  # its turn, after r1's
    assert not passages["r2"].may_enter("elev_east")
    links["r1"].client.loop_stop()
    links["r1"].client.socket().close()  # gone without a word: the broker sends its last will
    (offline,) = relay(hub, coordinator)
    assert (offline.kind, offline.robot, offline.body["state"]) == ("connection", "r1", "offline")
    dropped, ticks = clock.t, 0
    while not passages["r2"].may_enter("elev_east"):
        clock.t += TICK
        ticks += 1
        held = [r.robot for r in coordinator.schedule.table.of(resource="elev_east")]
        outs = coordinator.tick()
        if clock.t - dropped < LOST_AFTER:
            assert outs == [] and held == ["r1", "r2"], f"tick {ticks}: r1's reservation went early"
            continue
        send(hub, outs)
        told = answer(links["r2"], passages["r2"])
        assert (told["answer"], told["start"]) == ("go", 0.0)  # brought forward: the lift is free now
    assert ticks == LOST_AFTER / TICK  # not a tick later
    assert [r.robot for r in coordinator.schedule.table.of()] == ["r2"]
    journal = coordinator.board.reservation_history("elev_east")
    assert journal == [("elev_east", "r1", "granted"), ("elev_east", "r2", "wait"), ("elev_east", "r1", "expired"),
                       ("elev_east", "r2", "go")]
    watch = Link(f"{hub.host}:{hub.port}", "watch", users["watch"], [c.topic("reservations")]).connect()
    shown = watch.take(WAIT)  # the retained table, as the view reads it
    watch.close()
    assert [(r["robot"], r["resource"]) for r in shown.body["reservations"]] == [("r2", "elev_east")]


def test_robots_take_turns_and_a_turn_released_early_brings_the_next_forward(fleet):
    clock, coordinator, hub, links, _ = fleet
    passages = {name: Passage(name, link.publish, clock) for name, link in links.items()}
    passages["r1"].ask("lane", 0.0, 30.0)
    relay(hub, coordinator)
    passages["r2"].ask("lane", 0.0, 10.0)
    relay(hub, coordinator)
    assert answer(links["r1"], passages["r1"])["answer"] == "granted"
    assert answer(links["r2"], passages["r2"])["start"] == 30.0
    clock.t = 12.0
    passages["r1"].enter("lane", via="d_lane_west", way_back=0.5)
    relay(hub, coordinator)
    passages["r1"].release("lane")  # passed, 18 s early
    relay(hub, coordinator)
    told = answer(links["r2"], passages["r2"])
    assert told["answer"] == "go" and passages["r2"].may_enter("lane")
    assert [(r.robot, r.start, r.end) for r in coordinator.schedule.table.of()] == [("r2", 12.0, 22.0)]
