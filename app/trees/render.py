"""Draw a tree: as unicode text (optionally with each node's status), Graphviz dot, or SVG.

All three work from a flat list of `DrawnNode` in depth-first order, which both a loaded
tree (`bwi render`) and a trace's tick-0 record (`bwi replay`) provide.
"""

from __future__ import annotations

from dataclasses import dataclass
from html import escape

from app.trees.nodes import CONTROL_NODES, SUBTREE_TAG
from app.trees.spec import NodeSpec

STATUS_MARK = {"SUCCESS": "✓", "FAILURE": "✕", "RUNNING": "*", "INVALID": "-", "SKIPPED": "↷"}
STATUS_COLOUR = {"SUCCESS": "#7fc97f", "FAILURE": "#f0027f", "RUNNING": "#fdc086", "INVALID": "#dddddd",
                 "SKIPPED": "#beaed4"}
KIND_MARK = {"sequence": "[-]", "selector": "[o]", "parallel": "[=]", "parallel_all": "[=]", "if_then_else": "[?]",
             "while_do_else": "[?]", "switch": "[?]", SUBTREE_TAG: "[+]"}


@dataclass(frozen=True)
class DrawnNode:
    path: str
    kind: str
    status: str | None = None

    @property
    def depth(self) -> int:
        return self.path.count("/")

    @property
    def name(self) -> str:
        return self.path.rsplit("/", 1)[-1]

    @property
    def parent(self) -> str | None:
        return self.path.rsplit("/", 1)[0] if "/" in self.path else None

    @property
    def label(self) -> str:
        return self.name if self.name == self.kind else f"{self.name} ({self.kind})"


def from_spec(root: NodeSpec) -> list[DrawnNode]:
    return [DrawnNode(s.path, s.kind) for s in root.walk()]


def unicode(nodes: list[DrawnNode]) -> str:
    lines = []
    for n in nodes:
        leaf = n.kind not in CONTROL_NODES or CONTROL_NODES[n.kind].category == "leaf"
        mark = KIND_MARK.get(n.kind, "-->" if leaf else "^")
        status = f" [{STATUS_MARK.get(n.status, n.status)} {n.status}]" if n.status else ""
        lines.append("    " * n.depth + f"{mark} {n.label}{status}")
    return "\n".join(lines)


def dot(nodes: list[DrawnNode]) -> str:
    ids = {n.path: f"n{i}" for i, n in enumerate(nodes)}
    out = ["digraph tree {", '  node [fontname="Helvetica", fontsize=11];', "  rankdir=TB;"]
    for n in nodes:
        shape = "box" if n.kind in CONTROL_NODES or n.kind == SUBTREE_TAG else "ellipse"
        colour = f', style=filled, fillcolor="{STATUS_COLOUR.get(n.status or "INVALID")}"' if n.status else ""
        label = n.label.replace('"', r"\"")
        out.append(f'  {ids[n.path]} [label="{label}", shape={shape}{colour}];')
    for n in nodes:
        if n.parent is not None:
            out.append(f"  {ids[n.parent]} -> {ids[n.path]};")
    out.append("}")
    return "\n".join(out) + "\n"


def svg(nodes: list[DrawnNode]) -> str:
    """A tidy top-down layout: leaves side by side, each parent centred over its children."""
    width_px, height_px, gap_x, gap_y = 150, 36, 16, 40
    children: dict[str, list[DrawnNode]] = {}
    for n in nodes:
        if n.parent is not None:
            children.setdefault(n.parent, []).append(n)
    x: dict[str, float] = {}
    next_leaf = [0.0]

    def place(n: DrawnNode) -> None:
        kids = children.get(n.path, [])
        for k in kids:
            place(k)
        if kids:
            x[n.path] = (x[kids[0].path] + x[kids[-1].path]) / 2
        else:
            x[n.path] = next_leaf[0]
            next_leaf[0] += width_px + gap_x

    roots = [n for n in nodes if n.parent is None]
    for r in roots:
        place(r)
    depth = max((n.depth for n in nodes), default=0)
    total_w = max(next_leaf[0] - gap_x, width_px) + 20
    total_h = (depth + 1) * (height_px + gap_y) + 20
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{total_w:.0f}" height="{total_h:.0f}" '
             f'font-family="Helvetica" font-size="12">']
    by_path = {n.path: n for n in nodes}

    def top_left(n: DrawnNode) -> tuple[float, float]:
        return x[n.path] + 10, n.depth * (height_px + gap_y) + 10

    for n in nodes:
        if n.parent is not None:
            px, py = top_left(by_path[n.parent])
            cx, cy = top_left(n)
            parts.append(f'<line x1="{px + width_px / 2:.0f}" y1="{py + height_px:.0f}" '
                         f'x2="{cx + width_px / 2:.0f}" y2="{cy:.0f}" stroke="#555"/>')
    for n in nodes:
        nx, ny = top_left(n)
        fill = STATUS_COLOUR.get(n.status or "", "#ffffff")
        rx = 4 if n.kind in CONTROL_NODES or n.kind == SUBTREE_TAG else 16
        parts.append(f'<rect x="{nx:.0f}" y="{ny:.0f}" width="{width_px}" height="{height_px}" rx="{rx}" '
                     f'fill="{fill}" stroke="#333"/>')
        parts.append(f'<text x="{nx + width_px / 2:.0f}" y="{ny + height_px / 2 + 4:.0f}" '
                     f'text-anchor="middle">{escape(n.label)}</text>')
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


FORMATS = {"unicode": unicode, "dot": dot, "svg": svg}
