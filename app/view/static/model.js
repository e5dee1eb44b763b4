// The run as the page knows it: the state after some tick, built by applying trace records in
// order (app/run/trace.py says what a record holds). The live page and the replay share it, so what
// they show at tick N is what the trace says about tick N.
"use strict";

function emptyState(scene) {
  const status = {};
  for (const node of scene.tree) status[node.path] = "INVALID";
  return {tick: 0, time: 0, status, blackboard: {}, poses: {}, paths: {}, doors: {}, people: {},
          events: [], plan: null, done: [], plans: {}, trees: {}, outcome: "running", failedAt: null};
}

function applyRecord(state, record) {
  state.tick = record.tick;
  state.time = record.time;
  for (const [robot, nodes] of Object.entries(record.trees || {})) {  // a fleet robot's next mission
    for (const path of Object.keys(state.status)) if (path.startsWith(robot + "/")) delete state.status[path];
    for (const node of nodes) state.status[`${robot}/${node.path}`] = "INVALID";
    state.trees[robot] = nodes;
  }
  Object.assign(state.status, record.status || {});
  Object.assign(state.blackboard, record.blackboard || {});
  for (const key of record.blackboard_deleted || []) delete state.blackboard[key];
  for (const field of ["poses", "paths", "doors", "people"]) Object.assign(state[field], record[field] || {});
  for (const event of record.events || []) {
    state.events.push({tick: record.tick, time: record.time, event});
    if (event.kind === "planner" && event.call === "plan" && event.found !== false && event.plan) {
      state.plan = event;
      state.done = [];
      state.plans[event.robot || ""] = {plan: event, done: []};  // a fleet's: each robot's own
    } else if (event.kind === "planner" && event.call === "progress" && event.action) {
      state.done.push(event.action);
      const own = state.plans[event.robot || ""];
      if (own) own.done.push(event.action);
    } else if (event.kind === "lifecycle" && event.to) {
      state.outcome = event.to;
    }
  }
  if (state.events.length > 2000) state.events.splice(0, state.events.length - 2000);
}

function cloneState(state) {
  return structuredClone(state);
}

// A record's own notable moments, for the replay's jumps.
function isFailure(record) {
  if (Object.values(record.status || {}).includes("FAILURE")) return true;
  return (record.events || []).some(e => (["nav", "action"].includes(e.kind) && e.event === "failed") ||
                                         (e.kind === "lifecycle" && ["failed", "aborted"].includes(e.to)));
}

function plansIn(record) {
  return (record.events || []).filter(e => e.kind === "planner" && e.call === "plan").length;
}

// One line of the event log.
function describeEvent(event) {
  const e = event;
  switch (e.kind) {
    case "planner":
      if (e.call === "plan") return e.found === false ? `no plan for ${goalText(e.goal)}: ${e.reason || ""}`
                                                      : `plan for ${goalText(e.goal)}: ${(e.plan || []).join(", ")}`;
      if (e.call === "progress") return `done: ${e.action}`;
      if (e.call === "update") return `observed ${(e.goal || []).join(", ")}${e.accepted === false ? " (rejected)" : ""}`;
      if (e.call === "monitor") return `monitor: plan ${e.valid ? "still valid" : "no longer valid"}`;
      return `${e.call} ${goalText(e.goal ?? "")}`;
    case "hal":
      if (e.command && e.command.startsWith("ask")) return `${e.robot} asks: ${e.text}`;
      if (e.command === "say" || e.command === "show") return `${e.robot} ${e.command}s: ${e.text}`;
      break;
    case "person":
      return `${e.person} answers ${e.robot}: "${e.says}"`;
    case "planned":
      return `${e.skill} carries out: ${(e.plan || []).join(", ")}`;
    case "replan":
      return `${e.skill} replans (${e.reason}): ${(e.plan || []).join(", ") || "no plan"}`;
    case "reached":
      return `${e.skill} reached ${e.goal} (${e.actions} actions, ${e.replans} replans)`;
    case "asked":
      return `${e.skill} asks (${e.channel}): ${e.text}`;
    case "answered":
      return `${e.skill}: ${e.by} answered "${e.text}"`;
    case "speech":
      return `heard "${e.heard}", recognized ${(e.recognized || []).map(([t, p]) => `${t} (${p})`).join(", ")}`;
    case "observe":
      return `observed ${(e.fluents || []).join(", ")}`;
    case "navigate":
      return `${e.skill}: go to (${e.x}, ${e.y}) on floor ${e.floor}`;
    case "nav":
      if (e.event === "plan") return `${e.robot} planned a path of ${e.length} m`;
      return `${e.robot} ${e.event}${e.reason ? ": " + e.reason : ""}${e.why ? ": " + e.why : ""}`;
    case "lifecycle":
      return `mission ${e.to}${e.reason ? ": " + e.reason : ""}`;
    case "fleet":
      return `${e.robot} ${e.event}${e.task ? " " + e.task : ""}${e.to ? " to " + e.to : ""}${e.why ? ": " + e.why : ""}`;
    case "action":
      return `${e.event || ""} action ${e.action || ""}${e.reason ? ": " + e.reason : ""}`.replace(/^ /, "");
    case "world":
      if ("door" in e) return `door ${e.door} ${e.open ? "opened" : "closed"}`;
      if (e.people_at) return "people: " + Object.entries(e.people_at).map(([who, at]) => `${who} in ${readable(at)}`)
                                               .join(", ");
      if (e.elevator) return `${e.robot} rides ${e.elevator} to floor ${e.floor}`;
      if (e.activity) return `${e.actor} ${e.event === "end" ? "ends" : "starts"} ${words(e.activity)}` +
                             (e.why ? ` (${e.why})` : "");
      break;
    case "fault":
      return `fault ${words(e.fault)} ${e.event || ""} on ${e.robot}`;
  }
  return fields(e);
}

// Any other event as words: who, what, then its fields ("go_to: failed: reason door closed").
function fields(e) {
  const rest = Object.entries(e).filter(([key]) => !["kind", "skill", "robot"].includes(key));
  const head = [e.robot, e.skill].filter(Boolean).map(name => name + ": ").join("") + words(e.kind || "event");
  return rest.length ? `${head}: ${rest.map(([key, value]) => `${words(key)} ${readable(value)}`).join(", ")}` : head;
}

function words(name) {
  return String(name).replace(/_/g, " ");
}

function readable(value) {
  if (value === null || value === undefined) return "none";
  if (typeof value === "number") return String(Math.round(value * 100) / 100);
  if (Array.isArray(value)) return value.map(readable).join(" ");
  if (typeof value === "object") return Object.entries(value).map(([k, v]) => `${words(k)} ${readable(v)}`).join(", ");
  return String(value);
}

function goalText(goal) {
  return Array.isArray(goal) ? goal.join(", ") : readable(goal);
}

function viewSocket(onMessage) {
  // a view off loopback needs its token: the first load put it in an HttpOnly cookie the browser sends
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${scheme}://${location.host}/ws`);
  ws.onmessage = message => onMessage(JSON.parse(message.data));
  return {ws};
}
