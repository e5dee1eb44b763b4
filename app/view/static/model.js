// The run as the page knows it: the state after some tick, built by applying trace records in
// order (app/trace.py says what a record holds). The live page and the replay share it, so what
// they show at tick N is what the trace says about tick N.
"use strict";

function emptyState(scene) {
  const status = {};
  for (const node of scene.tree) status[node.path] = "INVALID";
  return {tick: 0, time: 0, status, blackboard: {}, poses: {}, paths: {}, doors: {}, people: {},
          events: [], plan: null, done: [], outcome: "running", failedAt: null};
}

function applyRecord(state, record) {
  state.tick = record.tick;
  state.time = record.time;
  Object.assign(state.status, record.status || {});
  Object.assign(state.blackboard, record.blackboard || {});
  for (const key of record.blackboard_deleted || []) delete state.blackboard[key];
  for (const field of ["poses", "paths", "doors", "people"]) Object.assign(state[field], record[field] || {});
  for (const event of record.events || []) {
    state.events.push({tick: record.tick, time: record.time, event});
    if (event.kind === "planner" && event.call === "plan" && event.found !== false && event.plan) {
      state.plan = event;
      state.done = [];
    } else if (event.kind === "planner" && event.call === "progress" && event.action) {
      state.done.push(event.action);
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
      if (e.call === "plan") return e.found === false ? `no plan for ${JSON.stringify(e.goal)}: ${e.reason || ""}`
                                                      : `plan for ${JSON.stringify(e.goal)}: ${(e.plan || []).join(", ")}`;
      if (e.call === "progress") return `done: ${e.action}`;
      if (e.call === "update") return `observed ${(e.goal || []).join(", ")}${e.accepted === false ? " (rejected)" : ""}`;
      if (e.call === "monitor") return `monitor: plan ${e.valid ? "still valid" : "no longer valid"}`;
      return `${e.call} ${JSON.stringify(e.goal ?? "")}`;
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
  }
  const rest = Object.assign({}, e);
  delete rest.kind;
  return JSON.stringify(rest);
}

function viewSocket(onMessage) {
  const token = new URLSearchParams(location.search).get("token");
  const query = token ? "?token=" + encodeURIComponent(token) : "";
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${scheme}://${location.host}/ws${query}`);
  ws.onmessage = message => onMessage(JSON.parse(message.data));
  return {ws, query};
}
