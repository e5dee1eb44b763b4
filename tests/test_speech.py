"""Speech for real: Festival speaks, pocketsphinx recognizes with the domain's grammar. Skips, with
the reason, only where the Debian packages (scripts/install-debian.sh) or pocketsphinx are missing."""

from pathlib import Path

import pytest

from dialog.people_db import load_people
from dialog.speech import Recognizer, spoken, synthesize

pytestmark = pytest.mark.needs("speech")
ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def recognizer():
    db = load_people()
    return Recognizer(db.items, db.names, db.rooms)


def test_bring_coffee_to_alice_is_heard_as_said(recognizer):
    (best, *_) = recognizer.recognize(synthesize("bring coffee to alice"))
    assert best.text == "bring coffee to alice" and 0.0 < best.score <= 1.0


def test_every_request_of_the_domain_is_recognized(recognizer):
    db = load_people()
    commands = [f"bring {item} to {person}" for item in db.items for person in db.names]
    heard = [recognizer.recognize(synthesize(c))[0].text for c in commands]
    assert heard == commands


def test_answers_are_recognized_with_scores_that_sum_to_one(recognizer):
    for text in ("yes", "no", "sandwich", spoken("l1_101")):
        hypotheses = recognizer.recognize(synthesize(text))
        assert hypotheses[0].text == text
        assert sum(h.score for h in hypotheses) == pytest.approx(1.0)


def test_a_delivery_with_the_whole_audio_loop(tmp_path):
    from app.cli import main

    trace = tmp_path / "speech.jsonl"
    assert main(["run", str(ROOT / "missions" / "delivery.yaml"), "--speech", "--quiet", "--trace", str(trace)]) == 0
    assert '"heard":"yes","recognized":[["yes",1.0]]' in trace.read_text()


def test_a_speech_run_shows_what_was_said_and_heard(capsys):
    from app.cli import main

    assert main(["run", str(ROOT / "missions" / "delivery.yaml"), "--speech"]) == 0
    out = capsys.readouterr()
    assert "bwibot says: I am taking the coffee to alice." in out.err
    assert 'heard "yes", recognized "yes" (1.00)' in out.err
    assert '-> alice: "yes" (spoken; recognized "yes", 1.00)' in " ".join(out.out.split())
