// The mission page: live (records arrive as the run writes them) or a replay (all records at once,
// a timeline to scrub). Both draw the state after a tick, built from the trace's records (model.js).
"use strict";

const page = {scene: null, mode: null, state: null, records: [], scans: {}, liveScans: {}, tick: 0,
              keyframes: [], tree: null, map: null, pending: null, playing: false, jumps: null,
              frames: [], fleet: null};  // live: what each drawing showed (tick, statuses, robots' pixels)
window.bwiView = page;  // for tools and the browser tests: what the page holds and drew

const $ = id => document.getElementById(id);
const LOW_LEVEL = new Set(["velocity", "stop"]);  // drive commands: every tick or so, not for the log
const {ws} = viewSocket(onMessage);
ws.onopen = () => { $("connection").textContent = "connected"; };
ws.onclose = () => { $("connection").textContent = "disconnected"; };

function onMessage(message) {
  if (message.type === "hello") return hello(message);
  if (message.type === "records") return page.mode === "live" ? liveRecords(message.records) : loaded(message.records);
  if (message.type === "scan") { page.liveScans[message.robot] = message; return schedule(null); }
  if (message.type === "scans") { page.scans = message.scans; return show(page.tick); }
  if (message.type === "fleet") return fleet(message);
  if (message.type === "end") {
    page.state && (page.state.outcome = message.outcome);
    $("outcome").textContent = message.outcome + (message.reason ? `: ${message.reason}` : "");
    $("outcome").className = "outcome " + message.outcome;
  }
}

function hello(message) {
  page.scene = message.scene;
  page.mode = message.mode;
  page.state = emptyState(page.scene);
  $("mission").textContent = page.scene.run.mission || "mission";
  // A fleet's page draws the world as it is; a mission's, as its robot believes it.
  if (page.scene.run.doors_from === "world") $("doors-source").textContent = "as they are";
  $("mode").textContent = message.mode === "live" ? "live" : `replay of ${message.source}`;
  if (message.problems.length) {
    $("problems").hidden = false;
    $("problems").textContent = message.problems.join("\n");
  }
  for (const floor of Object.keys(page.scene.floors)) {
    const option = document.createElement("option");
    option.value = option.textContent = floor;
    $("floor").appendChild(option);
  }
  $("floor").onchange = () => draw();
  page.tree = new TreeView($("tree"), $("details"), page.scene);
  page.map = new MapView($("map"), page.scene);
  if (page.fleet) fleet(page.fleet);
  if (page.mode === "replay") $("scrubber").hidden = false;
  draw();
}

// -- live -------------------------------------------------------------------------------------

function liveRecords(records) {
  for (const record of records) applyRecord(page.state, record);
  page.tick = page.state.tick;
  schedule(records.length ? records[0].tick : null);
}

function schedule(oldest) {
  // one drawing per animation frame, however many messages came; then tell the server it is drawn
  if (oldest !== null) page.pending = page.pending === null ? oldest : Math.min(page.pending, oldest);
  if (page.drawing) return;
  page.drawing = true;
  requestAnimationFrame(() => {
    page.drawing = false;
    draw();
    page.frames.push({tick: page.state.tick, status: Object.assign({}, page.state.status),
                      robots: Object.assign({}, page.map.drawn.robots),
                      reservations: page.map.drawn.reservations, visitors: page.map.drawn.visitors});
    if (page.frames.length > 1000) page.frames.shift();
    if (page.pending !== null && ws.readyState === WebSocket.OPEN) {
      ws.send(JSON.stringify({type: "drawn", tick: page.state.tick, oldest: page.pending}));
    }
    page.pending = null;
  });
}

// -- a fleet's coordinator: reservations and visitors ----------------------------------------

