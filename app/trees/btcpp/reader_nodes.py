"""One XML node -> one node of our tree data (see `reader` for the file and `catalog` for the table)."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

from app.trees.btcpp import catalog, nav2_catalog, suggest
from app.trees.btcpp.xml_source import Element, Pos
from app.trees.nodes import NAME_KEY
from app.trees.source import ylist, ymap
from skills.ports import TextLiteral, coerce_literal
from world.diagnostics import nearest
from world.yaml_source import YMap

if TYPE_CHECKING:
    from app.trees.btcpp.reader import XmlTrees

WHOLE_KEY_TEXT = re.compile(r"\{@?[^{}\s]+\}")  # a blackboard key, as BT.CPP's isBlackboardPointer
EXPLICIT = ("Action", "Condition", "Control", "Decorator", "SubTree")  # <Action ID="Say"/>, the v3 spelling


def convert_node(doc: "XmlTrees", el: Element, file: str, params: dict[str, Any]) -> YMap | None:
    """The node `el` as tree data, inside a `conditions` decorator when it has BT.CPP's pre- or post-conditions
    (`_skipIf`, `_while`, `_onSuccess`, ...); None (reported) when it cannot be read."""
    attrs = dict(el.attrs)
    node_id = attrs.pop("ID", "") if el.tag in EXPLICIT else el.tag
    if el.tag in EXPLICIT and not node_id:
        doc.problem(file, el.pos, f"<{el.tag}> needs ID=\"...\"")
        return None
    if el.tag == catalog.SUBTREE_ID:
        node_id = catalog.SUBTREE_ID
    node_id = nav2_catalog.nav2_id(node_id, attrs)
    conditions = []
    for attr in [a for a in attrs if a.startswith("_") and a != "_autoremap"]:
        text = attrs.pop(attr)
        if attr in catalog.CONDITIONS:
            conditions.append((catalog.CONDITIONS[attr], text, el.where(attr)))
        elif attr not in catalog.IGNORED:  # BT.CPP keeps it as an attribute that is no port, for the node to read
            doc.warn(file, el.where(attr), f"attribute '{attr}' is no port and means nothing here: ignored"
                     f"{nearest(attr, [*catalog.CONDITIONS, '_autoremap'])}")
    node = _convert(doc, el, node_id, attrs, file, params)
    if node is None or not conditions:
        return node
    return ymap(el.pos, [("conditions", ymap(el.pos, [*conditions, ("child", node, el.pos)]), el.pos)])


def _convert(doc: "XmlTrees", el: Element, node_id: str, attrs: dict[str, str], file: str,
             params: dict[str, Any]) -> YMap | None:
    name = attrs.pop(NAME_KEY, "").strip()
    head = [(NAME_KEY, "_".join(name.split()), el.where(NAME_KEY))] if name else []
    if node_id in catalog.REFUSED:
        doc.problem(file, el.pos, f"unknown node ID '{node_id}': {catalog.REFUSED[node_id]}")
        return None
    kids = [(doc.node(c, file, params), c.pos) for c in el.children]
    if any(k is None for k, _ in kids):
        return None
    if node_id in catalog.COMPOSITES or node_id in (catalog.PARALLEL_ID, catalog.PARALLEL_ALL_ID, *catalog.SWITCHES):
        if node_id == catalog.PARALLEL_ID:
            kind, fixed = "parallel", _parallel(doc, el, attrs, len(kids), file)
            if fixed is None:
                return None
        elif node_id in catalog.SWITCHES or node_id == catalog.PARALLEL_ALL_ID:
            kind, fixed = _switch(doc, el, node_id, attrs, file, params)
        else:
            kind, fixed = catalog.COMPOSITES[node_id]
            if kind in ("if_then_else", "while_do_else") and len(kids) not in (2, 3):
                doc.warn(file, el.pos, f"{node_id} takes 2 or 3 children, found {len(kids)}: BT.CPP loads it, "
                         "and its first tick fails (so does ours)")
            fixed = {**fixed, **_composite_ports(doc, el, node_id, attrs, len(kids), file, params)}
        body = head + [(k, v, el.pos) for k, v in fixed.items()] + [("children", ylist(el.pos, kids), el.pos)]
        return ymap(el.pos, [(kind, ymap(el.pos, body), el.pos)])
    if node_id in catalog.DECORATORS or node_id == catalog.GUARD_ID:
        if len(kids) != 1:
            doc.problem(file, el.pos, f"{node_id} decorates one node, found {len(kids)}")
            return None
        if node_id == catalog.GUARD_ID:
            _no_ports(doc, el, node_id, attrs, catalog.GUARD_PORTS, file)
            cond = [(p, _guard_value(doc, p, attrs[p], params), el.where(p)) for p in catalog.GUARD_PORTS if p in attrs]
            body = head + [("condition", ymap(el.pos, cond), el.pos)]
            kind = "guard"
        else:
            dec = catalog.DECORATORS[node_id]
            _no_ports(doc, el, node_id, attrs, tuple(dec.ports), file)
            body = head + [(k, v, el.pos) for k, v in dec.fixed.items()]
            for port, spec in dec.ports.items():
                if port not in attrs and spec.optional:
                    continue
                if port not in attrs:
                    doc.problem(file, el.pos, f"{node_id} needs {port}=\"...\"")
                    return None
                if spec.raw == "entry":
                    body.append((spec.ours, _entry(doc, attrs[port], params), el.where(port)))
                    continue
                if spec.raw:
                    body.append((spec.ours, _raw(doc, spec.raw, attrs[port], el.where(port), file), el.where(port)))
                    continue
                value = _scaled(doc, node_id, port, attrs[port], spec.per, el.where(port), file, params)
                body.append((spec.ours, value, el.where(port)))
            kind = dec.kind
        return ymap(el.pos, [(kind, ymap(el.pos, body + [("child", kids[0][0], kids[0][1])]), el.pos)])
    if node_id in catalog.LOOPS:
        if len(kids) != 1:
            doc.problem(file, el.pos, f"{node_id} decorates one node, found {len(kids)}")
            return None
        body = _loop(doc, el, node_id, attrs, file, params)
        return None if body is None else ymap(el.pos, [("loop", ymap(el.pos, head + body + [
            ("child", kids[0][0], kids[0][1])]), el.pos)])
    if node_id in catalog.LEAVES and not kids:
        tag, port = catalog.LEAVES[node_id]
        _no_ports(doc, el, node_id, attrs, (port,), file)
        if port not in attrs:
            doc.problem(file, el.pos, f"{node_id} needs {port}=\"...\"")
            return None
        text = attrs[port]
        if port in catalog.ENTRY_PORTS:
            text = _entry(doc, text, params)
        body = head + [(port, text, el.where(port))]
        return ymap(el.pos, [(tag, ymap(el.pos, body), el.pos)])
    if kids:
        leaf = node_id in doc.by_id or node_id in catalog.ACTIONS or node_id in catalog.LEAVES or \
            node_id == catalog.SUBTREE_ID
        doc.problem(file, el.pos, f"{node_id} is a leaf and has no children" if leaf else
                    f"unknown node ID '{node_id}'{_suggest(doc, node_id, attrs)}")
        return None
    if node_id == catalog.SUBTREE_ID:
        return _subtree(doc, el, attrs, head, file, params)
    if node_id in catalog.ACTIONS:
        tag, renamed, pers = catalog.ACTIONS[node_id]
        _no_ports(doc, el, node_id, attrs, tuple(renamed), file)
        if node_id == "SetBlackboard" and "{" not in attrs.get("output_key", "{"):
            attrs["output_key"] = "{" + attrs["output_key"].strip() + "}"  # BT.CPP takes the entry's bare name too
        body = head + [(renamed[p], _scaled(doc, node_id, p, t, pers.get(p, 1), el.where(p), file, params),
                        el.where(p)) for p, t in attrs.items() if p in renamed]
        return ymap(el.pos, [(tag, ymap(el.pos, body), el.pos)])
    if node_id in doc.by_id:
        tag = doc.by_id[node_id].TAG
        body = head + [(port, doc.value(text, params), el.where(port)) for port, text in attrs.items()]
        return ymap(el.pos, [(tag, ymap(el.pos, body), el.pos)])
    doc.problem(file, el.pos, f"unknown node ID '{node_id}'{_suggest(doc, node_id, attrs)}")
    return None


def _entry(doc: "XmlTrees", text: str, params: dict[str, Any]) -> Any:
    """A port that names an entry, bare (BT.CPP takes that) or as a key, as the key."""
    return doc.value(text if WHOLE_KEY_TEXT.fullmatch(text.strip()) else "{" + text.strip() + "}", params)


def _suggest(doc: "XmlTrees", node_id: str, attrs: dict[str, str]) -> str:
    """Known nodes like the unknown `node_id` by meaning and ports (suggest.py), as 'did you mean'."""
    return suggest.did_you_mean(node_id, attrs, suggest.known_nodes(doc.skills))


def _composite_ports(doc: "XmlTrees", el: Element, node_id: str, attrs: dict[str, str], children: int, file: str,
                     params: dict[str, Any]) -> dict[str, Any]:
    """The arguments a composite's ports give (Nav2's RecoveryNode and RoundRobin have some)."""
    ports = catalog.COMPOSITE_PORTS.get(node_id, {})
    _no_ports(doc, el, node_id, attrs, tuple(ports), file)
    if node_id in nav2_catalog.CHILDREN and children != nav2_catalog.CHILDREN[node_id]:
        doc.problem(file, el.pos, f"{node_id} must have {nav2_catalog.CHILDREN[node_id]} children, found {children}")
    return {ours: doc.value(attrs[port], params) for port, ours in ports.items() if port in attrs}


def _no_ports(doc: "XmlTrees", el: Element, node_id: str, attrs: dict[str, str], allowed: tuple[str, ...],
              file: str) -> None:
    for attr in attrs:
        if attr not in allowed:
            hint = nearest(attr, allowed) or (f"; it has {', '.join(allowed)}" if allowed else "; it has none")
            doc.problem(file, el.where(attr), f"{node_id} has no port '{attr}'{hint}")


def _literal(text: str, data_type: type) -> tuple[bool, Any]:
    return coerce_literal(TextLiteral(text), data_type)


def _scaled(doc: "XmlTrees", node_id: str, port: str, text: str, per: int, pos: Pos, file: str,
            params: dict[str, Any]) -> Any:
    value = doc.value(text, params)
    if per == 1:
        return value
    ok, number = _literal(text, float)
    if not ok:
        doc.problem(file, pos, f"{port} of {node_id} must be a number of milliseconds here (a parameter or key "
                    "would carry milliseconds where our trees count seconds: use MissionTimeout / MissionDelay / "
                    "Wait with seconds=\"{key}\")")
        return value
    return number / per


def _parallel(doc: "XmlTrees", el: Element, attrs: dict[str, str], children: int, file: str) -> dict | None:
    """Our policies all and one where the counts say that, else policy count with BT.CPP's counts."""
    from app.trees.decorators import threshold

    _no_ports(doc, el, "Parallel", attrs, ("success_count", "failure_count"), file)
    counts = {}
    for port, default in (("success_count", -1), ("failure_count", 1)):
        ok, value = _literal(attrs.get(port, str(default)), int)
        if not ok:
            doc.problem(file, el.where(port), f"{port} of Parallel must be a whole number (a literal)")
            return None
        counts[port] = value
    success, failure = (threshold(counts[p], children) for p in ("success_count", "failure_count"))
    # a negative success_count counts skipped children as successes, a positive one does not: "all" is -1's
    if failure == 1 and counts["success_count"] == 1:
        return {"policy": "one"}
    if failure == 1 and counts["success_count"] < 0 and success == children:
        return {"policy": "all"}
    return {"policy": "count", **counts}


