"""Load tree files (`trees/*.yaml`) into checked `TreeSpec`s, reporting every problem at once.

A tree file:

    tree: square                 # optional name (default: the file's stem)
    doc: Drive a square.
    params: {side: 1.0}          # name: default, or name: {type, default, doc}
    root:                        # one node: a mapping with one key, its type
      sequence:
        children:
          - drive: {distance: "${side}"}
          - turn: {degrees: 90}

Ports and arguments take literals, parameters (`${side}`) or blackboard keys (`{key}`,
relative to the subtree's namespace, or `{/absolute}`).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

from app.trees.control_args import check_children, control_args, guard_condition
from app.trees.nodes import CONTROL_NODES, NAME_KEY, SUBTREE_TAG, ControlNode
from app.trees.source import display_path, is_xml, tree_ref
from app.trees.spec import KeyRef, NodeSpec, Source, TreeSpec
from app.trees.values import KEY_REF, Names, Resolver, Unbound, absolute_key, bind_params, check_value, declare_params
from skills.base import Skill, skill_types
from world.diagnostics import Diagnostics, LoadError, closest, nearest
from world.yaml_source import Pos, YList, YMap, load_yaml, parse_yaml

TREE_KEYS = ("tree", "doc", "params", "root")
if TYPE_CHECKING:
    from app.trees.btcpp.reader import XmlTrees

NAME_PATTERN = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_\-]*")


def node_types() -> list[str]:
    return sorted([*CONTROL_NODES, SUBTREE_TAG, *skill_types()])


class TreeLoader:
    """Walks tree files, following `subtree` includes, and collects diagnostics as it goes."""

    def __init__(self, placeholders: bool = False) -> None:
        self.placeholders = placeholders  # check a tree on its own: required params need no value
        self.names: Names | None = None  # the building's names, when loading for a mission
        self.diagnostics = Diagnostics()
        self.skills = skill_types()
        self.stack: list[Path] = []
        self.xml: dict[Path, XmlTrees] = {}

    # -- files -------------------------------------------------------------------------

    def load_file(self, path: Path, params: dict[str, Any], params_pos: dict[str, Pos],
                  where: tuple[str, Pos] | None, namespace: str, path_prefix: str,
                  name: str | None = None, caller: Resolver | None = None) -> TreeSpec | None:
        file, tree_id = tree_ref(path)  # file.xml#ID: one tree of a BT.CPP file
        try:
            if is_xml(file):
                data, shown = self._xml(Path(file), where).tree_data(tree_id or None, where)
            else:
                data, shown = load_yaml(path, referenced_from=where), display_path(path)
        except LoadError as exc:
            self.diagnostics.items.extend(exc.diagnostics)
            return None
        return self.load_data(data, shown, params, params_pos, where, namespace, path_prefix, name, caller)

    def _xml(self, path: Path, where: tuple[str, Pos] | None) -> XmlTrees:
        """The BT.CPP file's trees, read once however many of its subtrees the tree calls."""
        from app.trees.btcpp.reader import XmlTrees

        key = path.resolve()
        if key not in self.xml:
            trees = XmlTrees(path, where)
            if trees.diagnostics:  # reported where this call named it; another call may name it elsewhere
                return trees
            self.xml[key] = trees
        return self.xml[key]

    def load_data(self, data: Any, file: str, params: dict[str, Any], params_pos: dict[str, Pos],
                  where: tuple[str, Pos] | None, namespace: str, path_prefix: str,
                  name: str | None = None, caller: Resolver | None = None) -> TreeSpec | None:
        if not isinstance(data, YMap):
            self.diagnostics.add(file, *getattr(data, "pos", (1, 1)),
                                 "a tree file is a mapping with 'root:' (and optional tree, doc, params)")
            return None
        for key in data:
            if key not in TREE_KEYS:
                self.diagnostics.add(file, *data.key_pos[key],
                                     f"unknown key '{key}' in tree file{nearest(str(key), TREE_KEYS)}")
        tree_name = data.get("tree", Path(file).stem)
        if not isinstance(tree_name, str):
            self.diagnostics.add(file, *data.where("tree"), "tree: must be a name")
            tree_name = Path(file).stem
        declared = declare_params(data.get("params"), file, self.diagnostics)
        call_site = caller or Resolver(file, {}, namespace, self.diagnostics)
        call_pos = where[1] if where else data.pos
        env = bind_params(declared, params, params_pos, call_site, call_pos, tree_name,
                          placeholders=self.placeholders and caller is None, names=self.names)
        for param in declared.values():  # a default written as a key, '{visits}', is a key of this tree's own
            if param.name not in params and isinstance(param.default, str) and KEY_REF.fullmatch(param.default):
                env[param.name] = KeyRef(absolute_key(namespace, param.default[1:-1]))
        if "root" not in data:
            self.diagnostics.add(file, *data.pos, "tree file has no 'root:' node")
            return None
        resolver = Resolver(file, env, namespace, self.diagnostics)
        top_name = name or (tree_name if not path_prefix and NAME_PATTERN.fullmatch(tree_name) else None)
        root = self.node(data["root"], data.where("root"), resolver, path_prefix, name_hint=top_name)
        if root is None:
            return None
        doc = data.get("doc", "")
        return TreeSpec(tree_name, doc if isinstance(doc, str) else "", declared, root, file)

    # -- nodes -------------------------------------------------------------------------

    def node(self, value: Any, pos: Pos, r: Resolver, parent_path: str,
             name_hint: str | None = None, taken: set[str] | None = None) -> NodeSpec | None:
        if not isinstance(value, YMap) or len(value) != 1:
            r.problem(getattr(value, "pos", pos), "a node is a mapping with one key, its type "
                      "(e.g. 'sequence:' or 'wait:'); found "
                      + (f"{len(value)} keys" if isinstance(value, dict) else type(value).__name__))
            return None
        (kind,) = value.keys()
        body = value[kind]
        kpos, bpos = value.key_pos[kind], value.where(kind)
        if not isinstance(kind, str):
            r.problem(kpos, f"node type must be a name, found {kind!r}")
            return None
        if kind in CONTROL_NODES:
            return self.control(CONTROL_NODES[kind], body, kpos, bpos, r, parent_path, name_hint, taken)
        if kind == SUBTREE_TAG:
            return self.subtree(body, kpos, bpos, r, parent_path, taken)
        if kind in self.skills:
            return self.skill(self.skills[kind], body, kpos, r, parent_path, name_hint, taken)
        r.problem(kpos, f"unknown node type '{kind}'{nearest(kind, node_types())}")
        return self.misspelt(kind, body, kpos, bpos, r, parent_path, name_hint, taken)

    def misspelt(self, kind: str, body: Any, kpos: Pos, bpos: Pos, r: Resolver, parent_path: str,
                 name_hint: str | None, taken: set[str] | None) -> NodeSpec | None:
        """Check what is beneath a node of unknown type, so that one misspelt word does not hide every
        other problem of the file: as the nearest type's body when that is a control node, or a skill
        and the body has no children; else its children, if it has any. The tree is refused anyway."""
        guess = next(iter(closest(kind, node_types(), 1)), None)
        if guess in CONTROL_NODES:
            return self.control(CONTROL_NODES[guess], body, kpos, bpos, r, parent_path, name_hint, taken)
        children = body if isinstance(body, YList) else body.get("children") if isinstance(body, YMap) else None
        child = body.get("child") if isinstance(body, YMap) else None
        if children is None and child is None:
            if guess in self.skills:
                return self.skill(self.skills[guess], body, kpos, r, parent_path, name_hint, taken)
            return None
        path = f"{parent_path}/{kind}" if parent_path else kind
        names: set[str] = set()
        for i, each in enumerate(children if isinstance(children, YList) else []):
            self.node(each, children.where(i), r, path, taken=names)
        if child is not None:
            self.node(child, body.where("child"), r, path, taken=names)
        return None

    def _name(self, body: Any, default: str, r: Resolver, taken: set[str] | None) -> str:
        name = default
        if isinstance(body, YMap) and NAME_KEY in body:
            given = r.resolve(body[NAME_KEY], body.where(NAME_KEY))
            if isinstance(given, Unbound):
                pass  # already reported where the parameter went wrong
            elif isinstance(given, str) and NAME_PATTERN.fullmatch(given):
                if taken is not None and given in taken:
                    r.problem(body.where(NAME_KEY), f"two siblings are named '{given}'")
                name = given
            else:
                r.problem(body.where(NAME_KEY), f"name must be letters, digits, _ or - (got {given!r})")
        elif taken is not None:
            n = 2
            while name in taken:
                name, n = f"{default}_{n}", n + 1
        if taken is not None:
            taken.add(name)
        return name

    def _body_map(self, body: Any, kind: str, pos: Pos, r: Resolver) -> YMap:
        if body is None:
            return YMap()
        if isinstance(body, YMap):
            return body
        r.problem(pos, f"'{kind}' takes a mapping of its arguments")
        return YMap()

    def control(self, ctrl: ControlNode, body: Any, kpos: Pos, bpos: Pos, r: Resolver,
                parent_path: str, name_hint: str | None, taken: set[str] | None) -> NodeSpec | None:
        if ctrl.category == "composite" and isinstance(body, YList):
            wrapped = YMap(children=body)
            wrapped.pos, wrapped.value_pos = body.pos, {"children": body.pos}
            body = wrapped
        body = self._body_map(body, ctrl.tag, bpos, r)
        child_key = {"composite": "children", "decorator": "child"}.get(ctrl.category, NAME_KEY)
        allowed = [a.name for a in ctrl.args] + [NAME_KEY, child_key]
        for key in body:
            if key not in allowed:
                r.problem(body.key_pos[key], f"'{ctrl.tag}' has no argument '{key}'{nearest(str(key), allowed)}")
        name = self._name(body, name_hint or ctrl.tag, r, taken)
        path = f"{parent_path}/{name}" if parent_path else name
        spec = NodeSpec(ctrl.tag, name, path, r.namespace, Source(r.file, *kpos), control_args(ctrl, body, bpos, r))
        if ctrl.category == "composite":
            children = body.get("children")
            if not isinstance(children, YList) or not children:
                r.problem(body.where("children") if "children" in body else kpos,
                          f"'{ctrl.tag}' needs a non-empty list of children")
                return None
            names: set[str] = set()
            for i, child in enumerate(children):
                built = self.node(child, children.where(i), r, path, taken=names)
                if built is not None:
                    spec.children.append(built)
            check_children(ctrl, spec, body, bpos, r)
            if ctrl.tag == "sequence" and spec.args.get("restart_on_failure") is False and not spec.args.get("memory"):
                r.problem(body.where("restart_on_failure"), "restart_on_failure: false needs memory: true (a sequence "
                          "without memory starts at the first child every tick)")
        elif ctrl.category == "decorator":
            if "child" not in body:
                r.problem(kpos, f"'{ctrl.tag}' needs a 'child:' node")
                return None
            built = self.node(body["child"], body.where("child"), r, path, taken=set())
            if built is not None:
                spec.children.append(built)
        if ctrl.tag == "guard" and "condition" in spec.args:
            spec.args["condition"] = guard_condition(spec.args["condition"], body.where("condition"), r)
        return spec

    def skill(self, cls: type[Skill], body: Any, kpos: Pos, r: Resolver, parent_path: str,
              name_hint: str | None, taken: set[str] | None) -> NodeSpec:
        tag = cls.TAG
        body = self._body_map(body, tag, kpos, r)
        inputs, outputs = cls.input_ports(), cls.output_ports()
        allowed = [NAME_KEY, *inputs, *outputs]
        name = self._name(body, name_hint or tag, r, taken)
        path = f"{parent_path}/{name}" if parent_path else name
        ports: dict[str, Any] = {}
        for key in body:
            if key == NAME_KEY:
                continue
            pos = body.where(key)
            if key not in inputs and key not in outputs:
                r.problem(body.key_pos[key], f"skill '{tag}' has no port '{key}'{nearest(str(key), allowed)}")
                continue
            value = r.resolve(body[key], pos)
            if key in outputs:
                if isinstance(value, KeyRef):
                    ports[key] = value
                else:
                    r.problem(pos, f"output port '{key}' of '{tag}' must be wired to a blackboard key, "
                              f"like '{{{key}}}'")
                continue
            ok, value = check_value(value, inputs[key].data_type, f"port '{key}' of '{tag}'", pos, r)
            if ok:
                ports[key] = value
        literals = {k: v for k, v in ports.items() if not isinstance(v, (KeyRef, Unbound))}
        for port, problem in cls.check_literals(literals).items():
            r.problem(body.where(port), f"port '{port}' of '{tag}': {problem}")
        for port, info in inputs.items():
            if port not in body and info.required and not info.has_default:
                r.problem(kpos, f"skill '{tag}' needs port '{port}' ({info.description or 'no description'})")
        return NodeSpec(tag, name, path, r.namespace, Source(r.file, *kpos), ports)

    def subtree(self, body: Any, kpos: Pos, bpos: Pos, r: Resolver, parent_path: str,
                taken: set[str] | None) -> NodeSpec | None:
        body = self._body_map(body, SUBTREE_TAG, bpos, r)
        for key in body:
            if key not in ("file", "params", NAME_KEY):
                r.problem(body.key_pos[key], f"'subtree' has no argument '{key}'"
                          f"{nearest(str(key), ('file', 'params', NAME_KEY))}")
        file = r.resolve(body.get("file"), body.where("file"))
        if not isinstance(file, str) or not file:
            r.problem(body.where("file") if "file" in body else kpos, "'subtree' needs 'file:' (a tree file path)")
            return None
        target = (Path(r.file).resolve().parent / file).resolve()
        if target in self.stack:
            chain = " -> ".join(p.name for p in [*self.stack[self.stack.index(target):], target])
            r.problem(body.where("file"), f"include cycle: {chain}")
            return None
        name = self._name(body, file.partition("#")[2] or Path(file).stem.replace(".", "_"), r, taken)
        path = f"{parent_path}/{name}" if parent_path else name
        raw_params = body.get("params") or YMap()
        if not isinstance(raw_params, YMap):
            r.problem(body.where("params"), "'params' must be a mapping of name: value")
            raw_params = YMap()
        given = {k: r.resolve(v, raw_params.where(k)) for k, v in raw_params.items()}
        namespace = r.namespace.rstrip("/") + "/" + name
        self.stack.append(target)
        try:
            tree = self.load_file(target, given, {k: raw_params.where(k) for k in raw_params},
                                  (r.file, body.where("file")), namespace, path, caller=r)
        finally:
            self.stack.pop()
        if tree is None:
            return None
        # Only the tree's name: the trace (which records it) reads the same wherever the files are.
        return NodeSpec(SUBTREE_TAG, name, path, namespace, Source(r.file, *kpos), {"tree": tree.name}, [tree.root])


