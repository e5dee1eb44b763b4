// One floor's map with what is on it: the doors (open / closed as the robot believes, or as they are
// on a fleet's page), the rooms'
// names, the people, each robot's planned path, its lidar points and the robot itself; on a fleet's
// page also the coordinator's reservations (at the resource) and the visitors being guided (where each
// is, their way, and the robots standing for them: `fleet`, app/view/fleet_layer.py).
"use strict";

class MapView {
  constructor(canvas, scene) {
    this.canvas = canvas;
    this.scene = scene;
    this.images = {};
    this.drawn = {floor: null, robots: {}};  // what the last drawing showed (for tests and tools)
    for (const floor of Object.keys(scene.floors)) {
      const image = new Image();
      image.onload = () => this.redraw();
      image.src = `/map/${encodeURIComponent(floor)}.png`;  // the view's cookie carries its token
      this.images[floor] = image;
    }
    this.last = null;
    this.fleet = null;  // the coordinator's reservations and visitors, when the page has them
  }

  fit() {
    // draw at the size the canvas is shown (no rescaling of its picture on every frame)
    const width = Math.round(this.canvas.clientWidth * (window.devicePixelRatio || 1));
    const floors = Object.values(this.scene.floors);
    const tall = floors.length ? Math.max(...floors.map(f => f.rows / f.cols)) : 0.5;
    const height = Math.round(width * Math.min(Math.max(tall, 0.3), 1.0));
    if (width > 0 && (this.canvas.width !== width || this.canvas.height !== height)) {
      this.canvas.width = width;
      this.canvas.height = height;
    }
  }

  floorToShow(state, chosen) {
    if (chosen) return chosen;
    const first = (this.scene.run.robots || []).find(r => state.poses[r]);
    if (first) return String(state.poses[first][3]);
    return Object.keys(this.scene.floors)[0] || null;
  }

  background(floor, map, scale, px, py, metre) {
    // the map picture and the rooms' names, drawn once per floor and size (they do not change)
    const key = `${floor}|${this.canvas.width}x${this.canvas.height}`;
    const image = this.images[floor];
    const ready = image && image.complete && image.naturalWidth;
    if (this.cached && this.cached.key === key && this.cached.ready === ready) return this.cached.canvas;
    const canvas = document.createElement("canvas");
    canvas.width = this.canvas.width;
    canvas.height = this.canvas.height;
    const ctx = canvas.getContext("2d");
    ctx.fillStyle = "#ccd";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (ready) {
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(image, 0, 0, map.cols * scale, map.rows * scale);
    }
    ctx.font = `${Math.max(8, Math.min(11, metre * 0.6))}px system-ui`;
    ctx.fillStyle = "#778";
    for (const room of this.scene.rooms) {
      if (room.floor === floor && room.kind !== "corridor") ctx.fillText(room.name, px(room.at[0]) - 12, py(room.at[1]));
    }
    this.cached = {key, ready, canvas};
    return canvas;
  }

  redraw() {
    if (this.last) this.draw(...this.last);
  }

  draw(state, scans, chosen) {
    this.last = [state, scans, chosen];
    const ctx = this.canvas.getContext("2d", {willReadFrequently: true});  // drawn on the CPU: no upload per frame
    const floor = this.floorToShow(state, chosen);
    const map = floor && this.scene.floors[floor];
    ctx.fillStyle = "#ccd";
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    this.drawn = {floor, robots: {}, people: {}, scan: 0, path: 0, reservations: {}, visitors: {}};
    if (!map) return;
    const scale = Math.min(this.canvas.width / map.cols, this.canvas.height / map.rows);
    const [ox, oy] = map.origin, res = map.resolution;
    const px = x => (x - ox) / res * scale;
    const py = y => (map.rows - (y - oy) / res) * scale;
    const metre = scale / res;
    ctx.drawImage(this.background(floor, map, scale, px, py, metre), 0, 0);
    ctx.font = `${Math.max(8, Math.min(11, metre * 0.6))}px system-ui`;
    for (const [name, door] of Object.entries(this.scene.doors)) {
      if (door.floor !== floor) continue;
      const believed = state.doors[name];
      ctx.strokeStyle = believed === "open" ? "#2f9e44" : believed === "closed" ? "#e03131" : "#888";
      ctx.lineWidth = Math.max(2, metre * 0.15);
      ctx.beginPath();
      ctx.moveTo(px(door.a[0]), py(door.a[1]));
      ctx.lineTo(px(door.b[0]), py(door.b[1]));
      ctx.stroke();
    }
    for (const [robot, path] of Object.entries(state.paths)) {
      const pose = state.poses[robot];
      if (!pose || String(pose[3]) !== floor || !path.length) continue;
      ctx.strokeStyle = "#15aabf";
      ctx.lineWidth = 2;
      ctx.beginPath();
      path.forEach(([x, y], i) => i ? ctx.lineTo(px(x), py(y)) : ctx.moveTo(px(x), py(y)));
      ctx.stroke();
      this.drawn.path += path.length;
    }
    ctx.fillStyle = "#e8590c";
    for (const [robot, scan] of Object.entries(scans || {})) {
      if (String(scan.floor) !== floor) continue;
      for (const [x, y] of scan.points) ctx.fillRect(px(x) - 1, py(y) - 1, 2, 2);
      this.drawn.scan += scan.points.length;
    }
    for (const [name, [x, y, f]] of Object.entries(state.people)) {
      if (String(f) !== floor) continue;
      ctx.fillStyle = "#ae3ec9";
      ctx.beginPath();
      ctx.arc(px(x), py(y), Math.max(3, metre * 0.25), 0, 2 * Math.PI);
      ctx.fill();
      ctx.fillText(name, px(x) + 5, py(y) - 5);
      this.drawn.people[name] = [px(x), py(y)];
    }
    if (this.fleet) this.drawFleet(ctx, floor, px, py, metre);
    for (const [robot, [x, y, theta, f]] of Object.entries(state.poses)) {
      if (String(f) !== floor) continue;
      const r = Math.max(4, metre * 0.3);
      ctx.fillStyle = "#1c7ed6";
      ctx.beginPath();
      ctx.arc(px(x), py(y), r, 0, 2 * Math.PI);
      ctx.fill();
      ctx.strokeStyle = "#fff";
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(px(x), py(y));
      ctx.lineTo(px(x + Math.cos(theta) * 0.5), py(y + Math.sin(theta) * 0.5));
      ctx.stroke();
      ctx.fillStyle = "#1c7ed6";
      ctx.fillText(robot, px(x) + r + 2, py(y) + r + 8);
      this.drawn.robots[robot] = [Math.round(px(x)), Math.round(py(y))];
    }
  }