def _guard_value(doc: "XmlTrees", port: str, text: str, params: dict[str, Any]) -> Any:
    if port == "value":
        return _literal(text, object)[1]
    return doc.value(text, params) if port == "input" else text


def _raw(doc: "XmlTrees", raw: str, text: str, pos: Pos, file: str) -> Any:
    """A script as written, or a status word as ours (SUCCESS -> success)."""
    if raw == "script":
        return text
    word = text.strip().lower()
    if word not in ("success", "failure", "running", "skipped"):
        doc.problem(file, pos, f"'{text}' is not a status (SUCCESS, FAILURE, RUNNING or SKIPPED)")
    return word


def _switch(doc: "XmlTrees", el: Element, node_id: str, attrs: dict[str, str], file: str,
            params: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """SwitchN's variable and case_1 .. case_N as switch (variable, cases); ParallelAll's max_failures."""
    if node_id == catalog.PARALLEL_ALL_ID:
        _no_ports(doc, el, node_id, attrs, ("max_failures",), file)
        ok, count = _literal(attrs.get("max_failures", "1"), int)
        if not ok:
            doc.problem(file, el.where("max_failures"), "max_failures of ParallelAll must be a whole number")
        return "parallel_all", {"max_failures": count if ok else 1}
    n = catalog.SWITCHES[node_id]
    cases = tuple(f"case_{i}" for i in range(1, n + 1))
    _no_ports(doc, el, node_id, attrs, ("variable", *cases), file)
    for port in ("variable", *cases):
        if port not in attrs:
            doc.problem(file, el.pos, f"{node_id} needs {port}=\"...\"")
    values = [(doc.value(attrs.get(c, ""), params), el.where(c)) for c in cases]
    return "switch", {"variable": doc.value(attrs.get("variable", ""), params), "cases": ylist(el.pos, values)}


def _loop(doc: "XmlTrees", el: Element, node_id: str, attrs: dict[str, str], file: str,
          params: dict[str, Any]) -> list | None:
    """LoopInt / LoopDouble / LoopString / LoopBool: a queue written "1;2;3" becomes the list of that type."""
    _no_ports(doc, el, node_id, attrs, ("queue", "value", "if_empty"), file)
    for port in ("queue", "value"):
        if port not in attrs:
            doc.problem(file, el.pos, f"{node_id} needs {port}=\"...\"")
            return None
    item_type = catalog.LOOPS[node_id]
    text = attrs["queue"]
    queue: Any = doc.value(text, params)
    if not WHOLE_KEY_TEXT.fullmatch(text.strip()):  # a literal queue: its items
        items = []
        for part in [p for p in text.split(";") if p.strip() or item_type is str]:
            ok, item = _literal(part.strip() if item_type is not str else part, item_type)
            if not ok:
                doc.problem(file, el.where("queue"), f"'{part}' in the queue of {node_id} is not a "
                            f"{item_type.__name__}")
                return None
            items.append((item, el.where("queue")))
        queue = ylist(el.where("queue"), items)
    body = [("queue", queue, el.where("queue")), ("value", doc.value(attrs["value"], params), el.where("value"))]
    if "if_empty" in attrs:
        body.append(("if_empty", _raw(doc, "status", attrs["if_empty"], el.where("if_empty"), file),
                     el.where("if_empty")))
    return body


def _model_defaults(doc: "XmlTrees", el: Element, inner: dict[str, Any], named: set[str],
                    params: dict[str, Any]) -> list:
    """What BT.CPP takes from the SubTree's model for a port the call leaves out: a default `{key}` remaps it
    to the caller's key (typed or not); a literal default is the parameter's default, and a port without
    one is a parameter the loader asks for."""
    out = []
    for port, model in inner.items():
        default = model.attrs.get("default", "") if model is not None else ""
        if port not in named and WHOLE_KEY_TEXT.fullmatch(default.strip()):
            out.append((port, doc.value(default.strip(), params), el.pos))
    return out


def _subtree(doc: "XmlTrees", el: Element, attrs: dict[str, str], head: list, file: str,
             params: dict[str, Any]) -> YMap | None:
    called = attrs.pop("ID", "") or el.attrs.get("ID", "")
    if called not in doc.trees:
        doc.problem(file, el.where("ID"), f"SubTree ID '{called}' names no tree{nearest(called, doc.trees)}")
        return None
    autoremap = attrs.pop("_autoremap", "false")
    ok, autoremap_on = _literal(autoremap, bool)
    if not ok:
        doc.problem(file, el.where("_autoremap"), "_autoremap must be true or false")
    inner = doc.params(called)
    given = []
    for port, text in attrs.items():
        if text == "" and getattr(inner.get(port), "attrs", {}).get("default") == "":
            continue  # '' passed for a default of '', which BT.CPP cannot give (see writer)
        given.append((port, doc.value("{" + port + "}" if text.strip() == "{=}" else text, params), el.where(port)))
    named = {port for port, _, _ in given}
    if ok and autoremap_on:  # BT.CPP: every entry the caller has; the model's defaults do not apply
        given += [(port, doc.value("{" + port + "}", params), el.pos) for port in inner if port not in named]
    else:
        given += _model_defaults(doc, el, inner, named, params)
    body = head + [("file", f"{doc.path}#{called}", el.where("ID")), ("params", ymap(el.pos, given), el.pos)]
    return ymap(el.pos, [("subtree", ymap(el.pos, body), el.pos)])
