"""The coordinator's task board and its auction: a board opened again from its SQLite journal is the
board that was left; a task can never be done twice nor leave a final status; a robot gone puts its
tasks back on the queue; the lowest bid of a robot online wins, the same way every time."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.fleet import contract
from app.fleet.auction import Bid, RoundRobin, greedy, random_pick, winner
from app.fleet.board import MOVES, Board, BoardError


def test_a_board_opened_again_is_the_board_that_was_left(tmp_path):
    journal = tmp_path / "board.sqlite"
    board = Board(journal)
    first = board.submit("delivery", {"person": "alice", "item": "coffee"}, at=0.0)
    second = board.submit("delivery", {"person": "bob"}, at=1.0)
    board.move(first.task, "assigned", at=2.0, robot="r1", reason="bid 41.5")
    board.move(first.task, "running", at=3.0)
    board.move(second.task, "assigned", at=3.5, robot="r2")
    board.close()  # the coordinator stops (or is killed: every change was committed on its own)
    again = Board(journal)
    assert [(t.task, t.status, t.robot) for t in again.tasks()] == [("t1", "running", "r1"), ("t2", "assigned", "r2")]
    assert again.get("t1").params == {"item": "coffee", "person": "alice"}
    assert again.history("t1") == [("queued", None, "submitted"), ("assigned", "r1", "bid 41.5"),
                                   ("running", "r1", "")]
    assert again.submit("patrol", {}, at=4.0).task == "t3"  # numbering goes on
    board_message = contract.write("tasks", tasks=[t.as_dict() for t in again.tasks()])
    assert contract.read("bwi/v1/fleet/tasks", board_message).body["tasks"][2]["mission"] == "patrol"


def test_a_robot_gone_puts_its_tasks_back_and_a_finished_task_stays_finished(tmp_path):
    board = Board(tmp_path / "board.sqlite")
    for person in ("alice", "bob", "carol"):
        board.submit("delivery", {"person": person}, at=0.0)
    board.move("t1", "assigned", 1.0, robot="r1")
    board.move("t1", "running", 2.0)
    board.move("t2", "assigned", 1.0, robot="r1")
    board.move("t3", "assigned", 1.0, robot="r2")
    board.move("t3", "done", 9.0)
    back = board.orphaned("r1", 5.0, "r1 went offline")
    assert [(t.task, t.status, t.robot, t.tried) for t in back] == [("t1", "queued", None, ["r1"]),
                                                                     ("t2", "queued", None, ["r1"])]
    assert board.get("t3").status == "done" and board.get("t3").finished == 9.0  # r2's is untouched
    with pytest.raises(BoardError, match="task 't3' is done: it cannot become running"):
        board.move("t3", "running", 10.0)
    with pytest.raises(BoardError, match="already on the board"):
        board.submit("delivery", {}, at=0.0, task="t1")
    with pytest.raises(BoardError, match="no task 't9'"):
        board.move("t9", "done", 0.0)


@settings(max_examples=60, deadline=None)
@given(moves=st.lists(st.tuples(st.sampled_from(["t1", "t2"]), st.sampled_from(contract.STATUSES),
                                st.sampled_from(["r1", "r2"])), max_size=25))
def test_whatever_is_asked_of_it_the_board_never_finishes_a_task_twice(tmp_path_factory, moves):
    board = Board(tmp_path_factory.mktemp("board") / "board.sqlite")
    board.submit("delivery", {}, at=0.0)
    board.submit("delivery", {}, at=0.0)
    for at, (task, status, robot) in enumerate(moves, 1):
        before = board.get(task).status
        try:
            board.move(task, status, float(at), robot=robot)
        except BoardError:
            assert status not in MOVES[before] and board.get(task).status == before  # refused: nothing changed
    for task in ("t1", "t2"):
        finals = [s for s, _, _ in board.history(task) if s in ("done", "failed")]
        assert len(finals) <= 1 and (not finals or board.get(task).status == finals[0])


def test_the_lowest_bid_of_a_robot_online_wins_ties_by_name():
    bids = [Bid("r3", 40.0), Bid("r1", 55.0), Bid("r2", 40.0), Bid("r4", None, "on another floor, no lift"),
            Bid("r5", 10.0)]
    assert winner(bids, online={"r1", "r2", "r3", "r4"}) == Bid("r2", 40.0)  # r5 is offline; r2 < r3
    assert winner(bids, online={"r4"}) is None  # the only robot online cannot do it
    rng = np.random.default_rng(0)
    picks = {random_pick(bids, {"r1", "r2", "r3", "r4"}, rng).robot for _ in range(50)}
    assert picks == {"r1", "r2", "r3"}  # any able robot online, whatever it bid


def test_the_baselines_take_robots_in_turn_or_the_nearest_idle_one_else_the_one_free_soonest():
    online = {"r1", "r2", "r3"}
    turn = RoundRobin()
    bids = [Bid("r1", 5.0), Bid("r2", None, "cannot"), Bid("r3", 90.0)]
    assert [turn(bids, online).robot for _ in range(3)] == ["r1", "r3", "r1"]  # r2 cannot: skipped
    idle = [Bid("r1", 80.0, ahead=50.0), Bid("r2", 40.0, ahead=0.0), Bid("r3", 35.0, ahead=0.0)]
    assert greedy(idle, online).robot == "r3"  # the idle robot cheapest to the task
    busy = [Bid("r1", 60.0, ahead=50.0), Bid("r2", 45.0, ahead=30.0), Bid("r3", 20.0, ahead=10.0)]
    assert greedy(busy, online).robot == "r3"  # none idle: the one that frees soonest
    assert greedy([Bid("r1", 90.0, ahead=5.0), Bid("r2", 40.0, ahead=20.0)], online).robot == "r1"  # not the auction's
    assert winner([Bid("r1", 90.0, ahead=5.0), Bid("r2", 40.0, ahead=20.0)], online).robot == "r2"
