"""Random trees for the differential test of our engine against the real BT.CPP: hypothesis strategies for
BT.CPP's built-in control nodes and decorators over scripted leaves (tests/btcpp_ticks.py) and WasEntryUpdated,
with pre- and post-conditions here and there (whose scripts write `k`, the entry the update nodes watch).
tests/test_btcpp_differential.py and bench/btcpp.py draw from `TREES` (`TREES_410` when judged by 4.10)."""

from __future__ import annotations

from hypothesis import strategies as st

COMPOSITES = ("Sequence", "ReactiveSequence", "SequenceWithMemory", "Fallback", "ReactiveFallback", "AsyncSequence",
              "AsyncFallback", "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse")
DECORATORS = ("Inverter", "ForceSuccess", "ForceFailure", "RetryUntilSuccessful", "Repeat", "KeepRunningUntilFailure",
              "RunOnce")
UPDATED = ("SkipUnlessUpdated", "WaitValueUpdate")


CONDITIONS = st.sampled_from(["", "", "", "", ' _skipIf="true"', ' _skipIf="false"', ' _successIf="true"',
                             ' _failureIf="true"', ' _while="false"', ' _successIf="false" _onSuccess="n := 1"',
                             ' _skipIf="k &gt; 1" _post="k := k + 1"',
                             ' _while="k &lt; 2" _onHalted="k := 5" _post="k += 1"'])


@st.composite
def scripted(draw, words: tuple[str, ...] = ("success", "failure", "running"), conditions: bool = True) -> str:
    statuses = ";".join(draw(st.lists(st.sampled_from(words), min_size=1, max_size=4)))
    return f'<Scripted name="@" statuses="{statuses}"{draw(CONDITIONS) if conditions else ""}/>'


@st.composite
def updated(draw) -> str:
    """SkipUnlessUpdated / WaitValueUpdate on `k` (written by the conditions' scripts) over a leaf that never
    runs: a halted one halts its running child in 4.10, not in 4.8.2, and the test checks against 4.8.2."""
    node = draw(st.sampled_from(UPDATED))
    return f'<{node} entry="k"{draw(CONDITIONS)}>{draw(scripted(("success", "failure"), conditions=False))}</{node}>'


def leaves() -> st.SearchStrategy[str]:
    return st.one_of(scripted(), scripted(), scripted(), CONDITIONS.map(lambda c: f'<WasEntryUpdated entry="k"{c}/>'),
                     updated())


def decorated(child: st.SearchStrategy[str], kinds: tuple[str, ...] = DECORATORS) -> st.SearchStrategy[str]:
    ports = {"SkipUnlessUpdated": st.just(' entry="k"'), "WaitValueUpdate": st.just(' entry="k"'),
             "RetryUntilSuccessful": st.sampled_from([' num_attempts="1"', ' num_attempts="2"', ' num_attempts="3"']),
             "Repeat": st.sampled_from([' num_cycles="1"', ' num_cycles="2"', ' num_cycles="3"']),
             "RunOnce": st.sampled_from(["", ' then_skip="false"'])}
    return st.sampled_from(kinds).flatmap(lambda d: st.tuples(ports.get(d, st.just("")), CONDITIONS, child).map(
        lambda pc: f"<{d}{pc[0]}{pc[1]}>{pc[2]}</{d}>"))


def composed(child: st.SearchStrategy[str], kinds: tuple[str, ...] = COMPOSITES) -> st.SearchStrategy[str]:
    def of(kind: str) -> st.SearchStrategy[str]:
        low, high = (2, 3) if kind in ("IfThenElse", "WhileDoElse", "TryCatch") else (1, 3)
        kids = st.lists(child, min_size=low, max_size=high)
        if kind == "Parallel":
            return kids.flatmap(lambda ks: st.tuples(st.sampled_from([-1, 1, len(ks)]), st.sampled_from(
                [1, -1, len(ks)])).map(lambda c: f'<Parallel success_count="{c[0]}" failure_count="{c[1]}">'
                                       + "".join(ks) + "</Parallel>"))
        if kind == "ParallelAll":
            return kids.flatmap(lambda ks: st.sampled_from([1, -1, len(ks)]).map(
                lambda m: f'<ParallelAll max_failures="{m}">' + "".join(ks) + "</ParallelAll>"))
        if kind == "TryCatch":
            return st.tuples(st.sampled_from(["", ' catch_on_halt="true"']), kids).map(
                lambda ck: f"<TryCatch{ck[0]}>" + "".join(ck[1]) + "</TryCatch>")
        return st.tuples(CONDITIONS, kids).map(lambda ck: f"<{kind}{ck[0]}>" + "".join(ck[1]) + f"</{kind}>")
    return st.sampled_from(kinds).flatmap(of)


TREES = st.recursive(leaves(), lambda child: st.one_of(decorated(child), composed(child)), max_leaves=6)
TREES_410 = st.recursive(leaves(), lambda child: st.one_of(decorated(child, DECORATORS + UPDATED),
                                                           composed(child, COMPOSITES + ("TryCatch",))), max_leaves=6)
"""For BT.CPP 4.10 (not in 4.8.2): TryCatch, and the update decorators over any child, halted or not."""


def named(body: str) -> str:
    """Every leaf its own name, l0, l1, ... in document order."""
    parts = body.split('name="@"')
    return "".join(part + (f'name="l{i}"' if i < len(parts) - 1 else "") for i, part in enumerate(parts))
