// The tree as a diagram: root on the left, children to the right in tick order, each node a box
// coloured by its status; the running chain from the root (the active path) is outlined; a node
// with children folds with its +/- button; a click shows its ports and blackboard values.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const COLUMN = 170, ROW = 30, BOX_W = 156, BOX_H = 24;

class TreeView {
  constructor(svg, details, scene) {
    this.svg = svg;
    this.details = details;
    this.nodes = scene.tree;
    this.byPath = Object.fromEntries(this.nodes.map(n => [n.path, n]));
    this.children = {};
    this.parent = {};
    for (const node of this.nodes) {
      const cut = node.path.lastIndexOf("/");
      let up = cut > 0 ? node.path.slice(0, cut) : null;
      while (up !== null && !(up in this.byPath)) {  // a subtree's nodes hang under its include
        const c = up.lastIndexOf("/");
        up = c > 0 ? up.slice(0, c) : null;
      }
      this.parent[node.path] = up;
      if (up !== null) (this.children[up] = this.children[up] || []).push(node.path);
    }
    this.folded = new Set();
    this.selected = null;
    this.state = null;
    this.layout();
  }

  layout() {
    this.svg.replaceChildren();
    this.boxes = {};
    this.edges = [];
    let row = 0;
    const place = (path, depth) => {
      const y = row++ * ROW + 6, x = depth * COLUMN + 6;
      const kids = this.folded.has(path) ? [] : (this.children[path] || []);
      const placed = kids.map(kid => place(kid, depth + 1));
      this.boxes[path] = {x, y};
      for (const kid of placed) this.edges.push([path, kid]);
      return path;
    };
    for (const node of this.nodes) if (this.parent[node.path] === null) place(node.path, 0);
    let width = 0;
    for (const [a, b] of this.edges) {
      const p = this.boxes[a], q = this.boxes[b];
      const line = document.createElementNS(SVG, "path");
      const midX = p.x + BOX_W + (COLUMN - BOX_W) / 2;
      line.setAttribute("d", `M${p.x + BOX_W},${p.y + BOX_H / 2} H${midX} V${q.y + BOX_H / 2} H${q.x}`);
      line.setAttribute("class", "edge");
      line.dataset.from = a;
      line.dataset.to = b;
      this.svg.appendChild(line);
    }
    for (const [path, box] of Object.entries(this.boxes)) {
      const node = this.byPath[path];
      const g = document.createElementNS(SVG, "g");
      g.setAttribute("class", "node");
      g.setAttribute("transform", `translate(${box.x},${box.y})`);
      g.dataset.path = path;
      const rect = document.createElementNS(SVG, "rect");
      rect.setAttribute("width", BOX_W);
      rect.setAttribute("height", BOX_H);
      const title = document.createElementNS(SVG, "title");
      title.textContent = `${path} (${node.kind})`;
      const name = document.createElementNS(SVG, "text");
      name.setAttribute("x", 6);
      name.setAttribute("y", 11);
      name.textContent = clip(path.slice(path.lastIndexOf("/") + 1), 24);
      const kind = document.createElementNS(SVG, "text");
      kind.setAttribute("x", 6);
      kind.setAttribute("y", 21);
      kind.setAttribute("class", "kind");
      kind.textContent = node.kind;
      g.append(rect, title, name, kind);
      if (this.children[path]) {
        const toggle = document.createElementNS(SVG, "circle");
        toggle.setAttribute("class", "toggle");
        toggle.setAttribute("cx", BOX_W);
        toggle.setAttribute("cy", BOX_H / 2);
        toggle.setAttribute("r", 6);
        const sign = document.createElementNS(SVG, "text");
        sign.setAttribute("x", BOX_W - 3.5);
        sign.setAttribute("y", BOX_H / 2 + 4);
        sign.textContent = this.folded.has(path) ? "+" : "\u2212";
        toggle.addEventListener("click", event => { event.stopPropagation(); this.fold(path); });
        g.append(toggle, sign);
      }
      g.addEventListener("click", () => this.select(path));
      this.svg.appendChild(g);
      width = Math.max(width, box.x + BOX_W + 12);
    }
    this.svg.setAttribute("width", width);
    this.svg.setAttribute("height", row * ROW + 12);
    if (this.state) this.update(this.state);
  }

  fold(path) {
    if (this.folded.has(path)) this.folded.delete(path); else this.folded.add(path);
    this.layout();
  }

  update(state) {
    this.state = state;
    const active = new Set();
    for (const node of this.nodes) {  // the running chain from a root down
      const up = this.parent[node.path];
      if (state.status[node.path] === "RUNNING" && (up === null || active.has(up))) active.add(node.path);
    }
    for (const g of this.svg.querySelectorAll("g.node")) {
      const path = g.dataset.path;
      const status = state.status[path] || "INVALID";
      const look = `node st-${status}${active.has(path) ? " active" : ""}${path === this.selected ? " selected" : ""}`;
      if (g.getAttribute("class") !== look) {  // unchanged nodes are left alone: no restyling
        g.setAttribute("class", look);
        g.dataset.status = status;
      }
    }
    for (const line of this.svg.querySelectorAll("path.edge")) {
      const look = active.has(line.dataset.to) ? "edge active" : "edge";
      if (line.getAttribute("class") !== look) line.setAttribute("class", look);
    }
    if (this.selected) this.showDetails();
  }

  select(path) {
    this.selected = path;
    if (this.state) this.update(this.state);
  }

  showDetails() {
    const node = this.byPath[this.selected], state = this.state;
    const args = node.args || {};
    const rows = [];
    const wired = value => {
      const key = value && typeof value === "object" && value.key;
      if (!key) return esc(JSON.stringify(value));
      return `{${esc(key)}} = ${esc(JSON.stringify(state.blackboard[key]))}`;
    };
    const own = `/_nodes/${node.path}/`;
    const shown = new Set();
    for (const port of node.ports || []) {
      let value = `<em>${esc(JSON.stringify(port.default))}</em>`;  // not wired: its default ...
      if (port.name in args) value = wired(args[port.name]);
      else if (own + port.name in state.blackboard) {  // ... or what the node wrote under its own name
        value = esc(JSON.stringify(state.blackboard[own + port.name]));
        shown.add(own + port.name);
      }
      rows.push(`<tr><td>${port.direction}</td><td>${esc(port.name)}</td><td>${esc(port.type)}</td>` +
                `<td>${value}</td><td>${esc(port.doc)}</td></tr>`);
    }
    for (const [name, value] of Object.entries(args)) {
      if (!(node.ports || []).some(p => p.name === name)) {
        rows.push(`<tr><td>arg</td><td>${esc(name)}</td><td></td><td>${wired(value)}</td><td></td></tr>`);
      }
    }
    for (const [key, value] of Object.entries(state.blackboard)) {
      if (key.startsWith(own) && !shown.has(key)) {
        rows.push(`<tr><td>bb</td><td>${esc(key.slice(own.length))}</td><td></td>` +
                  `<td>${esc(JSON.stringify(value))}</td><td>this node's own</td></tr>`);
      }
    }
    this.details.innerHTML = `<b>${esc(node.path)}</b> (${esc(node.kind)}): ` +
      `<span class="status">${state.status[node.path] || "INVALID"}</span>` +
      `<table><tr><td></td><td>port</td><td>type</td><td>value</td><td></td></tr>${rows.join("")}</table>`;
  }
}

function clip(text, n) {
  return text.length > n ? text.slice(0, n - 1) + "\u2026" : text;
}

function esc(text) {
  return String(text ?? "").replace(/[&<>"]/g, c => ({"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;"}[c]));
}