function fleet(message) {
  page.fleet = message;
  if (!page.map) return;
  page.map.fleet = message;
  $("fleet").hidden = false;
  for (const key of document.querySelectorAll(".reserved-key, .visitor-key")) key.hidden = false;
  const rows = message.reservations.map(r => {
    const row = document.createElement("tr");
    row.className = r.inside ? "inside" : "";
    row.dataset.resource = r.resource;
    const when = r.starts_in <= 0 ? `now, ${Math.max(0, r.ends_in).toFixed(1)} s left`
                                  : `in ${r.starts_in.toFixed(1)} s, for ${(r.end - r.start).toFixed(1)} s`;
    for (const text of [`${r.resource} (${r.kind})`, r.robot + (r.inside ? " (in it)" : ""), when, r.task || "-"]) {
      const cell = document.createElement("td");
      cell.textContent = text;
      row.appendChild(cell);
    }
    return row;
  });
  if (!rows.length) {
    const row = document.createElement("tr"), cell = document.createElement("td");
    cell.colSpan = 4;
    cell.textContent = "nothing reserved";
    row.appendChild(cell);
    rows.push(row);
  }
  document.querySelector("#reservations tbody").replaceChildren(...rows);
  const items = message.visitors.map(v => {
    const item = document.createElement("li");
    item.dataset.visitor = v.visitor;
    const standing = v.stands.map(s => `${s.robot} at ${s.at} (shows ${s.toward})`).join(", ");
    const help = v.escort ? `${v.escort} escorts` : standing || "nobody stands";
    item.textContent = `${v.visitor} (${v.status}) at ${v.at}, to ${v.goal}: ${help}` +
                       (v.hold ? `; waits ${v.hold} s` : "");
    return item;
  });
  $("visitors").replaceChildren(...(items.length ? items : [Object.assign(document.createElement("li"),
                                                                           {textContent: "no visitor"})]));
  schedule(null);
}

// -- replay -----------------------------------------------------------------------------------

function loaded(records) {
  page.records = records;
  page.keyframes = [];
  const state = emptyState(page.scene);
  page.keyframes.push(cloneState(state));
  const failures = [], replans = [];
  let plans = 0;
  for (const record of records) {
    applyRecord(state, record);
    if (record.tick % 200 === 0) page.keyframes.push(cloneState(state));
    if (isFailure(record)) failures.push(record.tick);
    const made = plansIn(record);
    if (made && plans > 0) replans.push(record.tick);
    plans += made;
  }
  page.jumps = {failures, replans};
  const last = records.length ? records[records.length - 1].tick : 0;
  $("timeline").max = last;
  $("timeline").oninput = () => show(Number($("timeline").value));
  $("prev-tick").onclick = () => show(Math.max(0, page.tick - 1));
  $("next-tick").onclick = () => show(Math.min(last, page.tick + 1));
  $("next-failure").onclick = () => jump(failures);
  $("next-replan").onclick = () => jump(replans);
  $("play").onclick = () => play(!page.playing);
  show(0);
}

function jump(ticks) {
  const next = ticks.find(t => t > page.tick);
  if (next !== undefined) show(next);
}

function stateAt(tick) {
  const frame = Math.min(Math.floor(tick / 200), page.keyframes.length - 1);
  const state = cloneState(page.keyframes[frame]);
  for (let t = frame * 200 + 1; t <= tick && t <= page.records.length; t++) applyRecord(state, page.records[t - 1]);
  return state;
}

function show(tick) {
  page.tick = tick;
  page.state = stateAt(tick);
  $("timeline").value = tick;
  draw();
}

function play(on) {
  page.playing = on;
  $("play").textContent = on ? "pause" : "play";
  if (!on) return;
  let before = performance.now(), carried = 0;
  const rate = page.scene.run.rate || 10;
  const step = now => {
    if (!page.playing) return;
    carried += (now - before) / 1000 * rate * Number($("speed").value);
    before = now;
    const last = Number($("timeline").max);
    if (carried >= 1) {
      const ahead = Math.floor(carried);
      carried -= ahead;
      show(Math.min(last, page.tick + ahead));
    }
    if (page.tick >= last) return play(false);
    requestAnimationFrame(step);
  };
  requestAnimationFrame(step);
}

// -- drawing ----------------------------------------------------------------------------------

function draw() {
  const state = page.state;
  if (!state) return;
  $("tick").textContent = state.tick;
  $("time").textContent = state.time.toFixed(1);
  page.map.fit();
  if (page.mode === "replay") $("outcome").textContent = state.outcome;
  if (page.scene.run.robot_trees) robotTrees(state);
  page.tree.update(state);
  const scans = page.mode === "live" ? page.liveScans : (page.scans[String(state.tick)] || lastScans(state.tick));
  page.map.draw(state, scans, $("floor").value);
  drawPlan(state);
  drawEvents(state);
}

