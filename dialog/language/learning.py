"""Learning from conversations (Thomason et al. 2015): once the person confirms the robot did the
right thing, the conversation's utterances are paired with the confirmed goal (the whole command
with the whole goal; each answer with the part it was asked for: "a calander" -> calendar), new
lexicon entries are induced for the words the parser did not know, and the weights are retrained
(a structured perceptron over all the pairs so far). The result is kept atomically as one JSON
file, versioned: `bwi lexicon show / reset`.
"""

from __future__ import annotations

import difflib
import itertools
import json
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from nltk.sem.logic import ConstantExpression

from dialog.language.agent import Said
from dialog.language.grounding import ACTIONS, Goal, Grounder, NotGrounded, body_of, head_of
from dialog.language.lexicon import Lexicon, verb_entries
from dialog.language.parser import Parser
from dialog.language.words import Entry, tokens
from world.building import Building
from world.storage import save_json

FORMAT = 1
EPOCHS = 6
MAX_WORDS = 2  # words at most in a learned name ("day planner")
SIMILAR = 0.6  # a misspelling: this close to a name of the value (difflib's ratio)
MAX_TRIES = 200  # candidate sets of entries tried per command
GLUE = {"the", "a", "an", "some", "to", "please", "my", "me", "'s"}  # never learned as a name
# English's closed classes (pronouns, modals, auxiliaries, interjections): never a name or a verb of
# the building's; a learner that took "i would like you to" for a verb would misread every command.
CLOSED = {"i", "you", "he", "she", "we", "they", "it", "me", "us", "him", "her", "them", "would", "could", "can",
          "will", "shall", "should", "may", "might", "must", "do", "does", "did", "like", "want", "need", "um",
          "uh", "hey", "hi", "hello", "robot", "ok", "okay", "so", "just", "now", "then", "and", "or", "of", "cup",
          "be", "is", "are", "am", "thanks", "thank", "kindly"}
# ... nor its prepositions and adverbs of place, answers, question words and numerals: workers of the
# dialog study answered "where?" with "the one above the kitchen", "yes", "the X": learned as names,
# "above" and "x" would each be one room in every later command
CLOSED |= {"yes", "no", "not", "yeah", "yep", "nope", "above", "below", "under", "over", "behind", "beside",
           "besides", "between", "across", "near", "next", "front", "inside", "outside", "past", "up", "down", "at",
           "in", "on", "by", "into", "onto", "from", "with", "without", "toward", "towards", "here", "there",
           "where", "which", "what", "who", "whose", "this", "that", "these", "those", "another", "other", "one",
           "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "first", "second", "third",
           "last", "left", "right", "location", "place", "somewhere", "anywhere", "good", "oh", "know"}


class CorruptLexicon(Exception):
    """A learned lexicon file that cannot be read; the message names the file."""


@dataclass
class Pair:
    """An utterance and what it meant: a whole goal (a command) or one part of it (an answer)."""

    text: str
    goal: dict | None = None  # Goal.as_dict() for a command
    slot: str = ""  # for an answer: item, recipient, location, person
    value: str = ""


