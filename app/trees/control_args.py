"""What a control node's arguments must be, checked as a tree loads: each argument's type, choices and
bounds; a parallel's selected children and success/failure counts against its children; a guard's
condition. Problems are reported through the loader's resolver, with the position they were written at."""

from __future__ import annotations

from typing import Any

from app.trees.nodes import REQUIRED, ControlNode
from app.trees.spec import KeyRef, NodeSpec
from app.trees.values import Resolver, Unbound, check_value
from world.diagnostics import nearest
from world.yaml_source import Pos, YMap


def control_args(ctrl: ControlNode, body: YMap, bpos: Pos, r: Resolver) -> dict[str, Any]:
    """The control node's arguments as written, checked, with the defaults of those left out."""
    args: dict[str, Any] = {}
    for arg in ctrl.args:
        if arg.name not in body:
            if arg.default is REQUIRED:
                r.problem(bpos, f"'{ctrl.tag}' needs '{arg.name}' ({arg.doc})")
            elif arg.default is not None:  # None: an optional argument that is absent unless written
                args[arg.name] = arg.default
            continue
        pos = body.where(arg.name)
        value = r.resolve(body[arg.name], pos)
        if arg.script:
            from app.trees.scripts import bind_script

            if (bound := bind_script(value, f"'{arg.name}' of '{ctrl.tag}'", pos, r)) is not None:
                args[arg.name] = bound
            continue
        if arg.output or (arg.wired and isinstance(value, KeyRef)):
            if isinstance(value, KeyRef):
                args[arg.name] = value
            else:
                r.problem(pos, f"'{arg.name}' of '{ctrl.tag}' must be a blackboard key, like '{{{arg.name}}}'")
            continue
        if isinstance(value, KeyRef):
            r.problem(pos, f"'{arg.name}' of '{ctrl.tag}' is fixed when the tree loads: use a literal "
                      "or a parameter, not a blackboard key")
            continue
        ok, value = check_value(value, arg.type, f"'{arg.name}' of '{ctrl.tag}'", pos, r, arg.infinite)
        if not ok:
            continue
        if isinstance(value, Unbound):
            args[arg.name] = value
            continue
        if arg.choices and value not in arg.choices:
            r.problem(pos, f"'{arg.name}' must be one of {', '.join(map(str, arg.choices))}")
        elif arg.minimum is not None and value < arg.minimum and not (arg.forever and value == -1):
            r.problem(pos, f"'{arg.name}' must be at least {arg.minimum}")
        else:
            args[arg.name] = value
    return args


def check_children(ctrl: ControlNode, spec: NodeSpec, body: YMap, bpos: Pos, r: Resolver) -> None:
    """A composite has as many children as it takes (a switch one per case and a default), a parallel's
    `selected` names its children and its counts fit how many it has."""
    low, high = ctrl.children
    written = body.get("children")
    n = len(written) if isinstance(written, list) else len(spec.children)  # a child that failed to load counts
    if not low <= n <= high:
        r.problem(bpos, f"'{ctrl.tag}' takes {low} to {high} children, found {n}")
        return
    if ctrl.tag == "switch" and isinstance(spec.args.get("cases"), list) and len(spec.args["cases"]) + 1 != n:
        r.problem(body.where("cases") if "cases" in body else bpos, f"a switch of {len(spec.args['cases'])} cases "
                  f"takes {len(spec.args['cases']) + 1} children (the last is the default), found {n}")
    if ctrl.tag == "switch" and isinstance(spec.args.get("cases"), list) and not 2 <= len(spec.args["cases"]) <= 6:
        r.problem(body.where("cases") if "cases" in body else bpos, "a switch takes 2 to 6 cases (BT.CPP's "
                  "Switch2 to Switch6)")
    if ctrl.tag == "parallel":
        check_parallel(spec, body, bpos, r)
    if ctrl.tag in ("sequence", "selector") and spec.args.get("asynchronous") and not spec.args.get("memory"):
        r.problem(body.where("asynchronous"), "asynchronous: true needs memory: true (BT.CPP's AsyncSequence and "
                  "AsyncFallback resume at the running child)")


def check_parallel(spec: NodeSpec, body: YMap, bpos: Pos, r: Resolver) -> None:
    """A parallel's `selected` names its children, and its counts fit how many it has."""
    _check_selected(spec, body, bpos, r)
    if spec.args.get("policy") == "count":
        _check_counts(spec, body, bpos, r)


def _check_counts(spec: NodeSpec, body: YMap, bpos: Pos, r: Resolver) -> None:
    from app.trees.decorators import threshold

    n = len(spec.children)
    for arg in ("success_count", "failure_count"):
        count = spec.args.get(arg)
        if isinstance(count, int) and not 1 <= threshold(count, n) <= n:
            r.problem(body.where(arg) if arg in body else bpos, f"{arg} {count} does not fit a parallel of {n} "
                      f"children (1 to {n}, or -1 for all, -2 for all but one, ...)")


def _check_selected(spec: NodeSpec, body: YMap, bpos: Pos, r: Resolver) -> None:
    selected = spec.args.get("selected", [])
    names = [c.name for c in spec.children]
    for item in selected:
        if item not in names:
            r.problem(body.where("selected"), f"selected child '{item}' is not a child of this parallel"
                      f"{nearest(str(item), names)}")
    if spec.args.get("policy") == "selected" and not selected:
        r.problem(bpos, "policy 'selected' needs 'selected: [child names]'")


def guard_condition(cond: dict[str, Any], pos: Pos, r: Resolver) -> dict[str, Any]:
    from skills.basic import COMPARISONS

    for key in cond:
        if key not in ("input", "op", "value"):
            r.problem(pos, f"condition has no key '{key}' (use input, op, value)")
    if not isinstance(cond.get("input"), KeyRef):
        r.problem(pos, "condition needs 'input:' wired to a blackboard key, like '{battery}'")
    op = cond.get("op", "==")
    if not isinstance(op, str) or op not in COMPARISONS:
        r.problem(pos, f"condition op must be one of {' '.join(COMPARISONS)}")
    if "value" not in cond:
        r.problem(pos, "condition needs 'value:'")
    return {"input": cond.get("input"), "op": op, "value": cond.get("value")}
