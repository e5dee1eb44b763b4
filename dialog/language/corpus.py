"""A reader of the human-robot dialog study's folders (Thomason et al., ICRA 2019: the corpus of
`thomason-jesse/grounded_dialog_agent`), in our building's names: for each experiment, fold and
worker, each task they were given, their first command, the whole dialog (the agent's questions and
their answers, in order), what was finally done and whether it was the task.

    corpus = read_corpus("/work/corpus/gda", folds=(0, 1, 2))
    for dialog in corpus.dialogs:
        dialog.task, dialog.first_command, dialog.reached_goal
    corpus.skipped   # what could not be read, each with its file, line and why

The study's names become the study building's (scripts/study_building.py writes it): room "3414b"
is GDC 3's location `l3_414b`, person letter "w" the person of www/index.php's directory whose
picture is W.png (`walter`), object `oidx_12` the item `oidx_12`. The logs' quirks (their last line
cut off mid-word, dialogs a log never finished, a worker's tasks the log never reached) are what
`Skipped` counts; the rest of a dialog is kept.
"""

from __future__ import annotations

import ast
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

EXPERIMENTS = ("mturk_experiment", "mturk_v2_experiments")
ACTIONS = ("walk", "bring", "move")
YES_NO = {"yes", "no", "y", "n", "yeah", "nope", "yep"}
# What the study's agent asked, by the start of its question: the slot (our names) an answer fills.
QUESTIONS = (
    ("What should I do", "command"),
    ("Where should I go", "location"),
    ("What should I find to deliver", "item"),
    ("What should I deliver to", "item"),
    ("What should I move", "item"),
    ("To whom should I deliver", "recipient"),
    ("Who should receive", "recipient"),
    ("Where should I move", "source"),
    ("To where should I move", "location"),
    ("You want me to", "confirm"),
    ("I should", "confirm"),
    ("Would you use the word", "perception"),
    ("Among these nearby objects", "perception"),
    ("I haven't heard the word", "word"),
    ("Does '", "word"),
)
# Said between a question and its answer, without asking anything new.
ASIDES = ("Sorry, I didn't understand", "I am expecting a simple", "Sorry, I am confused", "Thanks. Now, back",
          "I'm still learning", "I'm going to ask you")
STUDY_ROOM = re.compile(r"^(\d)(\d{3}[a-z]?)$")
PERSON_ROW = re.compile(r'images/people/([A-Za-z])\.png"></td><td>([^<]+)</td>')
TITLES = ("Dr.", "Secretary", "Intern", "Supervisor")


class CorpusError(Exception):
    """A folder that is not the study's corpus; the message names what is missing."""


STUDY_PARTS = ("www", "ispy_setting", "mturk_experiment")


def study_folder(root: str | Path, parts: tuple[str, ...] = STUDY_PARTS) -> Path:
    """`root`, if it is the dialog study's folder (a checkout of thomason-jesse/grounded_dialog_agent)
    with the `parts` a caller reads; CorpusError saying what it should hold otherwise, before anything
    reads a file of it."""
    root = Path(root)
    missing = [part for part in parts if not (root / part).is_dir()]
    if missing:
        raise CorpusError(f"{root}: not the dialog study's folder (a checkout of thomason-jesse/"
                          f"grounded_dialog_agent, with {', '.join(p + '/' for p in STUDY_PARTS)}): "
                          f"no {', '.join(p + '/' for p in missing)}")
    return root


@dataclass(frozen=True)
class StudyPerson:
    """One row of the study's person directory: `Robert "Bob" Brown`, `Walter Ward, Supervisor`."""

    letter: str  # the study's atom: b, w, ...
    id: str  # ours: the first name, lower case
    full_name: str  # "Robert Brown"
    nicknames: tuple[str, ...] = ()
    title: str = ""  # "Dr.", "Supervisor", ...