  drawFleet(ctx, floor, px, py, metre) {
    // a reserved resource: an orange square where it is, its holders beside it in order
    const held = {};
    for (const r of this.fleet.reservations) {
      for (const place of r.places) {
        if (place.floor !== floor) continue;
        const key = `${r.resource}@${place.at}`;
        (held[key] = held[key] || {place, resource: r.resource, robots: []}).robots.push(r);
      }
    }
    const side = Math.max(8, metre * 0.9);
    for (const {place, resource, robots} of Object.values(held)) {
      const [x, y] = [px(place.at[0]), py(place.at[1])];
      ctx.strokeStyle = "#f08c00";
      ctx.lineWidth = 3;
      ctx.strokeRect(x - side / 2, y - side / 2, side, side);
      ctx.fillStyle = "#d9480f";
      robots.forEach((r, i) => ctx.fillText(`${resource}: ${r.robot}${r.inside ? " (in)" : ""}`, x + side / 2 + 3,
                                            y - side / 2 + 10 + i * 12));
      this.drawn.reservations[resource] = {at: [Math.round(x), Math.round(y)], robots: robots.map(r => r.robot)};
    }
    for (const v of this.fleet.visitors) {
      if (v.status !== "guided") continue;
      const way = v.way_places.filter(p => p.floor === floor);
      ctx.strokeStyle = "#37b24d";
      ctx.lineWidth = 2;
      ctx.setLineDash([6, 4]);
      ctx.beginPath();
      way.forEach((p, i) => i ? ctx.lineTo(px(p.at[0]), py(p.at[1])) : ctx.moveTo(px(p.at[0]), py(p.at[1])));
      ctx.stroke();
      ctx.setLineDash([]);
      for (const stand of v.stands) {  // the robot's point, and the way it shows
        if (!stand.place || stand.place.floor !== floor) continue;
        const [sx, sy] = [px(stand.place.at[0]), py(stand.place.at[1])];
        ctx.beginPath();
        ctx.arc(sx, sy, Math.max(5, metre * 0.5), 0, 2 * Math.PI);
        ctx.stroke();
        if (stand.toward_place) {
          ctx.beginPath();
          ctx.moveTo(sx, sy);
          ctx.lineTo(px(stand.toward_place.at[0]), py(stand.toward_place.at[1]));
          ctx.stroke();
        }
        ctx.fillStyle = "#2b8a3e";
        ctx.fillText(`${stand.robot} shows ${v.visitor} to ${stand.toward}`, sx + 6, sy + 14);
      }
      if (v.place && v.place.floor === floor) {
        const [x, y] = [px(v.place.at[0]), py(v.place.at[1])], r = Math.max(5, metre * 0.4);
        ctx.fillStyle = "#37b24d";
        ctx.beginPath();
        ctx.moveTo(x, y - r); ctx.lineTo(x + r, y); ctx.lineTo(x, y + r); ctx.lineTo(x - r, y);
        ctx.closePath();
        ctx.fill();
        ctx.fillStyle = "#2b8a3e";
        ctx.fillText(`${v.visitor} → ${v.goal}`, x - r, y + r + 11);  // below: a resource labels its right
        this.drawn.visitors[v.visitor] = [Math.round(x), Math.round(y)];
      }
    }
  }
}
