"""Which BehaviorTree.CPP node is which of ours: the one table the reader and the writer share.

BT.CPP node (ports)                      ours
Sequence / AsyncSequence                 sequence (memory: true / and asynchronous: true)
ReactiveSequence                         sequence (memory: false)
SequenceWithMemory (SequenceStar)        sequence (memory: true, restart_on_failure: false)
Fallback / AsyncFallback                 selector (memory: true / and asynchronous: true)
ReactiveFallback                         selector (memory: false)
Parallel (success_count, failure_count)  parallel: policy all (-1, 1), one (1, 1), else count
ParallelAll (max_failures)               parallel_all (max_failures)
IfThenElse, WhileDoElse                  if_then_else, while_do_else
Switch2..Switch6 (variable, case_1..)    switch (variable, cases: [...])
Inverter, ForceSuccess, ForceFailure     inverter, force_success, force_failure
RetryUntilSuccessful (num_attempts)      retry (times)
Repeat (num_cycles)                      repeat (times)
KeepRunningUntilFailure                  keep_running_until_failure
RunOnce (then_skip)                      run_once (then_skip)
Precondition (if, else)                  precondition (if: script, else: success / failure / running / skipped)
LoopInt/Double/String/Bool               loop (queue: a list "1;2;3" of that type or a key, value, if_empty)
  (queue, value, if_empty)
Timeout (msec), Delay (delay_msec)       timeout, delay (seconds = msec / 1000, on the mission clock)
AlwaysSuccess, AlwaysFailure             succeed, fail
Script, ScriptCondition (code)           script, script_condition (code)
UnsetBlackboard (key)                    unset (key)
WasEntryUpdated (entry)                  was_entry_updated (entry)
SkipUnlessUpdated, WaitValueUpdate       skip_unless_updated, wait_value_update (entry)
  (entry)
Sleep (msec)                             wait (seconds)
SetBlackboard (value, output_key)        set (value, output)
SubTree (ports, _autoremap)              subtree (params)
_failureIf _successIf _skipIf _while     conditions (failure_if, success_if, skip_if, while, on_success,
_onSuccess _onFailure _post _onHalted      on_failure, post, on_halted) around the node: scripts
Guard, MissionTimeout, MissionDelay      guard, timeout, delay: ours, declared in the TreeNodesModel
                                         (a timeout or delay given by a tree parameter, in seconds)
GoToLocation, Say, ... (or go_to_location) the skill of that tag
RecoveryNode, PipelineSequence, RoundRobin, Nav2's controls: recovery_node, pipeline, round_robin,
RateController, ... (Nav2's, nav2_catalog)   rate_controller, ...; FollowPath, Spin, ...: skills/nav2

Nodes that have no counterpart here (or are not in BT.CPP 4.8) are refused with why.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from app.trees.btcpp import nav2_catalog
from skills.base import Skill

# BT.CPP control IDs -> (our type, the arguments they fix)
COMPOSITES: dict[str, tuple[str, dict[str, object]]] = {
    "Sequence": ("sequence", {"memory": True}),
    "ReactiveSequence": ("sequence", {"memory": False}),
    "SequenceWithMemory": ("sequence", {"memory": True, "restart_on_failure": False}),
    "SequenceStar": ("sequence", {"memory": True, "restart_on_failure": False}),  # BT.CPP's old name
    "AsyncSequence": ("sequence", {"memory": True, "asynchronous": True}),
    "Fallback": ("selector", {"memory": True}),
    "AsyncFallback": ("selector", {"memory": True, "asynchronous": True}),
    "ReactiveFallback": ("selector", {"memory": False}),
    "IfThenElse": ("if_then_else", {}),
    "WhileDoElse": ("while_do_else", {}),
    "TryCatch": ("try_catch", {}),
    **nav2_catalog.NAV2_COMPOSITES,
}
COMPOSITE_PORTS: dict[str, dict[str, str]] = {  # ID -> {port: our argument}, each optional (BT.CPP's default)
    "TryCatch": {"catch_on_halt": "catch_on_halt"},
    **nav2_catalog.COMPOSITE_PORTS,
}
SWITCHES = {f"Switch{n}": n for n in range(2, 7)}  # (variable, case_1 .. case_n) -> switch (variable, cases)
PARALLEL_ALL_ID = "ParallelAll"
LEAVES = {"Script": ("script", "code"), "ScriptCondition": ("script_condition", "code"),
          "UnsetBlackboard": ("unset", "key"), "WasEntryUpdated": ("was_entry_updated", "entry")}
"""ID -> (our tag, its one port: a script / an entry's name, bare or as a key)"""
ENTRY_PORTS = ("key", "entry")  # the ports above (and SkipUnlessUpdated's) that name an entry, "{k}" or "k"
LOOPS = {"LoopInt": int, "LoopDouble": float, "LoopString": str, "LoopBool": bool}  # -> loop, items of that type


@dataclass(frozen=True)
class Port:
    """A port of a BT.CPP node that becomes one of our arguments: ours = theirs / `per` (msec -> seconds)."""

    ours: str
    per: int = 1
    optional: bool = False  # may be left out: our argument's default is then BT.CPP's (or Nav2's)
    raw: str = ""  # "script": the text as it is; "status": a status word (SUCCESS -> success); "entry": a key


@dataclass(frozen=True)
class Decorator:
    kind: str
    ports: dict[str, Port] = field(default_factory=dict)
    fixed: dict[str, object] = field(default_factory=dict)


DECORATORS: dict[str, Decorator] = {
    "Inverter": Decorator("inverter"),
    "ForceSuccess": Decorator("force_success"),
    "ForceFailure": Decorator("force_failure"),
    "RetryUntilSuccessful": Decorator("retry", {"num_attempts": Port("times")}),
    "Repeat": Decorator("repeat", {"num_cycles": Port("times")}),
    "KeepRunningUntilFailure": Decorator("keep_running_until_failure"),
    "RunOnce": Decorator("run_once", {"then_skip": Port("then_skip", optional=True)}),
    "Precondition": Decorator("precondition", {"if": Port("if", raw="script"),
                                               "else": Port("else", optional=True, raw="status")}),
    "Timeout": Decorator("timeout", {"msec": Port("seconds", 1000)}),
    "Delay": Decorator("delay", {"delay_msec": Port("seconds", 1000)}),
    "SkipUnlessUpdated": Decorator("skip_unless_updated", {"entry": Port("entry", raw="entry")}),
    "WaitValueUpdate": Decorator("wait_value_update", {"entry": Port("entry", raw="entry")}),
    "MissionTimeout": Decorator("timeout", {"seconds": Port("seconds")}),
    "MissionDelay": Decorator("delay", {"seconds": Port("seconds")}),
    **nav2_catalog.nav2_decorators(Decorator, Port),
}

# BT.CPP actions that are skills of ours under another name: ID -> (tag, {their port: our port}, {port: per})
ACTIONS: dict[str, tuple[str, dict[str, str], dict[str, int]]] = {
    "AlwaysSuccess": ("succeed", {}, {}),
    "AlwaysFailure": ("fail", {}, {}),
    "Sleep": ("wait", {"msec": "seconds"}, {"msec": 1000}),
    "SetBlackboard": ("set", {"value": "value", "output_key": "output"}, {}),
}

GUARD_ID = "Guard"
GUARD_PORTS = ("input", "op", "value")
PARALLEL_ID = "Parallel"
SUBTREE_ID = "SubTree"
MAIN_SUFFIX = "_main"  # the main tree that runs a tree with parameters on its defaults (see writer)

REFUSED: dict[str, str] = {
    **{name: "it has no counterpart among our control nodes" for name in (
        "ConsumeQueue", "PopFromQueue", "EntryUpdated")},
    "ManualSelector": "it asks an operator at a terminal which child to run (BT.CPP's ncurses UI, not among "
                      "its built-in nodes); a robot's tree has no terminal to ask at",
}
CONDITIONS = {"_failureIf": "failure_if", "_successIf": "success_if", "_skipIf": "skip_if", "_while": "while",
              "_onSuccess": "on_success", "_onFailure": "on_failure", "_post": "post", "_onHalted": "on_halted"}
"""BT.CPP's pre- and post-condition attributes -> the arguments of our `conditions` decorator around the node."""
IGNORED = ("_description", "_uid", "_fullpath")  # what editors write for themselves


def camel(tag: str) -> str:
    """A skill's BT.CPP ID: go_to_location -> GoToLocation."""
    return "".join(part[:1].upper() + part[1:] for part in tag.split("_"))


def skill_id(tag: str) -> str:
    for bt_id, (ours, _, _) in ACTIONS.items():
        if ours == tag and bt_id.startswith("Always"):
            return bt_id
    return camel(tag)


def skill_by_id(skills: dict[str, type[Skill]]) -> dict[str, type[Skill]]:
    """Skills by every ID a file may use for them: the BT.CPP spelling and our tag."""
    return {**{camel(tag): cls for tag, cls in skills.items()}, **skills}


def known_ids(skills: dict[str, type[Skill]]) -> list[str]:
    return sorted({*COMPOSITES, *DECORATORS, *ACTIONS, *SWITCHES, *LEAVES, *LOOPS, GUARD_ID, PARALLEL_ID,
                   PARALLEL_ALL_ID, SUBTREE_ID, *map(camel, skills)})


CPP_TYPES = {"str": "std::string", "float": "double", "int": "int", "bool": "bool",
             "list[str]": "std::vector<std::string>", "list[float]": "std::vector<double>",
             "list[int]": "std::vector<int>", "list": "std::vector<std::string>"}
FROM_CPP = {"std::string": "str", "string": "str", "double": "float", "float": "float", "int": "int",
            "unsigned": "int", "unsigned int": "int", "long": "int", "int64_t": "int", "uint64_t": "int",
            "int32_t": "int", "uint32_t": "int", "bool": "bool", "std::vector<std::string>": "list",
            "std::vector<double>": "list", "std::vector<int>": "list"}
