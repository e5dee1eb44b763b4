"""The semantic parser: CCG chart parsing (nltk.ccg) of what someone typed or said into typed lambda
meanings (nltk.sem.logic), ranked by a weighted model over the lexical entries and rules each
derivation uses.

Mistyped words are mended into the lexicon's words first (dialog/language/spelling.py), each way
a reading scored with its confidence. Words the lexicon still does not know are skipped, at a cost.
When no derivation spans every known word, the parser tries again without one of them (a stray
"a"), and in any case it keeps the fragments (the largest constituents it did find: "to alice",
"the kitchen") for the dialog agent to use when no parse means anything in the building.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass, field

from nltk.ccg.chart import ApplicationRuleSet, CCGChart, CCGLeafEdge
from nltk.sem.logic import Expression
from nltk.tree import Tree

from dialog.language.lexicon import Lexicon
from dialog.language.spelling import POSSESSIVE, POSSESSIVE_CONFIDENCE, Correction
from dialog.language.words import join, normalize

SOMETHING = "something"  # the grammar's word for an item not yet said
MAX_TOKENS = 24  # known words parsed at most (longer text: the first ones)
N_BEST = 10
SPELLINGS = 4  # ways to mend a text's mistyped words, parsed at most
SKIP, DROP, MENDED = "skipped word", "dropped word", "mended words"
# MENDED counts -log(confidence) of the mended words: at weight -1 the score adds log(confidence)
DEFAULT_WEIGHTS = {SKIP: -1.0, DROP: -2.0, MENDED: -1.0}


@dataclass
class Parse:
    """One derivation: its meaning, root category, score and the features that gave the score."""

    meaning: Expression
    category: str
    score: float
    features: Counter = field(default_factory=Counter)
    mended: tuple[Correction, ...] = ()  # the typed words read otherwise for this parse

    @property
    def confidence(self) -> float:
        """How sure the mended words are (1: none mended)."""
        return _confidence(self.mended)

    def __str__(self) -> str:
        return str(self.meaning)


@dataclass
class Fragment:
    """A constituent the parser found where no whole parse was: its words, category and meaning."""

    words: list[str]
    category: str
    meaning: Expression


@dataclass
class Reading:
    """What the parser made of one utterance."""

    tokens: list[str]
    unknown: list[str]
    parses: list[Parse]
    fragments: list[Fragment]
    milliseconds: float
    mended: list[Correction] = field(default_factory=list)  # of the best parse (else of the likeliest spelling)

    @property
    def confidence(self) -> float:
        """How sure the mended words of the best parse are (1: none mended): for the belief, as a
        recognizer's score is."""
        return _confidence(tuple(self.mended))


@dataclass
class _Try:
    """One spelling of the text, parsed."""

    words: list[str]
    known: list[str]
    unknown: list[str]
    mended: tuple[Correction, ...]
    base: Counter
    parses: list[Parse]
    chart: CCGChart | None


