"""The I Spy games people played with the robot (`subjects_testing/logs/*.trans.log`), read as they
are, and the word labels they give.

Each log is one game at a table of 4 objects: the person describes an object ("a tall empty blue
can"; the log has the words the robot kept, `cnf_clauses`) and the robot points until told "yes";
then the robot describes one ("fat, and bright, and metallic"), the person guesses, and the robot
asks of its object "Would you use the word 'light' when describing this object?". A log's name
says the condition (`con_` vision only, `exp_` multi-modal, none: fold 0, which both shared), the
player and the 4 object ids. Players 0-9 played fold 0, 10-19 fold 1, 20-29 fold 2, 30-41 fold 3;
player -1's games were trials outside the folds and are left out.

Labels: a person's description makes each of its words true of the object they meant; each answer
to "Would you use the word ...?" makes the word true or false of the robot's object.
"""

from __future__ import annotations

import ast
import re
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from dialog.grounding.dataset import DatasetError

YES = {"yes", "sure", "yeah"}  # the robot's own test: any of these words in the answer
NO = {"no", "nope", "nah"}
FOLD_OF_PLAYER = [(0, 9, 0), (10, 19, 1), (20, 29, 2), (30, 41, 3)]
NAME = re.compile(r"^(?:(con|exp)_)?(-?\d+)_(\d+)-(\d+)-(\d+)-(\d+)\.trans\.log$")
WORD_QUESTION = re.compile(r"Would you use the word '(.+)' when describing this object\?")

Labels = dict[str, dict[int, list[bool]]]  # word -> object -> labels given


@dataclass
class HumanTurn:
    description: str
    clauses: list[list[str]]  # the words the robot kept (each clause: a word's predicates)
    target: int  # object id


@dataclass
class RobotTurn:
    target: int
    described_with: list[str]
    guesses: int
    answers: list[tuple[str, bool]] = field(default_factory=list)


@dataclass
class Game:
    source: str
    condition: str  # "con" | "exp" | "" (fold 0, both)
    player: int
    fold: int
    objects: list[int]
    human: list[HumanTurn] = field(default_factory=list)
    robot: list[RobotTurn] = field(default_factory=list)

    def labels(self) -> list[tuple[str, int, bool]]:
        out = [(word, turn.target, True) for turn in self.human for clause in turn.clauses for word in clause]
        return out + [(word, turn.target, label) for turn in self.robot for word, label in turn.answers]


def load_games(folder: Path) -> list[Game]:
    """Every game in `folder`/subjects_testing/logs (the I Spy folder) that belongs to a fold."""
    logs = Path(folder) / "subjects_testing" / "logs"
    if not logs.is_dir():
        raise DatasetError(f"{logs}: missing (the I Spy dataset's game logs)")
    games = []
    for path in sorted(logs.glob("*.trans.log")):
        match = NAME.match(path.name)
        if match is None:
            raise DatasetError(f"{path}: not named <condition>_<player>_<o1>-<o2>-<o3>-<o4>.trans.log")
        player = int(match.group(2))
        fold = next((f for low, high, f in FOLD_OF_PLAYER if low <= player <= high), None)
        if fold is None:
            continue
        game = Game(path.name, match.group(1) or "", player, fold, [int(match.group(i)) for i in range(3, 7)])
        _read(path, game)
        games.append(game)
    if not games:
        raise DatasetError(f"{logs}: no game logs")
    return games


def games_for(games: list[Game], condition: str, folds: range | list[int]) -> list[Game]:
    """A condition's games of those folds (fold 0's are both conditions')."""
    return [g for g in games if g.fold in folds and g.condition in ("", condition)]


def labels_of(games: list[Game]) -> Labels:
    labels: Labels = defaultdict(lambda: defaultdict(list))
    for game in games:
        for word, target, label in game.labels():
            labels[word][target].append(label)
    return {word: dict(by_object) for word, by_object in labels.items()}


def _read(path: Path, game: Game) -> None:
    """Follow the log's dialog, line by line, filling the game's turns."""
    pointed = clauses = description = question = None
    robot: RobotTurn | None = None
    asking = ""  # "object" (is this the one?) or "word" (would you use ...?)
    with path.open(errors="replace") as f:
        lines = f.read().splitlines()
    for number, line in enumerate(lines, 1):
        key, _, value = line.partition(":")
        try:
            if key == "get" and asking == "" and robot is None and clauses is None:
                description = value.strip()
            elif key == "cnf_clauses":
                clauses = ast.literal_eval(value) or None
            elif key == "point":
                pointed = int(value)
            elif key == "say" and value.startswith("Is this the object"):
                asking = "object"
            elif key == "say" and (found := WORD_QUESTION.search(value)):
                asking, question = "word", found.group(1)
            elif key == "predicates_chosen":
                robot = RobotTurn(-1, ast.literal_eval(value), 0)
            elif key == "guess" and robot is not None:
                robot.guesses += 1
            elif key == "get" and asking:
                words = set(value.lower().split())
                answer = True if words & YES else False if words & NO else None
                if answer is None:
                    continue  # "can you repeat that": the question comes again
                if asking == "object" and answer:
                    if clauses:
                        game.human.append(HumanTurn(description or "", clauses, game.objects[pointed]))
                    clauses = description = None
                elif asking == "word" and robot is not None:
                    robot.target = game.objects[pointed]
                    robot.answers.append((question, answer))
                asking = ""
            elif key == "say" and value.startswith("Please pick an object"):
                if robot is not None:
                    game.robot.append(robot)
                robot, clauses, description = None, None, None
        except (ValueError, SyntaxError, IndexError, TypeError) as error:
            raise DatasetError(f"{path}:{number}: cannot read {line[:80]!r}: {error}") from None
    if robot is not None and robot.answers:
        game.robot.append(robot)


def what_players_said(folder: Path) -> dict:
    """What the I Spy players said of each object, for simulated players (plain data, JSON-ready):
    {"descriptions": {id: [their descriptions]}, "words": {id: {word: fits}}}, a word's fit by the
    majority of its labels (ties left out)."""
    games = load_games(folder)
    descriptions: dict[int, list[str]] = defaultdict(list)
    for game in games:
        for turn in game.human:
            descriptions[turn.target].append(turn.description)
    words: dict[int, dict[str, bool]] = defaultdict(dict)
    for word, by_object in labels_of(games).items():
        for obj, labels in by_object.items():
            balance = sum(1 if label else -1 for label in labels)
            if balance:
                words[obj][word] = balance > 0
    return {"descriptions": dict(descriptions), "words": dict(words)}
