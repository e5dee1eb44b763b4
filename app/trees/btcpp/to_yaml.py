"""Write the trees of a BT.CPP XML file as YAML tree files: the main tree, the trees it uses, and every
other tree of the file (a file of trees for others to call loses none), each as `ID.yaml`.

The reader's tree data is already in the YAML shape; what is left is to give each attribute's text
the type its port or argument has (so `distance: 2.5`, not `'2.5'`), to point each subtree at the
YAML file its tree becomes (`ID.yaml`, beside the main one), and to keep what the XML says for its
readers:

- XML comments become YAML comments: above the node they were written before, after the last
  entry of the node they end, at the top (or bottom) of the tree's file for those around a tree;
- `_description="..."` of a node becomes a comment above it (`# description: ...`): a node of our
  trees has no `doc` (a tree's doc is `doc:`, which the `<description>` of its SubTree model, or a
  `_description` on its `<BehaviorTree>`, becomes);
- the Action, Condition, Control and Decorator models of `<TreeNodesModel>` for nodes that are not
  ours become a comment block at the top of the main tree's file, each with its ports: a tree file
  has no key for them (the loader refuses unknown keys), and the models of our own skills are
  what `bwi skills` lists, so they are not repeated.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from app.trees.btcpp import catalog
from app.trees.btcpp.reader import XmlTrees
from app.trees.btcpp.xml_source import Element, Pos
from app.trees.btcpp.yaml_comments import Comments, comment_lines
from app.trees.nodes import CONTROL_NODES, SUBTREE_TAG
from app.trees.source import tree_ref
from app.trees.values import KEY_REF, KINDS, PARAM_REF, PARAM_TYPES
from skills.base import skill_types
from skills.ports import TextLiteral, coerce_literal


def _typed(value: Any, data_type: Any) -> Any:
    if isinstance(value, str) and (KEY_REF.fullmatch(value) or PARAM_REF.fullmatch(value)):
        return str(value)  # a key or a parameter, whatever the port's type
    if isinstance(value, TextLiteral):
        ok, converted = coerce_literal(value, data_type)
        return converted if ok else str(value)
    if isinstance(value, dict):
        return {str(k): _typed(v, object) for k, v in value.items()}
    if isinstance(value, list):
        return [_typed(v, object) for v in value]
    return value


def _param_type(word: str) -> Any:
    if word in PARAM_TYPES:
        return PARAM_TYPES[word]
    return list if word == "places" else str if word in KINDS else object


class _Exporter:
    def __init__(self, doc: XmlTrees, file_names: dict[str, str]):
        self.doc = doc
        self.file_names = file_names  # tree ID -> the YAML file it becomes, where not ID.yaml
        self.skills = skill_types()
        self.wanted: list[str] = []
        self.data: dict[str, dict[str, Any]] = {}  # each tree's data, read once
        self.comments = Comments()
        self.elements: dict[Pos, Element] = {}  # the nodes of the tree being written, by where they are
        self.said: set[Pos] = set()  # nodes whose comments are written (a guard from _while wraps its node)

    def file_name(self, tree_id: str) -> str:
        return self.file_names.get(tree_id, f"{tree_id}.yaml")

    def tree_data(self, tree_id: str) -> dict[str, Any]:
        if tree_id not in self.data:
            self.data[tree_id] = self.doc.tree_data(tree_id)[0]
        return self.data[tree_id]

    def tree(self, tree_id: str) -> dict[str, Any]:
        data = self.tree_data(tree_id)
        element = self.doc.trees[tree_id][0]
        self.elements = {el.pos: el for el in element.iter()}
        self.said = set()
        out: dict[str, Any] = {"tree": tree_id}
        if data.get("doc"):
            out["doc"] = data["doc"]
        params = {}
        for name, spec in data["params"].items():
            entry = {"type": spec["type"]}
            if "default" in spec:
                entry["default"] = _typed(spec["default"], _param_type(spec["type"]))
            if spec.get("doc"):
                entry["doc"] = spec["doc"]
            params[name] = entry
        if params:
            out["params"] = params
        out["root"] = self.node(data["root"])
        if element.end_comments:
            out[self.comments.mark(_lines(element.end_comments))] = None
        return out

    def node(self, value: dict[str, Any]) -> dict[str, Any]:
        (kind,) = value.keys()
        body = value[kind]
        el = self.elements.get(getattr(value, "pos", None)) if getattr(value, "pos", None) not in self.said else None
        out = self._node(kind, body)
        if el is None:
            return out
        self.said.add(el.pos)
        before = _lines(el.comments)
        if el.attrs.get("_description", "").strip():
            before += ["description: " + " ".join(el.attrs["_description"].split())]
        if el.end_comments and isinstance(out[kind], dict):
            out[kind][self.comments.mark(_lines(el.end_comments))] = None
        return {self.comments.mark(before): None, **out} if before else out

    def _node(self, kind: str, body: Any) -> dict[str, Any]:
        if kind == SUBTREE_TAG:
            called = str(body["file"]).partition("#")[2]
            if called not in self.wanted:
                self.wanted.append(called)
            types = {n: _param_type(s["type"]) for n, s in self.tree_data(called)["params"].items()}
            out: dict[str, Any] = {k: str(v) for k, v in body.items() if k == "name"}
            out["file"] = self.file_name(called)
            if body.get("params"):
                out["params"] = {k: _typed(v, types.get(k, object)) for k, v in body["params"].items()}
            return {kind: out}
        if kind in CONTROL_NODES:
            types = {a.name: a.type for a in CONTROL_NODES[kind].args}
            out = {}
            for key, item in body.items():
                if key == "children":
                    out[key] = [self.node(child) for child in item]
                elif key == "child":
                    out[key] = self.node(item)
                else:
                    out[key] = _typed(item, types.get(key, object))
            return {kind: out}
        cls = self.skills[kind]
        ports = {**cls.input_ports(), **cls.output_ports()}
        return {kind: {k: _typed(v, ports[k].data_type if k in ports else object) for k, v in body.items()}}


def _lines(comments: list[str]) -> list[str]:
    return [line for text in comments for line in comment_lines(text)]


def _models(doc: XmlTrees) -> list[str]:
    """The comment block for the models of nodes that are not ours (see the module's docstring)."""
    ours = set(doc.by_id) | set(catalog.known_ids(doc.skills))
    models = [m for node_id, m in doc.node_models.items() if node_id not in ours]
    if not models:
        return []
    lines = ["BT.CPP node models of the XML file's <TreeNodesModel> (not nodes of ours):"]
    for model in models:
        described = next((c.text.strip() for c in model.children if c.tag == "description"), "")
        lines.append(f"  {model.tag} {model.attrs['ID']}" + (f": {' '.join(described.split())}" if described else ""))
        for port in (c for c in model.children if c.tag.endswith("_port")):
            direction = port.tag.removesuffix("_port")
            spec = ", ".join(f"{k} {port.attrs[k]}" for k in ("type", "default") if k in port.attrs)
            text = " ".join((port.text or port.attrs.get("description", "")).split())
            lines.append(f"    {direction} {port.attrs.get('name', '?')}" + (f" ({spec})" if spec else "")
                         + (f": {text}" if text else ""))
    return lines


def xml_to_yaml(path: str | Path, main_file: str | None = None) -> dict[str, str]:
    """Every tree of the XML file (`FILE.xml#ID`: with that tree as the main one) as YAML text by file name
    (`ID.yaml`, the main tree's `main_file` when given): the main tree first, then the trees it uses,
    then the file's other trees. Each tree written is checked first: raise LoadError."""
    from app.trees.loader import load_tree

    file, picked = tree_ref(path)
    load_tree(path, placeholders=True)
    doc = XmlTrees(Path(file))
    main = picked or doc.main
    assert main is not None  # load_tree said which trees to pick from
    others = [t for t in doc.order if doc.trees[t][1] == doc.trees[main][1] and t not in (main, doc.wrapper)]
    for tree_id in others:  # checked as it is checked when it is the main tree
        load_tree(f"{file}#{tree_id}", placeholders=True)
    exporter = _Exporter(doc, {main: main_file} if main_file else {})
    exporter.wanted.append(main)
    root = doc.root
    assert root is not None
    around = [c for c in root.children if c.tag != "BehaviorTree"]  # models, includes: their comments go on top
    files: dict[str, str] = {}
    order = [main]
    for tree_id in order:  # grows as subtrees are met, then by the file's other trees
        element = doc.trees[tree_id][0]
        header = _lines(root.comments) + _lines([t for c in around for t in c.comments]) + _models(doc) \
            if tree_id == main else []
        text = exporter.comments.dump(exporter.tree(tree_id), header + _lines(element.comments))
        if tree_id == main and root.end_comments:
            text += "".join(f"# {line}\n" for line in _lines(root.end_comments))
        files[exporter.file_name(tree_id)] = text
        order += [t for t in exporter.wanted if t not in order]
        if tree_id == order[-1]:
            order += [t for t in others if t not in order]
    return files