class Parser:
    """Parses utterances with a lexicon, ranking derivations by `weights` (feature -> weight)."""

    def __init__(self, lexicon: Lexicon, weights: dict[str, float] | None = None):
        self.lexicon = lexicon
        self.weights = {**DEFAULT_WEIGHTS, **(weights or {})}

    def read(self, text: str, roots: tuple[str, ...] = ("S",), drop: bool = True) -> Reading:
        """Parse `text` as one of `roots`; with `drop`, try without each known word if nothing parses.
        Mistyped words are mended first, each way to mend them a reading with its confidence in the
        score; a word of English is mended only if no reading without that parses, not even with a
        word dropped."""
        start = time.perf_counter()
        spellings = self.spellings(text)
        sure = [self._try(w, m, roots) for w, m in spellings if not any(c.english for c in m)]
        parses = [p for t in sure for p in t.parses]
        first = sure[0]
        if drop and not parses and 1 < len(first.known) <= 12:
            for i in range(len(first.known)):
                if self._names(first.known[i]):
                    continue  # a stray word, not a name: "move tea to carol" is not a walk to carol
                fewer = first.known[:i] + first.known[i + 1:]
                parses += self._parse(fewer, roots, first.base + Counter({DROP: 1}), first.mended)[0]
        # an unknown word read as SOMETHING may be a word of English mistyped ("go to the kitchin")
        firm = [p for t in sure if SOMETHING not in t.known or SOMETHING in t.words for p in t.parses]
        doubtful = [] if firm else [self._try(w, m, roots) for w, m in spellings if any(c.english for c in m)]
        parses = _best(parses + [p for t in doubtful for p in t.parses])
        used = next((t for t in sure + doubtful if parses and t.mended == parses[0].mended), first)
        # for when no parse means anything here: the fragments of a reading with no English word mended
        # ("take the small bottle" says nothing of Dr. Smalt)
        found = used if any(used is t for t in sure) else first
        return Reading(used.words, used.unknown, parses, _fragments(found.chart, found.known),
                       (time.perf_counter() - start) * 1e3, list(used.mended))

    def _names(self, word: str) -> bool:
        """Whether a word names something of the building (a person, place, item or thing)."""
        return any(e.category == "NP" and e.source != "grammar" for e in self.lexicon.entries_of(word))

    def spellings(self, text: str) -> list[tuple[list[str], tuple[Correction, ...]]]:
        """The text's tokens, each mistyped word mended: the SPELLINGS likeliest ways, likeliest first,
        and the text with only its words not English mended, if it is none of them."""
        speller = self.lexicon.speller
        beam: list[tuple[list[str], tuple[Correction, ...]]] = [([], ())]
        for word in normalize(text).split():
            grown = []
            for words, mended in beam:
                ways = speller.mend(word, words[-1] if words else "")
                grown += [(words + [word], mended)] if not ways else \
                    [(_once(words, way.words), mended + (way,)) for way in ways]
            beam = sorted(grown, key=lambda b: -_confidence(b[1]))
            del beam[SPELLINGS:]
        plain = self._plain(text)
        if plain not in beam:
            beam.append(plain)
        return [(join(words, self.lexicon.multiword), mended) for words, mended in beam]

    def _owners(self, known: list[str]) -> tuple[list[str], tuple[Correction, ...]]:
        """The possessive people leave out: "Dr. Nancy Nagel office" is her office."""
        out: list[str] = []
        owned: tuple[Correction, ...] = ()
        for word in known:
            if out and out[-1] in self.lexicon.people and word in self.lexicon.rooms:
                owned += (Correction(f"{out[-1]} {word}", (out[-1], "'s", word), POSSESSIVE_CONFIDENCE, POSSESSIVE),)
                out.append("'s")
            out.append(word)
        return out, owned

    def _plain(self, text: str) -> tuple[list[str], tuple[Correction, ...]]:
        """The text with only its words that are not English mended (the likeliest way)."""
        words: list[str] = []
        mended: tuple[Correction, ...] = ()
        for word in normalize(text).split():
            way = next(iter(self.lexicon.speller.mend(word, words[-1] if words else "")), None)
            if way is None or way.english:
                words.append(word)
            else:
                words, mended = _once(words, way.words), mended + (way,)
        return words, mended

    def _try(self, words: list[str], mended: tuple[Correction, ...], roots: tuple[str, ...]) -> _Try:
        known = self._known(words)[:MAX_TOKENS]
        known, owned = self._owners(known)
        mended += owned
        unknown = [w for w in words if not self.lexicon.knows(w)]
        base = Counter({SKIP: len(unknown)}) if unknown else Counter()
        if mended:
            base[MENDED] = -math.log(_confidence(mended))
        parses, chart = self._parse(known, roots, base, mended)
        return _Try(words, known, unknown, mended, base, parses, chart)

    def _known(self, words: list[str]) -> list[str]:
        """The words the lexicon knows, and SOMETHING for unknown words where a noun phrase is and no
        noun follows them: after a determiner, or after the command's first verb if it takes one
        ("move the container to 101", "take it from the kitchen to the lab"). Skipped, they would leave
        "move to 101"; as an adjective before a noun ("the shiny can") they are still skipped, and so is
        the "it" of a second verb ("get the can and take it to bob": the grammar's PUT)."""
        categories = self.lexicon.categories
        known: list[str] = []
        verbs = 0
        for i, word in enumerate(words):
            if self.lexicon.knows(word):
                known.append(word)
                verbs += any(_is_verb(c) for c in categories[word])
                continue
            if i == 0 or not self.lexicon.knows(words[i - 1]):
                continue  # not the start of a run of unknown words, or no word before it
            before = categories[words[i - 1]]
            heads_a_phrase = "NP/NP" in before or verbs == 1 and any(_is_verb(c) and c.endswith("/NP") for c in before)
            end = next((j for j in range(i, len(words)) if self.lexicon.knows(words[j])), len(words))
            nouns = {"N", "NP", "N/N", "NP/NP", "NP/N"} & categories[words[end]] if end < len(words) else set()
            if heads_a_phrase and not nouns:
                known.append(SOMETHING)
        return known

    def score(self, features: Counter) -> float:
        return sum(self.weights.get(name, 0.0) * count for name, count in features.items())

    def _parse(self, words: list[str], roots: tuple[str, ...], base: Counter,
               mended: tuple[Correction, ...] = ()) -> tuple[list[Parse], CCGChart | None]:
        if not words:
            return [], None
        chart = _chart(self.lexicon, words)
        parses = []
        for edge in chart.select(start=0, end=len(words)):
            category = str(edge.categ())
            if category not in roots:
                continue
            for tree in chart.trees(edge, complete=True):
                features = base + _features(tree)
                meaning = tree.label()[0].semantics()
                parses.append(Parse(meaning.simplify(), category, self.score(features), features, mended))
        return parses, chart