def parse_person(letter: str, shown: str) -> StudyPerson:
    """A directory row's text as a person: quotes hold a nickname, "Dr." leads and ", Title" ends."""
    text = " ".join(shown.replace("&quot;", '"').split())
    title = ""
    if "," in text:
        text, title = (part.strip() for part in text.rsplit(",", 1))
    if text.startswith("Dr. "):
        title, text = "Dr.", text[4:]
    nicknames = tuple(re.findall(r'"([^"]+)"', text))
    full_name = " ".join(re.sub(r'"[^"]*"', " ", text).split())
    return StudyPerson(letter.lower(), full_name.split()[0].lower(), full_name, nicknames, title)


def study_people(root: str | Path) -> dict[str, StudyPerson]:
    """The study's people by letter, from www/index.php's person directory."""
    path = Path(root) / "www" / "index.php"
    if not path.is_file():
        raise CorpusError(f"{path}: not found (the study's person directory)")
    rows = PERSON_ROW.findall(path.read_text(encoding="utf-8", errors="replace"))
    if not rows:
        raise CorpusError(f"{path}: no person directory (rows of images/people/X.png and a name)")
    return {p.letter: p for p in (parse_person(letter, shown) for letter, shown in rows)}


def room_id(study_room: str) -> str:
    """The study's room "3414b" as GDC's location `l3_414b`; ValueError for anything else."""
    match = STUDY_ROOM.match(study_room.strip().lower())
    if not match:
        raise ValueError(f"not a study room: {study_room!r}")
    return f"l{match.group(1)}_{match.group(2)}"


def item_id(oidx: str) -> str:
    """The study's object `oidx_12` as our item of that name (dialog.language.looks knows its looks by
    it); ValueError for anything else."""
    match = re.fullmatch(r"oidx_(\d+)", oidx.strip())
    if not match:
        raise ValueError(f"not a study object: {oidx!r}")
    return f"oidx_{int(match.group(1))}"


@dataclass(frozen=True)
class Task:
    """A task in our names: walk to `location`; bring `item` to `person`; move `item` from `source` to
    `location`."""

    action: str
    location: str | None = None
    item: str | None = None
    person: str | None = None
    source: str | None = None

    def slots(self) -> dict[str, str | None]:
        """The parts its action has (those that decide whether two tasks are the same)."""
        return {"walk": {"location": self.location},
                "bring": {"item": self.item, "person": self.person},
                "move": {"item": self.item, "source": self.source, "location": self.location}}[self.action]

    def same(self, other: Task | None) -> bool:
        return other is not None and other.action == self.action and other.slots() == self.slots()


@dataclass(frozen=True)
class Turn:
    """One turn: the agent's ("robot") or the worker's ("person"). A person's turn is typed text, an
    object pointed at (`pointed`: an item) or a choice from a list (`chose`: its index); `asked` is
    what the agent's last question asked for (command, location, item, recipient, source, confirm,
    perception, word, other)."""

    speaker: str
    text: str
    asked: str = ""
    pointed: str | None = None
    chose: int | None = None


@dataclass
class Dialog:
    """One task of one worker, and the conversation about it."""

    experiment: str
    fold: int
    phase: str  # the fold's folder: train, test, test_np, test_init
    worker: str
    number: int  # the task's number for the worker (1, 2, 3)
    task: Task
    turns: list[Turn] = field(default_factory=list)
    chosen: Task | None = None  # what the robot did, by chosen.txt
    performed: Task | None = None  # what the robot did, by the log's perform_action

    @property
    def first_command(self) -> str | None:
        """The worker's first typed answer to "What should I do?" that is not a bare yes or no."""
        for turn in self.turns:
            if turn.speaker == "person" and turn.asked == "command" and turn.text.strip() and \
                    _bare(turn.text) not in YES_NO:
                return turn.text
        return None

    @property
    def done(self) -> Task | None:
        return self.chosen or self.performed

    @property
    def reached_goal(self) -> bool:
        return self.task.same(self.done)

    def answers(self) -> list[Turn]:
        """The worker's typed turns, in order."""
        return [t for t in self.turns if t.speaker == "person" and t.pointed is None and t.chose is None]


