"""BT.CPP's own structure check of a file (`VerifyXML` in its src/xml_parsing.cpp), with its reasons.

BT.CPP refuses a whole file, every tree in it whether the main tree calls it or not, when: the
top element is not `<root>`; there are two `<TreeNodesModel>`s; a `<BehaviorTree>` has no ID and
is not the only element of the file, or does not hold exactly one node; an ID (of a tree, a subtree
or a node's element name) is empty, `Root`, or holds one of ` \\t\\n\\r<>&"'/\\:*?|.` (letters
beyond ASCII are names like any other); a tree takes the ID of a registered node; a `<SubTree>`,
an action or a condition has children; a decorator does not have exactly one; a control node
has none (`TryCatch`: fewer than two); the nesting is deeper than 256. Nodes it does not know are
left to the reader, which says so with the nearest known ID (BT.CPP needs them registered).

In `<TreeNodesModel>`, a SubTree model needs an ID, and each of its ports a name BT.CPP takes for a port
(not empty, not starting with a digit, none of the characters above, not a reserved attribute such
as `ID` or `_while`).

Each problem is reported where BT.CPP reports it (the element's line), with its reason.
"""

from __future__ import annotations

from collections.abc import Callable

from app.trees.btcpp.xml_source import Element, Pos

CONTROL, DECORATOR, LEAF = "control", "decorator", "leaf"
# BT.CPP 4's built-in nodes (src/bt_factory.cpp) and what each is, for the child counts
BUILTIN: dict[str, str] = {
    **{name: CONTROL for name in (
        "Fallback", "AsyncFallback", "Sequence", "AsyncSequence", "SequenceWithMemory", "Parallel", "ParallelAll",
        "ReactiveSequence", "ReactiveFallback", "IfThenElse", "WhileDoElse", "TryCatch", "Switch2", "Switch3",
        "Switch4", "Switch5", "Switch6")},
    **{name: DECORATOR for name in (
        "Inverter", "RetryUntilSuccessful", "KeepRunningUntilFailure", "Repeat", "Timeout", "Delay", "RunOnce",
        "ForceSuccess", "ForceFailure", "Precondition", "LoopInt", "LoopBool", "LoopDouble", "LoopString",
        "SkipUnlessUpdated", "WaitValueUpdate")},
    **{name: LEAF for name in (
        "AlwaysSuccess", "AlwaysFailure", "Script", "ScriptCondition", "SetBlackboard", "Sleep", "UnsetBlackboard",
        "WasEntryUpdated")},
}
EXPLICIT = ("Action", "Condition", "Control", "Decorator", "SubTree")
FORBIDDEN = set(" \t\n\r<>&\"'/\\:*?|.")
MAX_DEPTH = 256
RESERVED = ("ID", "name", "_autoremap", "_failureIf", "_successIf", "_skipIf", "_while", "_onHalted", "_onFailure",
            "_onSuccess", "_post")
PORT_TAGS = ("input_port", "output_port", "inout_port")


def bad_model_name(name: str) -> str | None:
    """Why BT.CPP refuses `name` as a node type or tree ID, or None (its validateModelName)."""
    if not name:
        return "Model/Node type name cannot be empty"
    if name in ("Root", "root"):
        return "'Root' is a reserved name and cannot be used as a node type"
    for c in name:
        if c in FORBIDDEN or ord(c) < 32 or ord(c) == 127:
            shown = f"control character (ASCII {ord(c)})" if ord(c) < 32 or ord(c) == 127 else f"'{c}'"
            return f"Model name '{name}' contains forbidden character {shown}"
    return None


def bad_port_name(name: str) -> str | None:
    """Why BT.CPP refuses `name` as the name of a SubTree model's port, or None (its validatePortName)."""
    if not name:
        return "Port name cannot be empty"
    if "0" <= name[0] <= "9":  # std::isdigit on the first byte: an ASCII digit, not '²' or '٣'
        return f"Port name '{name}' cannot start with a digit"
    why = bad_model_name(name)
    if why and "forbidden" in why:
        return why.replace("Model name", "Port name", 1)
    if name in RESERVED:
        return f"Port name '{name}' is a reserved attribute name"
    return None


