"""The coordinator's decisions, message by message (every message goes through the contract both
ways): a task submitted is called for, the lowest bid wins, reports move the board; a robot gone
offline loses its unfinished task to another robot and nothing is done twice; a coordinator started
again on its journal goes on; a task nobody can take waits and is called for again."""

import pytest

from app.fleet import contract
from app.fleet.board import Board
from app.fleet.coordinator import BID_WINDOW, RECALL, Coordinator


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def heard(coordinator, kind, sender=None, **fields):
    """Give the coordinator a message from `sender` as it would arrive; what it sends, read back."""
    message = contract.read(contract.topic(kind, sender), contract.write(kind, **fields))
    return [(out.topic, contract.read(out.topic, out.payload).body, out.retain) for out in coordinator.heard(message)]


def orders(outs, order):
    return [(topic.split("/")[2], body["task"]) for topic, body, _ in outs if body.get("order") == order]


@pytest.fixture
def fleet(tmp_path):
    clock = Clock()
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), clock)
    for robot in ("r1", "r2", "r3"):
        assert heard(coordinator, "connection", robot, robot=robot, state="online") == []
    return coordinator, clock


def test_a_task_goes_to_the_lowest_bid_and_the_robots_reports_move_the_board(fleet):
    coordinator, clock = fleet
    outs = heard(coordinator, "submit", mission="delivery", params={"person": "alice", "item": "coffee"})
    board = [body for topic, body, retain in outs if topic == "bwi/v1/fleet/tasks" and retain]
    assert board[0]["tasks"][0]["status"] == "queued"
    assert orders(outs, "call") == [("r1", "t1"), ("r2", "t1"), ("r3", "t1")]
    assert heard(coordinator, "bid", "r1", robot="r1", task="t1", cost=30.0) == []
    assert heard(coordinator, "bid", "r3", robot="r3", task="t1", cost=None, reason="no lift") == []
    outs = heard(coordinator, "bid", "r2", robot="r2", task="t1", cost=20.0)  # the last to bid: it closes
    assert orders(outs, "assign") == [("r2", "t1")]
    assert coordinator.board.get("t1").robot == "r2" and coordinator.board.get("t1").status == "assigned"
    assert heard(coordinator, "report", "r1", robot="r1", task="t1", status="done") == []  # not r1's task
    heard(coordinator, "report", "r2", robot="r2", task="t1", status="running")
    clock.t = 50.0
    outs = heard(coordinator, "report", "r2", robot="r2", task="t1", status="done", summary={"ticks": 480})
    assert outs[0][1]["tasks"][0]["status"] == "done" and outs[0][1]["tasks"][0]["finished"] == 50.0
    assert heard(coordinator, "report", "r2", robot="r2", task="t1", status="done") == []  # said again
    assert heard(coordinator, "report", "r2", robot="r2", task="t1", status="failed") == []  # done is final
    assert coordinator.board.get("t1").status == "done"


def test_an_auction_closes_after_its_window_for_those_who_bid(fleet):
    coordinator, clock = fleet
    heard(coordinator, "submit", mission="delivery", params={"person": "bob"})
    heard(coordinator, "bid", "r3", robot="r3", task="t1", cost=12.5)
    clock.t = BID_WINDOW / 2
    assert coordinator.tick() == []  # r1 and r2 may still answer
    clock.t = BID_WINDOW
    assigned = [out for out in coordinator.tick() if b'"assign"' in out.payload]
    assert [out.topic for out in assigned] == ["bwi/v1/r3/task"]
    assert heard(coordinator, "bid", "r1", robot="r1", task="t1", cost=1.0) == []  # too late
    heard(coordinator, "submit", mission="delivery", params={"person": "eve"})
    clock.t += BID_WINDOW * 2
    assert coordinator.tick() == [] and coordinator.board.get("t2").status == "queued"  # no bid yet: it waits
    outs = heard(coordinator, "bid", "r2", robot="r2", task="t2", cost=3.0)  # the first, past the window
    assert orders(outs, "assign") == [("r2", "t2")]


def test_a_robot_gone_offline_loses_its_task_to_another_which_does_it_once(fleet):
    coordinator, clock = fleet
    heard(coordinator, "submit", mission="delivery", params={"person": "carol"})
    for robot, cost in (("r1", 9.0), ("r2", 5.0), ("r3", 7.0)):
        heard(coordinator, "bid", robot, robot=robot, task="t1", cost=cost)
    heard(coordinator, "report", "r2", robot="r2", task="t1", status="running")
    clock.t = 30.0
    outs = heard(coordinator, "connection", "r2", robot="r2", state="offline")  # its last will: killed
    assert orders(outs, "call") == [("r1", "t1"), ("r3", "t1")]
    assert coordinator.board.get("t1").status == "queued" and coordinator.board.get("t1").tried == ["r2"]
    heard(coordinator, "bid", "r1", robot="r1", task="t1", cost=9.0)
    assert orders(heard(coordinator, "bid", "r3", robot="r3", task="t1", cost=7.0), "assign") == [("r3", "t1")]
    assert heard(coordinator, "report", "r2", robot="r2", task="t1", status="done") == []  # r2 back too late
    heard(coordinator, "report", "r3", robot="r3", task="t1", status="done")
    history = coordinator.board.history("t1")
    assert [s for s, _, _ in history].count("done") == 1 and history[-1][:2] == ("done", "r3")
    assert ("queued", None, "r2 went offline") in history