@dataclass(frozen=True)
class Skipped:
    """A record that could not be read: where and why."""

    file: str
    line: int
    reason: str


@dataclass
class Corpus:
    dialogs: list[Dialog] = field(default_factory=list)
    skipped: list[Skipped] = field(default_factory=list)

    def reasons(self) -> Counter:
        """How many records were skipped, by why (the reason's words before any ':')."""
        return Counter(s.reason.split(":")[0] for s in self.skipped)


class _Names:
    """The study's atoms in our names; unknown ones are ValueErrors naming them."""

    def __init__(self, people: dict[str, StudyPerson]):
        self.people = people

    def person(self, letter: str) -> str:
        if letter.lower() not in self.people:
            raise ValueError(f"unknown person letter {letter!r}")
        return self.people[letter.lower()].id

    def task(self, roles: dict[str, str | None]) -> Task:
        action = roles.get("action")
        if action not in ACTIONS:
            raise ValueError(f"unknown action {action!r}")
        goal, patient = roles.get("goal"), roles.get("patient")
        recipient, source = roles.get("recipient"), roles.get("source")
        return Task(action, room_id(goal) if goal else None, item_id(patient) if patient else None,
                    self.person(recipient) if recipient else None, room_id(source) if source else None)


def parse_roles(text: str) -> dict[str, str | None]:
    """`action:walk;goal:3422;source:None` as a mapping ("None" is None); ValueError if malformed."""
    roles: dict[str, str | None] = {}
    for part in text.strip().split(";"):
        if not part.strip():
            continue
        key, sep, value = part.partition(":")
        if not sep or not key.strip():
            raise ValueError(f"not role:value: {part!r}")
        value = value.strip()
        roles[key.strip()] = None if value in ("None", "") else value
    if "action" not in roles:
        raise ValueError("no action")
    return roles


def _bare(text: str) -> str:
    return re.sub(r"[^a-z ]+", "", text.lower()).strip()


def _asked(question: str) -> str | None:
    """The slot a question asks for; None for an aside that asks nothing new."""
    if question.startswith(ASIDES):
        return None
    for start, slot in QUESTIONS:
        if question.startswith(start):
            return slot
    return "other"


def read_log(path: Path) -> tuple[list[tuple[list[Turn], dict | None]], list[Skipped]]:
    """A worker's log as its dialogs, in order: each one's turns and the perform_action's roles (None
    when the log ends before it); and what was skipped."""
    dialogs: list[tuple[list[Turn], dict | None]] = []
    skipped: list[Skipped] = []
    asked = "command"
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    for number, line in enumerate(lines, start=1):
        if line.startswith("main: running command dialog"):
            dialogs.append(([], None))
            asked = "command"
            continue
        if not dialogs or not line.strip():
            continue
        turns = dialogs[-1][0]
        if line.startswith(("say_to_user_with_referents: ", "say_to_user: ")):
            text = line.split(": ", 1)[1]
            if line.startswith("say_to_user_with_referents: ") and " {" in text:
                text = text[:text.rindex(" {")]
            turns.append(Turn("robot", text))
            asked = _asked(text) or asked
        elif line.startswith("get_from_user (raw)"):
            raw = line[len("get_from_user (raw)"):]
            if not (raw.startswith(": '") and raw.endswith("'") and len(raw) >= 4):
                skipped.append(Skipped(str(path), number, "cut-off answer: the log ends mid-line"
                                       if number == len(lines) else f"malformed answer: {line[:60]!r}"))
                continue
            turns.append(Turn("person", raw[3:-1], asked))
        elif line.startswith("get_oidx_from_user: "):
            value = line.split(": ", 1)[1].strip()
            turns.append(Turn("person", "", asked, pointed=item_id(f"oidx_{value}") if value.isdigit() else None))
        elif line.startswith("get_from_user_enum: "):
            value = line.split(": ", 1)[1].strip()
            turns.append(Turn("person", "", asked, chose=int(value) if value.isdigit() else -1))
        elif line.startswith("perform_action: "):
            try:
                roles = ast.literal_eval(line.split(": ", 1)[1])
                if not isinstance(roles, dict):
                    raise ValueError("not a mapping")
            except (ValueError, SyntaxError) as exc:
                skipped.append(Skipped(str(path), number, f"unreadable perform_action: {exc}"))
                continue
            dialogs[-1] = (turns, {k: (None if v is None else str(v)) for k, v in roles.items()})
    return dialogs, skipped