def verify(root: Element, file: str, registered: dict[str, str], declared: set[str],
           problem: Callable[[str, Pos, str], None]) -> None:
    """Report every problem BT.CPP's check finds in the document `root` of `file`. `registered`: the
    nodes besides BT.CPP's own that are known (ID -> control, decorator or leaf); `declared`: those of
    them a tree must not take the ID of. (Our skills are not among them: a file written for BT.CPP
    cannot know their names, and a <SubTree ID="Check"/> is a subtree here all the same.)"""
    if root.tag != "root":
        problem(file, root.pos, "The XML must have a root node called <root>")
        return
    known = {**BUILTIN, **registered}
    taken = {*BUILTIN, *declared}
    models = [c for c in root.children if c.tag == "TreeNodesModel"]
    for extra in models[1:]:
        problem(file, extra.pos, "Only a single node <TreeNodesModel> is supported")
    for child in root.children if models else []:  # BT.CPP looks at <root>'s own children here
        if child.tag in EXPLICIT and not child.attrs.get("ID"):
            problem(file, child.pos, "The attribute [ID] is mandatory")
    for model in (m for models_root in models for m in models_root.children if m.tag == "SubTree"):
        _subtree_model(model, file, problem)
    for child in root.children:
        if child.tag == "BehaviorTree":
            _tree(child, file, len(root.children), known, taken, problem)


def _subtree_model(model: Element, file: str, problem: Callable[[str, Pos, str], None]) -> None:
    if "ID" not in model.attrs:
        problem(file, model.pos, "Missing attribute 'ID' in SubTree element within TreeNodesModel")
    for port in (c for c in model.children if c.tag in PORT_TAGS):
        if "name" not in port.attrs:
            problem(file, port.pos, "Missing attribute [name] in port (SubTree model)")
        elif why := bad_port_name(port.attrs["name"]):
            problem(file, port.where("name"), why)


def _tree(tree: Element, file: str, siblings: int, known: dict[str, str], taken: set[str],
          problem: Callable[[str, Pos, str], None]) -> None:
    tree_id = tree.attrs.get("ID", "")
    if not tree_id and siblings > 1:
        problem(file, tree.pos, "The tag <BehaviorTree> must have the attribute [ID] (only a file that holds "
                "nothing else may leave it out)")
    if tree_id and (why := bad_model_name(tree_id)):
        problem(file, tree.where("ID"), why)
    if tree_id in taken:
        problem(file, tree.where("ID"), "The attribute [ID] of tag <BehaviorTree> must not use the name of a "
                f"registered Node ('{tree_id}')")
    if len(tree.children) != 1:
        problem(file, tree.pos, f"The tag <BehaviorTree> with ID '{tree_id}' must have exactly 1 child "
                f"(it has {len(tree.children)})")
    stack = [(child, 1) for child in reversed(tree.children)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            problem(file, node.pos, f"Maximum XML nesting depth exceeded (limit: {MAX_DEPTH}). The XML is too "
                    "deeply nested.")
            return
        _node(node, file, known, taken, problem)
        stack.extend((child, depth + 1) for child in reversed(node.children))


def _node(node: Element, file: str, known: dict[str, str], taken: set[str],
          problem: Callable[[str, Pos, str], None]) -> None:
    name, node_id, count = node.tag, node.attrs.get("ID", ""), len(node.children)
    if name in EXPLICIT and not node_id:
        problem(file, node.pos, f"The tag <{name}> must have the attribute [ID]")
        return
    if name == "SubTree":
        if count:
            problem(file, node.pos, f"<SubTree> with ID '{node_id}' should not have any child")
        if why := bad_model_name(node_id):
            problem(file, node.where("ID"), why)
        elif node_id in taken:
            problem(file, node.where("ID"), "The attribute [ID] of tag <SubTree> must not use the name of a "
                    f"registered Node ('{node_id}')")
        return
    if name not in EXPLICIT and (why := bad_model_name(name)):
        problem(file, node.pos, why)
        return
    lookup = node_id if name in EXPLICIT else name
    kind = known.get(lookup)
    if kind == DECORATOR and count != 1:
        problem(file, node.pos, f"The node '{lookup}' must have exactly 1 child (it has {count})")
    elif kind == CONTROL and count == 0:
        problem(file, node.pos, f"The node '{lookup}' must have 1 or more children")
    elif kind == CONTROL and lookup == "TryCatch" and count < 2:
        problem(file, node.pos, "The node 'TryCatch' must have at least 2 children")
    elif kind == LEAF and count:
        problem(file, node.pos, f"The node '{lookup}' must not have any child (it has {count})")
