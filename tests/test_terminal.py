"""The terminal as a real robot's voice and screen (hal/terminal.py through hal/channels.py):
typed lines answer questions in order, on the tick; unanswered questions time out; the end of
input means nobody is there."""

import io
import os

from hal.channels import ChannelScreen, ChannelVoice
from hal.interfaces import Hypothesis, Question
from hal.terminal import Terminal


def test_typed_lines_answer_the_questions_in_order_and_the_rest_time_out():
    now = [0.0]
    events, shown = [], io.StringIO()
    terminal = Terminal(lambda: now[0], "bwibot", events.append, out=shown, lines=io.StringIO("yes\nl1_101\n"))
    terminal.keyboard.reader.join()  # both lines typed before the first tick
    voice, screen = ChannelVoice(terminal), ChannelScreen(terminal)
    voice.say("Hello")
    first = voice.ask(Question("Are you alice?", "identity", "alice"), 10.0)
    second = screen.ask(Question("Which room?", "choice", "", ("l1_101", "l1_102")), 10.0)
    third = voice.ask(Question("Anything else?"), 5.0)
    assert first.pending and second.pending  # answers are taken in on the tick, not on the reading thread
    terminal.step()
    assert first.result == [Hypothesis("yes", 1.0)] and second.result == "l1_101"
    assert third.status == "failed" and third.reason == "nobody at the terminal"  # input ended
    assert "[robot asks] Which room? [l1_101/l1_102]" in shown.getvalue()
    kinds = [(e["kind"], e.get("command") or e.get("says")) for e in events]
    assert kinds[:2] == [("hal", "say"), ("hal", "ask_voice")] and ("person", "l1_101") in kinds


def test_a_question_nobody_types_an_answer_to_fails_at_its_timeout():
    now = [0.0]
    read_end, write_end = os.pipe()  # an input that stays open with nothing typed
    terminal = Terminal(lambda: now[0], "bwibot", lambda e: None, out=io.StringIO(), lines=os.fdopen(read_end))
    request = ChannelVoice(terminal).ask(Question("Hello?"), 3.0)
    now[0] = 2.9
    terminal.step()
    assert request.pending
    now[0] = 3.1
    terminal.step()
    assert request.status == "failed" and request.reason == "nobody answered at the terminal"
    os.close(write_end)
