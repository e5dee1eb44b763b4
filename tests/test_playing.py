"""--interactive in the simulation: the person at this computer plays the people the robot meets.

Every question put to someone near the robot is shown with whom it is put to and who hears it; the
answer is typed as one of them ("NAME: ..." for another, "nobody" for none) and taken word for word,
never through the simulated recognizer; a door the one played agrees to open is opened."""

import io

import pytest

from app.run.progress import StatusLine, asked_whom
from hal.interfaces import Hypothesis, Pose2D, Question
from hal.keyboard import Keyboard
from hal.sim import SimBackend, SimConfig
from hal.sim.people import PeopleConfig
from hal.sim.playing import Played, parse
from world.loader import load_building

CORRIDOR_BY_101 = Pose2D(3.5, 8.0, 0.0, "1")  # in l1_cor, 1 m from alice's door (d1_101 at y = 9)
IN_101 = Pose2D(3.5, 12.0, 0.0, "1")  # in alice's office, beside her


def played(typed: str, start: Pose2D, events: list, **world) -> SimBackend:
    """A simulation whose people the lines of `typed` answer for, as the terminal of --interactive."""
    people = PeopleConfig(error_rate=0.0, misheard=world.pop("misheard", 0.0))
    backend = SimBackend(load_building("default"), [("r", start)], 0, events.append, SimConfig(people=people, **world))
    backend.world.keyboard = Keyboard()
    backend.world.keyboard.read_terminal(io.StringIO(typed))
    return backend


def settle(backend: SimBackend, request, seconds: float = 20.0) -> None:
    for _ in range(int(seconds / 0.1)):
        if not request.pending:
            return
        backend.step(0.1)


def test_the_door_question_comes_to_the_terminal_and_a_yes_opens_the_door(capsys):
    events: list = []
    backend = played("yes\n", CORRIDOR_BY_101, events, doors={"d1_101": False})
    request = backend.robots[0].voice.ask(Question("Could you please open the door to office 101 for me?",
                                                   "open_door", "d1_101"), 20.0)
    settle(backend, request)
    shown = capsys.readouterr().out
    assert "[whoever is near is asked] Could you please open the door to office 101 for me? [yes/no]" in shown
    # alice hears the knock from her office, bob the robot from his, across the corridor; she is nearer the door
    assert 'Near the robot: alice, bob. You answer as alice; "bob: ..." answers as bob' in shown
    assert shown.endswith("\n> ")
    assert request.result == [Hypothesis("yes", 1.0)] and request.feedback["person"] == "alice"
    assert not [e for e in events if e["kind"] == "speech"]  # no simulated recognizer heard it
    for _ in range(100):
        backend.step(0.1)
    assert backend.world.door_open["d1_101"]
    assert {"kind": "world", "door": "d1_101", "open": True, "by": "alice"} in events
    backend.close()


def test_a_typed_answer_is_taken_as_typed_where_the_recognizer_would_mishear_it(capsys):
    events: list = []
    backend = played("red\nYes\n", IN_101, events, misheard=1.0)  # the simulated recognizer mishears every time
    voice = backend.robots[0].voice
    colour = voice.ask(Question("Which colour?", "choice", choices=("red", "green", "blue")), 20.0)
    settle(backend, colour)
    confirm = voice.ask(Question("Is that all?", "confirm", to="alice"), 20.0)
    settle(backend, confirm)
    assert colour.result == [Hypothesis("red", 1.0)] and confirm.result == [Hypothesis("Yes", 1.0)]
    assert "[alice is asked] Is that all? [yes/no]" in capsys.readouterr().out
    backend.close()


def test_the_user_answers_as_whom_they_name_among_those_near_or_as_nobody(capsys):
    events: list = []
    # alice is near; bob (in his office across the corridor) is not: answering as him is refused
    backend = played("bob: l1_110\nALICE: he is in 110\nnobody\n", IN_101, events)
    voice = backend.robots[0].voice
    where = voice.ask(Question("Do you know where bob is?", "where_is", "bob", to="alice"), 20.0)
    settle(backend, where)
    assert where.result == [Hypothesis("he is in 110", 1.0)] and where.feedback["person"] == "alice"
    assert "bob is not near the robot (near: alice); answer again> " in capsys.readouterr().out
    unanswered = voice.ask(Question("Is anyone here?", "free"), 5.0)
    settle(backend, unanswered)
    assert unanswered.status == "failed" and unanswered.reason == "nobody answered"
    backend.close()


def test_a_question_nobody_hears_is_shown_and_not_waited_for(capsys):
    events: list = []
    backend = played("", Pose2D(33.0, 3.0, 0.0, "1"), events)  # in the lounge, nobody there
    request = backend.robots[0].voice.ask(Question("Hello carol, I have your tea.", "favour", to="carol"), 5.0)
    settle(backend, request)
    assert "[nobody near r hears] Hello carol, I have your tea." in capsys.readouterr().out
    assert request.reason == "nobody answered"
    (asked,) = [e for e in events if e.get("command") == "ask_voice"]
    assert asked["to"] == "carol" and asked["near"] == []
    backend.close()


@pytest.mark.parametrize("line, expected", [
    ("yes", Played("alice", "yes")),
    ("  Nobody ", None),
    ("Alice: sure", Played("alice", "sure")),
    ("time: 10 o'clock", Played("alice", "time: 10 o'clock")),  # not a person: the words themselves
    ("carol: yes", "carol is not near the robot (near: alice, bob); answer again> "),
])
def test_a_typed_line_names_who_says_it(line, expected):
    assert parse(line, ["alice", "bob"], "alice", ["alice", "bob", "carol"]) == expected


def test_the_status_line_says_whom_a_question_is_put_to():
    line = StatusLine(None, enabled=False)
    line.event({"kind": "hal", "command": "ask_voice", "text": "Hello carol", "to": "carol", "near": ["carol", "dan"]})
    assert line._asked == "carol (near: carol, dan)"
    line.event({"kind": "person", "person": "carol", "says": "yes"})
    assert line._asked is None
    assert asked_whom({"command": "ask_screen", "near": []}) == "whoever is near (near: nobody)"
    assert asked_whom({"command": "ask_voice"}) == "whoever is near"