def _finish(loader: TreeLoader, tree: TreeSpec | None) -> TreeSpec:
    loader.diagnostics.raise_if_any()
    assert tree is not None
    return tree


def load_tree(path: str | Path, params: dict[str, Any] | None = None, placeholders: bool = False) -> TreeSpec:
    """Load a tree file with parameter values; raise LoadError listing every problem.

    With `placeholders`, required parameters left out are accepted (to check a tree on its own).
    """
    loader = TreeLoader(placeholders)
    target = Path(path).resolve()
    loader.stack.append(target)
    try:
        tree = loader.load_file(Path(path), dict(params or {}), {}, None, "/", "")
    except RecursionError:
        loader.diagnostics.add(str(path), 1, 1, "tree nested too deeply")
        tree = None
    return _finish(loader, tree)


def load_tree_text(text: str, path: str = "<tree>", params: dict[str, Any] | None = None) -> TreeSpec:
    """Load a tree from YAML text (tests, tools). Includes resolve against `path`'s folder."""
    loader = TreeLoader()
    data = parse_yaml(text, path)
    try:
        tree = loader.load_data(data, path, dict(params or {}), {}, None, "/", "")
    except RecursionError:
        loader.diagnostics.add(path, 1, 1, "tree nested too deeply")
        tree = None
    return _finish(loader, tree)
