"""The dialog study's real commands (Thomason et al., ICRA 2019), first command only, understood on the
study's building: walk room, bring recipient and item, move item, source and goal, each beside the
keyword matcher (bench/keywords.py), before and after the learner trains on the training folds'
dialogs (each command and answer paired with the goal the worker confirmed), and on the test dialogs
that reached their goal. bench/language.py runs it when given --corpus.

The system's answer for a command is what the dialog agent believes after hearing it
(`understand`): its best value for each slot, whether or not it asks a question. A best value that
ties with others (the lab, of four) counts as a pick among them: 1/4 if the truth is one of them.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from bench.keywords import KeywordMatcher
from dialog.language.agent import Said
from dialog.language.corpus import Dialog, Task, read_corpus, study_folder
from dialog.language.goal import Goal
from dialog.language.learning import Learner, Pair, pairs_of
from dialog.language.looks import Looks, study_looks
from dialog.language.understanding import understand as understood_as
from world.building import Building
from world.datasets import locate

FIGURES = {  # figure -> (the task's action, the task's slot)
    "walk_room": ("walk", "location"), "bring_recipient": ("bring", "person"), "bring_item": ("bring", "item"),
    "move_item": ("move", "item"), "move_source": ("move", "source"), "move_goal": ("move", "location")}
# The agent's belief slots that hold each part of a task, first found first (a move's goal: "goal" once the
# agent has the move task, else "location").
BELIEF = {("walk", "location"): ("location",), ("bring", "person"): ("person",), ("bring", "item"): ("item",),
          ("move", "item"): ("item",), ("move", "source"): ("source",), ("move", "location"): ("goal",)}
ANSWERS = ("command", "location", "item", "recipient", "source")  # the turns a learner can pair with a goal


def understand(learner: Learner, text: str, looks: Looks | None) -> tuple[dict[str, dict], float]:
    """What the system takes `text` (a first command) to say: its belief, as `bwi understand --json -`
    gives it (dialog.language.understanding), and the milliseconds it took."""
    start = time.perf_counter()
    understood = understood_as(learner, text, looks)
    return understood.belief, (time.perf_counter() - start) * 1000


def credit(belief: dict[str, dict], action: str, slot: str, said: str | None, truth: str | None) -> float:
    """How right the system's answer `said` (`answer`) is on a task's slot: 1 or 0, and 1/k when its best
    value ties with others for k in all (then it is as good as a pick among them, whichever it names first)."""
    tied = next((belief[name].get("tied") for name in BELIEF[(action, slot)] if belief[name]["value"] is not None),
                None)
    if tied and said in tied:
        return (truth in tied) / len(tied)
    return float(said == truth)


def answer(best: dict[str, str | None], action: str, slot: str, building: Building) -> str | None:
    """The system's value for a task's slot. A delivery to someone's office is to that person, as the
    study's own grammar reads it (`'s office` -> possesses) and as the keyword matcher reads it; and
    where a move takes the item, when the system heard a delivery ("take the can to walter": a move
    task worded as bringing it), is where the delivery takes it: its room, else the person's office.
    Where a walk goes, when the system heard no place but a person (to bring something to, or to
    look for), is where the robot would go: their office. (The keyword matcher is told the task's
    action; the system is not, so its belief is read for what the task asks.)"""
    for name in BELIEF[(action, slot)]:
        if best.get(name) is not None:
            return best[name]
    if (action, slot) == ("walk", "location") and best.get("person") in building.people:
        return building.people[best["person"]].office
    if (action, slot) == ("bring", "person") and best.get("location") is not None:
        owners = building.owners_of(best["location"])
        return owners[0] if len(owners) == 1 else None
    if (action, slot) == ("move", "location") and best.get("action") in ("bring", "move"):
        if best.get("location") is not None:
            return best["location"]
        if best.get("person") in building.people:
            return building.people[best["person"]].office
    return None


def goal_of(task: Task) -> Goal:
    """A task as the planner's goal."""
    if task.action == "move":
        return Goal("move", location=task.location, item=task.item, source=task.source)
    return Goal(task.action, location=task.location, item=task.item, person=task.person)


def conversation(dialog: Dialog) -> list[Said]:
    """The worker's typed commands and answers, with what each was asked for."""
    return [Said(t.text, t.asked) for t in dialog.answers() if t.asked in ANSWERS and t.text.strip()]


def train(learner: Learner, dialogs: list[Dialog], pair_with: str, limit: int | None) -> dict:
    """Learn from each training dialog paired with the goal the worker confirmed (`confirmed`), only
    those where that was their task (`reached`), or with the task they were given (`task`); what was
    learned. (The workers confirmed a goal other than their task in most of the dialogs that ended
    in one.)"""
    added: Counter = Counter()
    used, skipped = 0, Counter()
    pairs: list[Pair] = []
    for dialog in dialogs:
        task = dialog.task if pair_with == "task" else dialog.done
        if task is None:
            skipped["nothing confirmed"] += 1
            continue
        if pair_with == "reached" and not dialog.reached_goal:
            skipped["confirmed another goal than the task"] += 1
            continue
        goal = goal_of(task)
        if goal is None:
            skipped["a move (the goal has no source yet)"] += 1
            continue
        said = conversation(dialog)
        if not said:
            skipped["no typed command"] += 1
            continue
        if limit is not None and used >= limit:
            skipped["over --train-limit"] += 1
            continue
        pairs += pairs_of(said, goal)
        used += 1
    for entry in learner.train(pairs):  # one retraining over all of them, as learn() would after each
        added[f"{entry.category}: {_kind(learner, entry.meaning)}"] += 1
    return {"dialogs": used, "pairs": len(pairs), "skipped": dict(skipped), "entries": dict(sorted(added.items())),
            "weights": len(learner.learned.weights)}


def _kind(learner: Learner, meaning: str) -> str:
    """What an entry means: a person, place, item (its constant's kind) or a verb's action."""
    kind = learner.grounder.symbols.kind.get(meaning.strip())
    if kind:
        return kind
    for action in ("walk", "bring", "move", "search"):
        if action + "(" in meaning:
            return action
    return "other"


def score(learner: Learner, matcher: KeywordMatcher, dialogs: list[Dialog], times: list[float] | None,
          wrong: dict[str, list] | None = None, looks: Looks | None = None) -> dict:
    """Per figure: the system's (a tie shared: `credit`) and the keyword matcher's share right, and how
    many commands (and into `wrong`, per figure, the commands the system got wrong: text, truth, its
    answer, the keyword's)."""
    right: Counter = Counter()
    keyword: Counter = Counter()
    n: Counter = Counter()
    named: Counter = Counter()  # commands in which either reader found any value for the slot
    named_right: Counter = Counter()
    for dialog in dialogs:
        text = dialog.first_command
        if text is None:
            continue
        belief, ms = understand(learner, text, looks)
        if times is not None:
            times.append(ms)
        best = {name: entry["value"] for name, entry in belief.items()}
        guess = matcher.match(text, dialog.task.action)
        for figure, (action, slot) in FIGURES.items():
            if dialog.task.action != action:
                continue
            truth = getattr(dialog.task, slot)
            n[figure] += 1
            building = learner.grounder.building
            said = answer(best, action, slot, building)
            got = credit(belief, action, slot, said, truth)
            right[figure] += got
            keyword[figure] += getattr(guess, slot) == truth
            if said is not None or getattr(guess, slot) is not None:
                named[figure] += 1
                named_right[figure] += got
            if wrong is not None and said != truth:
                wrong.setdefault(figure, []).append([text, truth, said, getattr(guess, slot)])
    return {f: {"system": right[f] / n[f] if n[f] else None, "keyword": keyword[f] / n[f] if n[f] else None,
                "n": n[f], "named": named[f] / n[f] if n[f] else None,
                "system_when_named": named_right[f] / named[f] if named[f] else None} for f in FIGURES}


def study_building(corpus: Path, folder: Path) -> Building:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    import study_building as script  # scripts/study_building.py

    building, fraction, _ = script.write(corpus, folder / "study.yaml")
    print(f"the study's building: {len(building.locations)} locations, {len(building.people)} people, "
          f"{len(building.items)} items; north {building.north:g} ({fraction:.2f} of the study's directions agree)")
    return building


def run(corpus: Path, test_fold: int, train_folds: tuple[int, ...], pair_with: str = "confirmed",
        train_limit: int | None = None, show: int = 5, phases: tuple[str, ...] | None = None) -> dict:
    corpus = study_folder(corpus)
    with tempfile.TemporaryDirectory() as folder:
        building = study_building(corpus, Path(folder))
    training = read_corpus(corpus, folds=train_folds)
    testing = read_corpus(corpus, folds=(test_fold,), phases=phases)  # fold 3: test, test_np, test_init
    tests = [d for d in testing.dialogs if d.first_command is not None]
    reached = [d for d in tests if d.reached_goal]
    matcher = KeywordMatcher(building)
    learner = Learner(building)
    times: list[float] = []
    started = time.perf_counter()
    looks = study_looks(corpus, locate("ispy"))  # the objects' word classifiers (not learned from the dialogs)
    print(f"the objects' looks: {len(looks.objects)} objects paired with I Spy's and classifiers trained in "
          f"{time.perf_counter() - started:.1f} s")
    before = score(learner, matcher, tests, times, looks=looks)
    before_reached = score(learner, matcher, reached, None, looks=looks)
    started = time.perf_counter()
    learned = train(learner, training.dialogs, pair_with, train_limit)
    learned["seconds"] = round(time.perf_counter() - started, 1)
    wrong: dict[str, list] = {}
    after = score(learner, matcher, tests, times, wrong, looks)
    after_reached = score(learner, matcher, reached, None, looks=looks)
    out: dict = {"test_fold": test_fold, "train_folds": list(train_folds), "pair_with": pair_with,
                 "phases": sorted({d.phase for d in tests})}
    for figure in FIGURES:
        out[figure] = _figure(before[figure], after[figure])
    out["reached_goal"] = {figure: _figure(before_reached[figure], after_reached[figure]) for figure in FIGURES}
    out["learned"] = learned
    ordered = sorted(times)
    out["parse_ms"] = {"median": round(statistics.median(ordered), 2),
                       "spread": [round(ordered[len(ordered) // 10], 2), round(ordered[9 * len(ordered) // 10], 2)]}
    out["wrong_after"] = {figure: rows[:show] for figure, rows in wrong.items()}  # [text, truth, system, keyword]
    out["commands"] = {"test": len(tests), "reached_goal": len(reached),
                       "test_without_a_command": len(testing.dialogs) - len(tests),
                       "skipped_records": dict(training.reasons() + testing.reasons())}
    return out


def _rounded(v: float | None) -> float | None:
    return None if v is None else round(v, 3)


def _cell(v: float | None) -> str:
    return f"{v:7.2f}" if v is not None else f"{'-':>7}"


def _figure(before: dict, after: dict) -> dict:
    """A figure before and after learning, beside the keyword matcher; `named`: the share of commands
    in which either reader (after learning) found any value for the slot at all (for a person or an
    item, about as many as name one: an upper bound for reading the first command alone), and the
    system's share right among those."""
    rounded = _rounded
    return {"before": rounded(before["system"]), "after": rounded(after["system"]),
            "keyword": rounded(before["keyword"]), "n": before["n"], "named": rounded(after["named"]),
            "after_when_named": rounded(after["system_when_named"])}


def show(out: dict) -> None:
    print(f"\nthe study's first commands, fold {out['test_fold']} (trained on folds "
          f"{','.join(map(str, out['train_folds']))}, paired with the {out['pair_with']} goal)")
    print(f"{'':17} {'before':>7} {'after':>7} {'keyword':>8} {'n':>5} {'named':>6} {'|named':>7}  | reached "
          f"goal: {'before':>7} {'after':>7} {'keyword':>8} {'n':>5}")
    cell = _cell
    for figure in FIGURES:
        a, r = out[figure], out["reached_goal"][figure]
        print(f"{figure:17} {cell(a['before'])} {cell(a['after'])} {cell(a['keyword']):>8} {a['n']:5} "
              f"{cell(a['named']):>6} {cell(a['after_when_named'])}  | "
              f"{'':14}{cell(r['before'])} {cell(r['after'])} {cell(r['keyword']):>8} {r['n']:5}")
    print("named: the share of commands in which the system or the keyword matcher found any value for the "
          "slot; |named: the system's share right among those")
    learned = out["learned"]
    kinds = ", ".join(f"{k} {v}" for k, v in learned["entries"].items())
    print(f"learned from {learned['dialogs']} dialogs in {learned['seconds']} s: "
          f"{sum(learned['entries'].values())} entries ({kinds}), "
          f"{learned['weights']} weights; not used: {learned['skipped']}")
    for figure, rows in out["wrong_after"].items():
        for text, truth, said, keyword in rows:
            print(f"  wrong {figure}: {text[:70]!r}: {truth}, system {said}, keyword {keyword}")
    print(f"parse: median {out['parse_ms']['median']} ms per command (p10-p90 {out['parse_ms']['spread']}); "
          f"commands {out['commands']}")