function lastScans(tick) {
  // a replay's scans come at the lidar's rate: show the latest one up to this tick
  let best = null;
  for (const t of Object.keys(page.scans)) if (Number(t) <= tick && (best === null || Number(t) > best)) best = Number(t);
  return best === null ? {} : page.scans[String(best)];
}

function robotTrees(state) {
  // A fleet's tree panel: each robot's mission's tree under the robot's name (a new one with each mission).
  const robots = (page.scene.run.robots || []).filter(robot => state.trees[robot]);
  for (const robot of robots) state.status[robot] = state.status[`${robot}/${state.trees[robot][0].path}`];
  const shown = JSON.stringify(robots.map(robot => [robot, state.trees[robot]]));
  if (page.treesShown === shown) return;
  page.treesShown = shown;
  const ports = page.scene.ports || {};
  const tree = robots.flatMap(robot => [{path: robot, kind: "robot", ports: []},
    ...state.trees[robot].map(node => ({...node, path: `${robot}/${node.path}`, ports: ports[node.kind] || []}))]);
  page.tree = new TreeView($("tree"), $("details"), {tree});
}

function drawPlan(state) {
  // a mission's plan; a fleet's, each robot's under its name
  const plans = page.scene.run.robot_trees ? Object.entries(state.plans).sort()
                                           : (state.plan ? [["", {plan: state.plan, done: state.done}]] : []);
  const list = $("plan");
  const drawn = JSON.stringify(plans.map(([robot, own]) => [robot, own.plan.plan, own.done]));
  if (list.dataset.drawn === drawn) return;  // the same as on the page: leave it
  list.dataset.drawn = drawn;
  list.replaceChildren();
  $("goal").textContent = plans.length === 1 && !plans[0][0] ? `goal: ${goalText(plans[0][1].plan.goal)}`
                          : plans.length ? "" : "no plan yet";
  for (const [robot, own] of plans) {
    let steps = list;
    if (robot) {  // a heading, and the robot's plan numbered under it
      const head = document.createElement("li");
      head.className = "robot";
      head.textContent = `${robot}: goal ${goalText(own.plan.goal)}`;
      steps = document.createElement("ol");
      head.appendChild(steps);
      list.appendChild(head);
    }
    let done = 0, next = null;
    for (const action of own.plan.plan) {
      const item = document.createElement("li");
      item.textContent = action;
      if (done < own.done.length && own.done[done] === action) { item.className = "done"; done++; }
      else if (next === null) { item.className = "next"; next = item; }
      steps.appendChild(item);
    }
  }
}

function drawEvents(state) {
  // live, the log only grows: add what is new; a replay may go back: draw it again
  const list = $("events");
  const events = state.events;
  const last = events.length ? events[events.length - 1] : null;
  const from = page.mode === "live" && list.lastEvent ? events.lastIndexOf(list.lastEvent) + 1 : 0;
  if (last === list.lastEvent && (page.mode === "live" || list.dataset.tick === String(state.tick))) return;
  if (from === 0) list.replaceChildren();
  list.lastEvent = last;
  list.dataset.tick = String(state.tick);
  let added = 0;
  for (const {time, event} of events.slice(from === 0 ? Math.max(0, events.length - 600) : from)) {
    if (event.kind === "hal" && LOW_LEVEL.has(event.command)) continue;
    added++;
    const item = document.createElement("li");
    const said = describeEvent(event);
    const who = page.scene.run.robot_trees && event.robot && !said.startsWith(event.robot) ? `${event.robot}: ` : "";
    item.textContent = `${time.toFixed(1)}  ${who}${said}`;
    if (event.kind === "hal" && (event.command || "").startsWith("ask")) item.className = "question";
    if ((["nav", "action"].includes(event.kind) && event.event === "failed") ||
        (event.kind === "lifecycle" && event.to === "failed")) {
      item.className = "failure";
    }
    list.appendChild(item);
  }
  if (!added && from !== 0) return;
  while (list.children.length > 200) list.firstChild.remove();
  list.scrollTop = list.scrollHeight;
}