def _phases(root: Path, experiment: str, fold: int) -> list[Path]:
    folder = root / experiment / f"fold{fold}"
    return sorted(p for p in folder.iterdir() if p.is_dir() and (p / "user_data").is_dir()) if folder.is_dir() else []


def read_phase(folder: Path, experiment: str, fold: int, names: _Names, corpus: Corpus) -> None:
    """One fold's folder (train, test, ...): each worker's drawn tasks, matched in order to the dialogs
    of their log."""
    logs = folder / "logs" if (folder / "logs").is_dir() else folder / "log"
    drawn: dict[str, dict[int, Path]] = {}
    for path in sorted((folder / "user_data").glob("*.drawn.txt")):
        worker, number, _ = path.name.split(".", 2)
        if not number.isdigit():
            corpus.skipped.append(Skipped(str(path), 1, f"task file without a number: {path.name}"))
            continue
        drawn.setdefault(worker, {})[int(number)] = path
    for worker, tasks in sorted(drawn.items()):
        log = logs / f"{worker}.log"
        sections, skipped = read_log(log) if log.is_file() else ([], [])
        corpus.skipped.extend(skipped)
        numbers = sorted(tasks)
        if len(sections) > len(numbers):
            corpus.skipped.append(Skipped(str(log), 1, f"more dialogs than tasks: {len(sections)} dialogs, "
                                                       f"{len(numbers)} tasks"))
            continue
        for index, number in enumerate(numbers):
            path = tasks[number]
            try:
                task = names.task(parse_roles(path.read_text(encoding="utf-8", errors="replace")))
            except ValueError as exc:
                corpus.skipped.append(Skipped(str(path), 1, f"unreadable task: {exc}"))
                continue
            chosen_path = path.with_name(f"{worker}.{number}.chosen.txt")
            chosen = None
            text = chosen_path.read_text(encoding="utf-8", errors="replace") if chosen_path.is_file() else ""
            if text.strip():  # an empty file: the worker gave up, nothing was done
                try:
                    chosen = names.task(parse_roles(text))
                except ValueError as exc:
                    corpus.skipped.append(Skipped(str(chosen_path), 1, f"unreadable chosen action: {exc}"))
            if index >= len(sections):
                corpus.skipped.append(Skipped(str(log), 1, "task the log never reached: no dialog for task "
                                                           f"{number}" if log.is_file() else "no log for task"))
                continue
            turns, performed_roles = sections[index]
            performed = None
            if performed_roles is not None:
                try:
                    performed = names.task(performed_roles)
                except ValueError as exc:
                    corpus.skipped.append(Skipped(str(log), 1, f"unreadable perform_action: {exc}"))
            corpus.dialogs.append(Dialog(experiment, fold, folder.name, worker, number, task, turns, chosen,
                                         performed))


def read_corpus(root: str | Path, folds: tuple[int, ...] = (0, 1, 2),
                experiments: tuple[str, ...] = EXPERIMENTS, phases: tuple[str, ...] | None = None) -> Corpus:
    """Every dialog of the given folds (and phases: the folds' folders, all when None) of the study at
    `root`. CorpusError when `root` is not the study's corpus."""
    root = study_folder(root, ("www",))
    names = _Names(study_people(root))
    corpus = Corpus()
    found = False
    for experiment in experiments:
        for fold in folds:
            for folder in _phases(root, experiment, fold):
                found = True
                if phases is None or folder.name in phases:
                    read_phase(folder, experiment, fold, names, corpus)
    if not found:
        raise CorpusError(f"{root}: no fold folders ({', '.join(EXPERIMENTS)}/foldN/*/user_data)")
    return corpus