@dataclass
class Learned:
    """What conversations taught: entries, weights and the pairs they were trained on."""

    entries: list[Entry] = field(default_factory=list)
    weights: dict[str, float] = field(default_factory=dict)
    pairs: list[Pair] = field(default_factory=list)
    version: int = 0

    def to_json(self) -> dict:
        return {"format": FORMAT, "version": self.version,
                "entries": [[e.word, e.category, e.meaning] for e in self.entries],
                "weights": dict(sorted(self.weights.items())),
                "pairs": [{k: v for k, v in vars(p).items() if v} for p in self.pairs]}

    @staticmethod
    def from_json(data: dict, source: str) -> Learned:
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise CorruptLexicon(f"{source}: not a bwibots lexicon (format {FORMAT})")
        try:
            return Learned([Entry(w, c, m, "learned") for w, c, m in data["entries"]],
                           {str(k): float(v) for k, v in data["weights"].items()},
                           [Pair(**p) for p in data["pairs"]], int(data["version"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise CorruptLexicon(f"{source}: {type(exc).__name__}: {exc}") from None


BOOTSTRAP = Path(__file__).with_name("bootstrap.yaml")


def bootstrap_pairs(building: Building, path: Path = BOOTSTRAP) -> list[Pair]:
    """The bootstrap pairs whose goals name only what `building` has."""
    import yaml

    pairs = []
    for row in yaml.safe_load(path.read_text(encoding="utf-8")):
        goal = row["goal"]
        names = [goal.get("item"), goal.get("person"), goal.get("location")]
        known = {**building.items, **building.people, **building.locations}
        if all(n is None or n in known for n in names):
            pairs.append(Pair(row["text"], goal=Goal(**goal).as_dict()))
    return pairs


def load(path: Path) -> Learned:
    """The lexicon learned so far (empty if there is none yet); CorruptLexicon naming the file."""
    if not path.exists():
        return Learned()
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CorruptLexicon(f"{path}: {exc}") from None
    return Learned.from_json(data, str(path))


def lexicon_file(folder: str | Path | None, data: Path) -> Path:
    """Where a learned lexicon is kept: in `folder`, else in the data folder's learned/."""
    return (Path(folder) if folder else data / "learned") / "lexicon.json"


def load_kept(path: Path) -> tuple[Learned, str]:
    """The lexicon kept at `path`, or, if it cannot be read, a new one and why (the file named)."""
    try:
        return load(path), ""
    except CorruptLexicon as exc:
        return Learned(), f"{exc}; using the bootstrap lexicon"


def save(path: Path, learned: Learned) -> None:
    save_json(path, learned.to_json())


def pairs_of(conversation: list[Said], goal: Goal) -> list[Pair]:
    """A conversation that ended in `goal` as pairs: each command with the goal, each answer with the
    part of the goal it was asked for. (Many conversations' pairs go to one `Learner.train`, which
    retrains the weights once: `learn` retrains after each.)"""
    values = goal.slots()
    pairs = []
    for said in conversation:
        if said.asked == "command":
            pairs.append(Pair(said.text, goal=goal.as_dict()))
        elif said.asked in values:
            pairs.append(Pair(said.text, slot=said.asked, value=values[said.asked]))
    return pairs


class Learner:
    """Turns confirmed conversations into entries and weights, for one building."""

    def __init__(self, building: Building, learned: Learned | None = None, bootstrap: bool = True):
        self.building = building
        self.learned = learned or Learned()
        self.grounder = Grounder(building)
        self.parser = self._parser()
        if bootstrap and not self.learned.pairs:  # nothing learned yet: start from the bootstrap pairs
            self.train(bootstrap_pairs(building))
            self.learned.version = 0

    def _parser(self) -> Parser:
        return Parser(Lexicon(self.building, self.learned.entries), self.learned.weights)

    def learn(self, conversation: list[Said], goal: Goal) -> list[Entry]:
        """Learn from one conversation that ended in `goal`, confirmed; the entries it added."""
        return self.train(pairs_of(conversation, goal))

    def train(self, pairs: list[Pair]) -> list[Entry]:
        """Induce entries from new pairs, then retrain the weights over every pair so far."""
        added = []
        for pair in pairs:
            for entry in self._induce(pair):
                if entry not in self.learned.entries and entry not in self.parser.lexicon.entries:
                    self.learned.entries.append(entry)
                    added.append(entry)
            self.parser = self._parser()
        self.learned.pairs.extend(pairs)
        self._retrain()
        self.learned.version += 1
        return added

    # -- induction -------------------------------------------------------------------------------

    def _induce(self, pair: Pair) -> list[Entry]:
        """Entries for unknown words of the pair, kept only if with them the parser gets the pair
        right (candidates: each run of up to MAX_WORDS unknown words, for each part of the goal the
        known words do not say; the fewest words, the most like the value's names, first)."""
        words = tokens(pair.text, self.parser.lexicon.multiword)
        spans = [span for start, run in _unknown_runs(words, self.parser.lexicon) for span in _spans(start, run)
                 if not set(span.words) & CLOSED and not any(len(w) < 2 or w.isdigit() for w in span.words)]
        if not spans:
            return []
        if pair.goal is None:  # an answer: unknown words that name the value
            if self._means(pair.text, pair.value):
                return []
            for span in sorted(spans, key=lambda s: (-len(s.words), -self._similarity(s.words, pair.value), -s.end)):
                entry = self._name(span.words, pair.value)
                if self._means(pair.text, pair.value, [entry]):
                    return [entry]
            return []
        goal = Goal(**pair.goal)
        if goal in self._goals(pair.text):
            return []
        covered = self._covered(pair.text)
        missing = [(slot, value) for slot, value in goal.slots().items() if value not in covered]
        options = {}
        if goal.action not in covered:
            options["action"] = [(span, [Entry(span.words[0], e.category, e.meaning, "learned")
                                         for e in verb_entries(goal.action)]) for span in spans if len(span.words) == 1]
        for slot, value in missing:
            # a misspelling of one of its names first; else where a name goes, as many words as there are
            ranked = sorted(spans, key=lambda s: (self._similarity(s.words, value) < SIMILAR, not _before_to(words, s),
                                                  -len(s.words), -self._similarity(s.words, value)))
            options[value] = [(span, [self._name(span.words, value)]) for span in ranked]
        # The whole goal first; a command may leave a part out ("get earl grey" for bob's tea), so then
        # fewer of the parts, as long as what the words say agrees with the goal.
        names = [key for key in options if key != "action"]
        for size in range(len(names), -1, -1):
            for said in itertools.combinations(names, size):
                keys = [k for k in options if k == "action" or k in said]
                if not keys:
                    continue
                found = self._explain(pair.text, goal, [options[k] for k in keys], whole=size == len(names))
                if found is not None:
                    return found
        return []

    def _explain(self, text: str, goal: Goal, options: list, whole: bool) -> list[Entry] | None:
        """The first choice of one candidate per part with which the text means the goal (`whole`) or
        a part of it; unknown words name one thing each, and a run of them at most one name."""
        for choice in itertools.islice(itertools.product(*options), MAX_TRIES):
            spans = [span for span, _ in choice]
            if any(a.overlaps(b) for a, b in itertools.combinations(spans, 2)):
                continue
            named = [s.run for s, entries in choice if entries[0].category == "NP"]
            if len(set(named)) < len(named):
                continue  # "get earl grey": one tea, not bob and tea
            entries = [e for _, group in choice for e in group]
            if goal in self._goals(text, entries) if whole else self._agrees(text, goal, entries):
                return entries
        return None

    def _agrees(self, text: str, goal: Goal, entries: list[Entry]) -> bool:
        """Whether, with `entries`, the text says the goal's action with some of its parts, and nothing else."""
        reading = self._with(entries).read(text, drop=False)
        values = set(goal.slots().values())
        for meaning in [p.meaning for p in reading.parses] + [f.meaning for f in reading.fragments]:
            body = body_of(meaning)
            if head_of(body) != goal.action:
                continue
            said = {self.grounder.symbols.to_name.get(a.variable.name) for a in body.uncurry()[1]
                    if isinstance(a, ConstantExpression)}
            if said and said <= values:
                return True
        return False

    def _name(self, run: list[str], value: str) -> Entry:
        return Entry("_".join(run), "NP", self.grounder.symbols.to_constant[value], "learned")

    def _similarity(self, run: list[str], value: str) -> float:
        said = " ".join(run)
        return max(difflib.SequenceMatcher(None, said, name).ratio() for name in self._names_of(value))

    def _names_of(self, value: str) -> list[str]:
        """What the value is called: the lexicon's names for it (learned ones too), and its own name."""
        constant = self.grounder.symbols.to_constant[value]
        names = [e.word.replace("_", " ") for e in self.parser.lexicon.entries if e.meaning == constant]
        return [value.replace("_", " ").lower(), *names]

    def _with(self, entries: list[Entry] | None) -> Parser:
        if not entries:
            return self.parser
        return Parser(Lexicon(self.building, self.learned.entries + entries), self.learned.weights)

    def _means(self, text: str, value: str, entries: list[Entry] | None = None) -> bool:
        reading = self._with(entries).read(text, ("NP", "S", "PP"), drop=entries is None)
        for meaning in [p.meaning for p in reading.parses] + [f.meaning for f in reading.fragments]:
            try:
                if value in self.grounder.refer(meaning).names:
                    return True
            except NotGrounded:
                pass
        return False

    def _goals(self, text: str, entries: list[Entry] | None = None) -> list[Goal]:
        """The goals `text` parses to (with `entries` added: strictly, no known word dropped)."""
        reading = self._with(entries).read(text, drop=entries is None)
        return [goal for parse in reading.parses for goal in self.grounder.goals(parse.meaning)]

    def _covered(self, text: str) -> set[str]:
        """Actions and names the known words of `text` already say."""
        reading = self.parser.read(text)
        covered: set[str] = set()
        for meaning in [p.meaning for p in reading.parses] + [f.meaning for f in reading.fragments]:
            if head_of(body_of(meaning)) in ACTIONS:
                covered.add(head_of(body_of(meaning)))
            try:
                covered |= set(self.grounder.refer(meaning).names)
            except NotGrounded:
                for goal in self.grounder.goals(meaning):
                    covered |= set(goal.slots().values())
        return covered

    # -- the weights ---------------------------------------------------------------------------

    def _retrain(self) -> None:
        """A structured perceptron: for each command, move the weights toward the best-scoring parse
        whose grounding is the confirmed goal and away from the one that won."""
        weights = dict(self.learned.weights)
        commands = [p for p in self.learned.pairs if p.goal is not None]
        for _ in range(EPOCHS):
            mistakes = 0
            parser = Parser(self.parser.lexicon, weights)
            for pair in commands:
                target = Goal(**pair.goal)
                parses = parser.read(pair.text).parses
                right = [p for p in parses if target in self.grounder.goals(p.meaning)]
                if not right or target in self.grounder.goals(parses[0].meaning):
                    continue
                mistakes += 1
                change = Counter(right[0].features)
                change.subtract(parses[0].features)
                for feature, count in change.items():
                    weights[feature] = weights.get(feature, 0.0) + count
                parser = Parser(self.parser.lexicon, weights)
            if not mistakes:
                break
        self.learned.weights = {k: v for k, v in weights.items() if v}
        self.parser = self._parser()


@dataclass(frozen=True)
class Span:
    """Unknown words next to each other: which run of unknown words they are from, and where."""

    run: int
    start: int
    words: tuple[str, ...]

    @property
    def end(self) -> int:
        return self.start + len(self.words)

    def overlaps(self, other: Span) -> bool:
        return self.start < other.end and other.start < self.end


def _before_to(words: list[str], span: Span) -> bool:
    """Whether the span ends the utterance or comes right before "to" / "for" (where an item's name is)."""
    return span.end == len(words) or words[span.end] in ("to", "for")


def _spans(start: int, run: list[str]) -> list[Span]:
    return [Span(start, start + i, tuple(run[i:j]))
            for i in range(len(run)) for j in range(i + 1, min(i + MAX_WORDS, len(run)) + 1)]


def _unknown_runs(words: list[str], lexicon: Lexicon) -> list[tuple[int, list[str]]]:
    """Maximal runs of words the lexicon does not know (glue words end a run), with where each starts."""
    runs, run = [], []
    for i, word in enumerate(words + [""]):
        if not word or lexicon.knows(word) or word in GLUE:
            if run:
                runs.append((i - len(run), run))
            run = []
        else:
            run.append(word)
    return runs
