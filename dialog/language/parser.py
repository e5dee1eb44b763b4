"""The semantic parser: CCG chart parsing (nltk.ccg) of what someone typed or said into typed lambda
meanings (nltk.sem.logic), ranked by a weighted model over the lexical entries and rules each
derivation uses.

Words the lexicon does not know are skipped, at a cost. When no derivation spans every known word,
the parser tries again without one of them (a stray "a"), and in any case it keeps the fragments
(the largest constituents it did find: "to alice", "the kitchen") for the dialog agent to use when
no parse means anything in the building.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field

from nltk.ccg.chart import ApplicationRuleSet, CCGChart, CCGLeafEdge
from nltk.sem.logic import Expression
from nltk.tree import Tree

from dialog.language.lexicon import Lexicon
from dialog.language.words import tokens as split_tokens

MAX_TOKENS = 24  # known words parsed at most (longer text: the first ones)
N_BEST = 10
SKIP, DROP = "skipped word", "dropped word"
DEFAULT_WEIGHTS = {SKIP: -1.0, DROP: -2.0}


@dataclass
class Parse:
    """One derivation: its meaning, root category, score and the features that gave the score."""

    meaning: Expression
    category: str
    score: float
    features: Counter = field(default_factory=Counter)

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


class Parser:
    """Parses utterances with a lexicon, ranking derivations by `weights` (feature -> weight)."""

    def __init__(self, lexicon: Lexicon, weights: dict[str, float] | None = None):
        self.lexicon = lexicon
        self.weights = {**DEFAULT_WEIGHTS, **(weights or {})}

    def read(self, text: str, roots: tuple[str, ...] = ("S",), drop: bool = True) -> Reading:
        """Parse `text` as one of `roots`; with `drop`, try without each known word if nothing parses."""
        start = time.perf_counter()
        words = split_tokens(text, self.lexicon.multiword)
        known = [w for w in words if self.lexicon.knows(w)][:MAX_TOKENS]
        unknown = [w for w in words if not self.lexicon.knows(w)]
        base = Counter({SKIP: len(unknown)}) if unknown else Counter()
        parses, chart = self._parse(known, roots, base)
        if drop and not parses and 1 < len(known) <= 12:
            for i in range(len(known)):
                fewer, _ = self._parse(known[:i] + known[i + 1:], roots, base + Counter({DROP: 1}))
                parses += fewer
        parses = _best(parses)
        fragments = _fragments(chart, known)  # for when no parse means anything here
        return Reading(words, unknown, parses, fragments, (time.perf_counter() - start) * 1e3)

    def score(self, features: Counter) -> float:
        return sum(self.weights.get(name, 0.0) * count for name, count in features.items())

    def _parse(self, words: list[str], roots: tuple[str, ...], base: Counter) -> tuple[list[Parse], CCGChart | None]:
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
                parses.append(Parse(meaning.simplify(), category, self.score(features), features))
        return parses, chart


def _chart(lexicon: Lexicon, words: list[str]) -> CCGChart:
    """CKY over the words with forward and backward application (nltk.ccg's rules)."""
    chart = CCGChart(list(words))
    lex = lexicon.ccg
    for index in range(chart.num_leaves()):
        for token in lex.categories(chart.leaf(index)):
            chart.insert(CCGLeafEdge(index, token, chart.leaf(index)), ())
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


def _fragments(chart: CCGChart | None, words: list[str]) -> list[Fragment]:
    """The largest NP, PP, FROM ("from the kitchen") and S-seeking constituents, left to right, none
    inside another."""
    if chart is None:
        return []
    found = []
    for edge in chart.edges():
        category = str(edge.categ())
        if category in ("NP", "PP", "FROM") or category.lstrip("(").startswith("S/"):  # a verb still seeking its words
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
