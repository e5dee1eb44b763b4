"""What BehaviorTree.CPP 4 expects of an XML tree file, checked the way its parser and XSD
(src/xml_parsing.cpp, writeTreeXSD) do: the attributes of <root>, the node models, every node's
ID and attribute names, the children each kind of node has, and the SubTree remappings."""

import xml.etree.ElementTree as ET

CONTROLS = {"Sequence": (), "ReactiveSequence": (), "SequenceWithMemory": (), "Fallback": (),
            "ReactiveFallback": (), "Parallel": ("success_count", "failure_count")}
DECORATORS = {"Inverter": (), "ForceSuccess": (), "ForceFailure": (), "KeepRunningUntilFailure": (),
              "RetryUntilSuccessful": ("num_attempts",), "Repeat": ("num_cycles",), "Timeout": ("msec",),
              "Delay": ("delay_msec",)}
ACTIONS = {"AlwaysSuccess": (), "AlwaysFailure": (), "Sleep": ("msec",), "SetBlackboard": ("value", "output_key")}
COMMON = {"name", "_skipIf", "_failureIf", "_successIf", "_while", "_onSuccess", "_onFailure", "_post", "_onHalted"}


def problems(text: str) -> list[str]:
    """Everything BT.CPP would refuse or Groot2 would flag in the document (empty: none)."""
    out = []
    root = ET.fromstring(text)
    if root.tag != "root" or root.get("BTCPP_format") != "4":
        return ['the document must be <root BTCPP_format="4">']
    out += [f"<root> has no attribute {a}" for a in root.attrib if a not in ("BTCPP_format", "main_tree_to_execute")]
    trees = {t.get("ID"): t for t in root.findall("BehaviorTree")}
    if root.get("main_tree_to_execute") not in trees:
        out.append("main_tree_to_execute names no tree")
    tags = [c.tag for c in root]
    if "TreeNodesModel" in tags and tags.index("TreeNodesModel") != len(tags) - 1:
        out.append("<TreeNodesModel> comes after the trees")
    models: dict[str, tuple[str, dict[str, ET.Element]]] = {}
    for model in root.findall("TreeNodesModel/*"):
        if model.tag not in ("Action", "Condition", "Control", "Decorator", "SubTree") or not model.get("ID"):
            out.append(f"model <{model.tag}> is not a node model with an ID")
            continue
        ports = {}
        for i, port in enumerate(model):
            allowed = {"input_port": {"name", "type", "default"}, "output_port": {"name", "type"}}.get(port.tag)
            if port.tag == "description":
                if i != len(model) - 1:
                    out.append(f"{model.get('ID')}: <description> comes after the ports")
                continue
            if allowed is None or not port.get("name") or set(port.attrib) - allowed:
                out.append(f"{model.get('ID')}: bad port model {port.tag} {port.attrib}")
            ports[port.get("name")] = port
        models[model.get("ID")] = (model.tag, ports)
    for tree_id, tree in trees.items():
        if len(tree) != 1:
            out.append(f"tree {tree_id} has {len(tree)} root nodes")
        for node in tree.iter():
            if node is not tree:
                out += _node(node, trees, models)
    return out


def _node(node: ET.Element, trees: dict, models: dict) -> list[str]:
    attrs = set(node.attrib)
    if node.tag == "SubTree":
        called = node.get("ID")
        if called not in trees:
            return [f"SubTree {called} names no tree"]
        declared = models.get(called, ("SubTree", {}))[1]
        missing = [p for p, m in declared.items() if m.get("default") is None and p not in attrs
                   and node.get("_autoremap") != "true"]
        return [f"SubTree {called} leaves mandatory port {p} unremapped" for p in missing] + \
            ([f"SubTree {called} has {len(node)} children"] if len(node) else [])
    for table, children in ((CONTROLS, "some"), (DECORATORS, "one"), (ACTIONS, "none")):
        if node.tag in table:
            ports = set(table[node.tag])
            break
    else:
        if node.tag not in models:
            return [f"node {node.tag} is neither built into BT.CPP nor declared in <TreeNodesModel>"]
        category, declared = models[node.tag]
        ports = set(declared)
        children = {"Control": "some", "Decorator": "one"}.get(category, "none")
    out = [f"{node.tag} has no port {a}" for a in sorted(attrs - ports - COMMON)]
    count = len(node)
    if (children == "some" and not count) or (children == "one" and count != 1) or (children == "none" and count):
        out.append(f"{node.tag} has {count} children")
    return out