def test_a_coordinator_started_again_goes_on_from_its_journal(fleet, tmp_path):
    coordinator, clock = fleet
    heard(coordinator, "submit", mission="delivery", params={"person": "alice"})
    heard(coordinator, "submit", mission="delivery", params={"person": "bob"})
    for robot in ("r1", "r2", "r3"):
        heard(coordinator, "bid", robot, robot=robot, task="t1", cost={"r1": 3.0, "r2": 4.0, "r3": 5.0}[robot])
    coordinator.board.close()  # killed: t1 assigned to r1, t2 called for and not yet decided
    again = Coordinator(Board(tmp_path / "board.sqlite"), clock)
    assert [(t.task, t.status, t.robot) for t in again.board.tasks()] == [("t1", "assigned", "r1"),
                                                                          ("t2", "queued", None)]
    state = {"time": 1.0, "pose": {"x": 0.0, "y": 0.0, "theta": 0.0, "floor": "1"}, "busy": True, "task": "t1"}
    outs = heard(again, "state", "r1", robot="r1", node="deliver/sequence/execute_plan", **state)
    assert orders(outs, "call") == [("r1", "t2")]  # the robots' retained states tell it who is there
    heard(again, "report", "r1", robot="r1", task="t1", status="running")  # running tasks go on
    assert again.board.get("t1").status == "running"


def test_a_task_nobody_can_take_waits_and_is_called_for_again(fleet):
    coordinator, clock = fleet
    heard(coordinator, "submit", mission="delivery", params={"person": "dan"})
    for robot in ("r1", "r2"):
        heard(coordinator, "bid", robot, robot=robot, task="t1", cost=None, reason="battery low")
    outs = heard(coordinator, "bid", "r3", robot="r3", task="t1", cost=None, reason="no mission 'x' in r3's catalogue")
    assert coordinator.board.get("t1").status == "queued"
    why = "r1: battery low; r2: battery low; r3: no mission 'x' in r3's catalogue"  # on the board, for all to see
    assert [body["tasks"][0]["reason"] for topic, body, _ in outs if topic.endswith("fleet/tasks")] == [why]
    assert coordinator.board.history("t1")[-1] == ("queued", None, why)
    clock.t = RECALL - 0.1
    assert orders([(o.topic, contract.read(o.topic, o.payload).body, o.retain) for o in coordinator.tick()],
                  "call") == []
    clock.t = RECALL
    called = [(o.topic, contract.read(o.topic, o.payload).body, o.retain) for o in coordinator.tick()]
    assert orders(called, "call") == [("r1", "t1"), ("r2", "t1"), ("r3", "t1")]
    for robot in ("r1", "r2"):
        heard(coordinator, "bid", robot, robot=robot, task="t1", cost=None, reason="battery low")
    outs = heard(coordinator, "bid", "r3", robot="r3", task="t1", cost=None, reason="no mission 'x' in r3's catalogue")
    assert not [body for topic, body, _ in outs if topic.endswith("fleet/tasks")]  # the same reason: no news


def test_tasks_nobody_can_take_never_keep_a_new_one_waiting(fleet):
    coordinator, clock = fleet
    for number in range(1, 4):  # a flood of tasks nobody can take, each called for once
        heard(coordinator, "submit", mission="nosuch", task=f"x{number}")
        for robot in ("r1", "r2", "r3"):
            heard(coordinator, "bid", robot, robot=robot, task=f"x{number}", cost=None, reason="no mission")
    clock.t = RECALL  # all three are due to be called for again, and then a new task comes
    outs = [(o.topic, contract.read(o.topic, o.payload).body, o.retain) for o in coordinator.tick()]
    assert orders(outs, "call") == [("r1", "x1"), ("r2", "x1"), ("r3", "x1")]  # the longest unasked
    outs = heard(coordinator, "submit", mission="delivery", task="new")  # waits for x1's auction
    for robot in ("r1", "r2", "r3"):
        outs = heard(coordinator, "bid", robot, robot=robot, task="x1", cost=None, reason="no mission")
    assert orders(outs, "call") == [("r1", "new"), ("r2", "new"), ("r3", "new")]  # before x2 and x3


def test_a_flood_of_tasks_never_makes_a_board_the_contract_refuses(fleet):
    coordinator, clock = fleet
    wide = {f"p{i}": "x" * 250 for i in range(12)}  # nearly as wide as the contract lets a task be
    for i in range(40):
        heard(coordinator, "submit", mission="delivery", task=f"w{i}", params=wide)
    coordinator.board.move("w0", "failed", clock.t, reason="given up")
    out = coordinator.board_message()
    shown = [t["task"] for t in contract.read(out.topic, out.payload).body["tasks"]]
    assert len(out.payload) <= contract.MAX_PAYLOAD and 10 < len(shown) < 40
    assert shown == sorted(shown, key=lambda t: int(t[1:])) and "w0" not in shown  # the open ones first


def test_a_journal_of_tasks_that_named_files_is_taken_without_sending_a_file_on(tmp_path):
    board = Board(tmp_path / "board.sqlite")
    board.submit("/home/me/missions/x.yaml", {}, 0.0, "old")  # as the fleet took them before issue 40
    board.submit("delivery", {"person": "bob"}, 0.0, "new")
    coordinator = Coordinator(board, Clock())
    assert board.get("old").status == "failed" and "names a file" in board.get("old").reason
    out = coordinator.board_message()
    assert [t["task"] for t in contract.read(out.topic, out.payload).body["tasks"]] == ["new"]
