"""Crash and resume: a delivery process killed with SIGKILL mid-mission (the `kill` fault), then
`bwi run --resume JOURNAL`, hands each item over exactly once; a journal of another run, a broken
one or a finished one is refused; and learned data killed mid-write is never left half-written."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from app.run.trace import Trace
from world.knowledge import KnowledgeBase

ROOT = Path(__file__).parents[1]
TWO = Path(__file__).parent / "missions" / "two_deliveries.yaml"
HANDED = ("deliver(alice,coffee)", "deliver(bob,book)")


def bwi(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "app", "run", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)


def done(trace: Path) -> list[str]:
    return [e["action"] for _, e in Trace.load(trace).events("action") if e["event"] == "done"]


def offered(trace: Path) -> list[str]:
    """Whom the robot asked to take an item."""
    return [e["text"].split(",")[0] for _, e in Trace.load(trace).events("hal")
            if e.get("command") == "ask_voice" and "Please take it" in e["text"]]


@pytest.mark.parametrize("kill_at, before", [(50.0, ["deliver(alice,coffee)"]),  # between the two hand-overs
                                             (47.5, [])])  # while alice is being asked to take the coffee
def test_killed_mid_mission_then_resumed_each_item_is_handed_over_once(tmp_path, kill_at, before):
    journal, first, second = tmp_path / "journal.json", tmp_path / "first.jsonl", tmp_path / "second.jsonl"
    killed = bwi(str(TWO), "--fault", f"kill@{kill_at}", "--journal", str(journal), "--trace", str(first), "--quiet")
    assert killed.returncode == -signal.SIGKILL
    kept = json.loads(journal.read_text())
    assert [a for a in kept["summary"]["actions"] if a in HANDED] == before and kept["time"] <= kill_at
    assert not kept["outcome"]
    resumed = bwi(str(TWO), "--resume", str(journal), "--trace", str(second), "--summary", "json")
    assert resumed.returncode == 0, resumed.stderr
    summary = json.loads(resumed.stdout)
    assert summary["outcome"] == "succeeded"
    assert [a for a in summary["actions"] if a in HANDED] == list(HANDED)  # the whole mission's, each once
    assert any(note.startswith(f"resumed from a journal written at {kept['time']:.1f} s") for note in summary["notes"])
    # the whole mission's figures, time and distance alike: the parts before (to the entry) and this one
    assert summary["mission_seconds"] == pytest.approx(kept["time"] + summary["part_seconds"], abs=1e-3)
    assert summary["distance_m"] >= kept["summary"]["distance"] > 0
    both = done(first) + done(second)
    assert sorted(a for a in both if a in HANDED) == sorted(HANDED)  # never handed over twice
    assert [a for a in done(second) if a in HANDED] == [a for a in HANDED if a not in before]
    assert offered(second).count("Hello alice") == (0 if before else 1)  # asked again only if it had not taken it
    assert not [e for _, e in Trace.load(second).events("fault") if e["fault"] == "kill"]  # not killed again
    # Where it was when the journal was written is where it starts again.
    (x, y, _, floor), = kept["poses"].values()
    start = Trace.load(second).records[1]["poses"]["bwibot"]
    assert abs(start[0] - x) < 0.05 and abs(start[1] - y) < 0.05 and start[3] == floor
    again = bwi(str(TWO), "--resume", str(journal))
    assert again.returncode == 2 and "already ended (succeeded): nothing to resume" in again.stderr


def took(output: str) -> tuple[float, float]:
    """The simulated seconds and metres driven a text summary says."""
    words = output.split(" took: ")[1].split()
    return float(words[0]), float(words[3])


def test_a_resumed_runs_summary_is_the_whole_missions_time_and_distance(tmp_path):
    journal = tmp_path / "journal.json"
    whole = bwi(str(TWO), "--quiet", "--summary", "json")
    assert whole.returncode == 0, whole.stderr
    seconds, metres = json.loads(whole.stdout)["mission_seconds"], json.loads(whole.stdout)["distance_m"]
    killed = bwi(str(TWO), "--fault", "kill@50", "--journal", str(journal), "--quiet")
    assert killed.returncode == -signal.SIGKILL
    entry = json.loads(journal.read_text())["time"]
    resumed = bwi(str(TWO), "--resume", str(journal))
    assert resumed.returncode == 0, resumed.stderr
    text = " ".join(resumed.stdout.split())  # unwrapped
    total, driven = took(text)
    assert f"of mission time in this part, resumed at {entry:.1f} s" in text
    assert "(the whole mission since it first started; this part " in text
    part = float(text.split("started; this part ")[1].split()[0])
    assert total == pytest.approx(entry + part, abs=0.11) and part < total
    # as long and as far as the mission run in one go, give or take what the robot did again after the entry
    assert abs(total - seconds) < 0.15 * seconds and abs(driven - metres) < 0.15 * metres


def test_a_journal_of_another_run_or_a_broken_one_is_refused(tmp_path):
    journal = tmp_path / "journal.json"
    bwi(str(TWO), "--fault", "kill@9", "--journal", str(journal), "--quiet")  # after its first action
    other = bwi(str(TWO), "--resume", str(journal), "--seed", "4")
    assert other.returncode == 2 and "the journal is of another run: seed 3, not 4" in other.stderr
    journal.write_text('{"format": "bwi-journal/1",\n "mission": ')
    broken = bwi(str(TWO), "--resume", str(journal))
    assert broken.returncode == 2 and f"{journal}:2:" in broken.stderr and "not JSON" in broken.stderr
    assert "Traceback" not in broken.stderr


WRITER = """
import sys
from world.knowledge import KnowledgeBase
kb = KnowledgeBase(set())
for version in range(10**6):
    kb.learned = {f"approach(d{k})": float(version) for k in range(20000)}
    kb.save_costs(sys.argv[1])
    print(version, flush=True)
"""


def test_learned_costs_killed_mid_write_are_the_old_file_or_the_new_one_never_half(tmp_path):
    costs = tmp_path / "costs.json"
    for round_ in range(8):
        writer = subprocess.Popen([sys.executable, "-c", WRITER, str(costs)], cwd=ROOT, stdout=subprocess.PIPE,
                                  text=True)
        for _ in range(2 + round_ % 3):  # some writes done, the next one under way
            assert writer.stdout.readline()
        os.kill(writer.pid, signal.SIGKILL)
        writer.wait(timeout=60)
        writer.stdout.close()
        kb = KnowledgeBase(set())
        kb.load_costs(costs)  # a whole file, or a LoadError (this would raise)
        assert len(kb.learned) == 20000 and len(set(kb.learned.values())) == 1  # all of one version