class _Leaf(CCGLeafEdge):
    """A word's edge for one of its entries: nltk's keeps one entry of each category, so a name
    two people share ("doctor", "bob") would name one of them only."""

    def __init__(self, pos: int, token, leaf: str):
        super().__init__(pos, token, leaf)
        self._comparison_key = (pos, token.categ(), leaf, str(token.semantics()))


def _chart(lexicon: Lexicon, words: list[str]) -> CCGChart:
    """CKY over the words with forward and backward application (nltk.ccg's rules)."""
    chart = CCGChart(list(words))
    lex = lexicon.ccg
    for index in range(chart.num_leaves()):
        for token in lex.categories(chart.leaf(index)):
            chart.insert(_Leaf(index, token, chart.leaf(index)), ())
    for span in range(2, chart.num_leaves() + 1):
        for start in range(chart.num_leaves() - span + 1):
            for mid in range(start + 1, start + span):
                for left in chart.select(span=(start, mid)):
                    for right in chart.select(span=(mid, start + span)):
                        for rule in ApplicationRuleSet:
                            for _ in rule.apply(chart, lex, left, right):
                                pass
    return chart


def _features(tree: Tree) -> Counter:
    """The lexical entries (word := category : meaning) and the rules a derivation uses."""
    features: Counter = Counter()
    for node in tree.subtrees(lambda t: isinstance(t.label(), tuple)):
        token, rule = node.label()
        if rule == "Leaf":
            word = node[0][0]  # the leaf's own tree holds the word
            features[f"{word} := {token.categ()} : {token.semantics()}"] += 1
        else:
            features[f"rule {rule}"] += 1
    return features


def _best(parses: list[Parse]) -> list[Parse]:
    """The N_BEST highest-scoring parses, one per meaning."""
    seen: dict[str, Parse] = {}
    for parse in sorted(parses, key=lambda p: -p.score):
        seen.setdefault(str(parse.meaning), parse)
    return list(seen.values())[:N_BEST]


def _once(words: list[str], more: tuple[str, ...]) -> list[str]:
    """`words` then `more`, one possessive where "heidies" is followed by its own "'s"."""
    return words + [w for i, w in enumerate(more) if not (w == "'s" and i == 0 and words[-1:] == ["'s"])]


def _is_verb(category: str) -> bool:
    """A category of a verb still seeking its words: ((S/PP)/FROM)/NP."""
    return category.lstrip("(").startswith("S/")


def _confidence(mended: tuple[Correction, ...]) -> float:
    return math.prod(c.confidence for c in mended)


def _fragments(chart: CCGChart | None, words: list[str]) -> list[Fragment]:
    """The largest NP, PP, FROM ("from the kitchen") and S-seeking constituents, left to right, none
    inside another."""
    if chart is None:
        return []
    found = []
    for edge in chart.edges():
        category = str(edge.categ())
        if category in ("NP", "PP", "FROM") or _is_verb(category):
            start, end = edge.span()
            found.append((start, end, category, edge))
    found.sort(key=lambda f: (-(f[1] - f[0]), f[0]))
    taken: list[tuple[int, int]] = []
    fragments = []
    for start, end, category, edge in found:
        if any(s <= start and end <= e for s, e in taken):
            continue
        taken.append((start, end))
        tree = next(iter(chart.trees(edge, complete=True)), None)
        if tree is not None:
            fragments.append((start, Fragment(words[start:end], category, tree.label()[0].semantics().simplify())))
    return [fragment for _, fragment in sorted(fragments, key=lambda f: f[0])]
