// The robot's touchscreen (the HAL's Screen as a page): what the robot says and shows, the question
// it asks, and buttons or the keyboard to answer. Answers are taken only where a person here may
// answer (bwi run --interactive in the simulation, or a robot whose screen is this computer's);
// otherwise the page shows the conversation as it happens.
"use strict";

const robot = decodeURIComponent(location.pathname.split("/").pop());
const screen = {asking: null, answerable: false, history: [], said: ""};
window.bwiScreen = screen;
const $ = id => document.getElementById(id);
$("robot").textContent = robot;
const {ws} = viewSocket(onMessage);

function onMessage(message) {
  if (message.type === "hello") {
    screen.answerable = message.answerable;
    $("note").textContent = message.answerable ? "" : (message.mode === "replay" ? "a recording: nothing to answer"
      : "the simulated people answer this robot: its questions are shown, not asked of you");
  } else if (message.type === "records") {
    for (const record of message.records) for (const event of record.events || []) heard(event);
  } else if (message.type === "asking") {
    const asking = message.asking;
    screen.asking = asking && asking.robot === robot ? asking : null;
    showQuestion();
  } else if (message.type === "end") {
    $("note").textContent = `mission ${message.outcome}`;
  }
}

function heard(event) {
  if (event.robot !== robot) return;
  if (event.kind === "hal" && (event.command === "say" || event.command === "show")) {
    screen.said = event.text;
    $("said").textContent = event.text;
    if (event.command === "show") showPicture(event.image);
    remember(`robot: ${event.text}`);
  } else if (event.kind === "hal" && (event.command || "").startsWith("ask")) {
    remember(`robot asks: ${event.text}`);
    if (!screen.answerable) { $("said").textContent = event.text; }
  } else if (event.kind === "person") {
    remember(`${event.person}: ${event.says}`);
  }
}

function showPicture(path) {
  // what the screen shows with its text: that picture, or none
  const picture = $("picture");
  picture.hidden = !path;
  if (!path) return picture.removeAttribute("src");
  picture.src = "/picture?path=" + encodeURIComponent(path);
  picture.alt = path.split("/").pop();
}

function remember(line) {
  if (screen.history[screen.history.length - 1] === line) return;  // said and shown: once
  screen.history.push(line);
  const item = document.createElement("li");
  item.textContent = line;
  $("history").prepend(item);
  while ($("history").children.length > 12) $("history").lastChild.remove();
}

function showQuestion() {
  const asking = screen.asking, form = $("question");
  form.hidden = !asking;
  if (!asking) return;
  $("asked").textContent = (asking.person !== robot ? `(as ${asking.person}) ` : "") + asking.text;
  const choices = $("choices");
  choices.replaceChildren();
  asking.choices.forEach((choice, i) => {
    const button = document.createElement("button");
    button.type = "button";
    button.textContent = choice;
    button.dataset.choice = choice;
    button.onclick = () => answer(choice);
    choices.appendChild(button);
  });
  $("keys").textContent = asking.choices.length ? `keys 1-${asking.choices.length} choose; or type and press Enter` : "";
  $("typed").value = "";
  $("typed").focus();
}

function answer(text) {
  const asking = screen.asking;
  if (!asking || !text.trim()) return;
  ws.send(JSON.stringify({type: "answer", number: asking.number, text}));
  screen.asking = null;
  $("question").hidden = true;
}

$("question").onsubmit = event => { event.preventDefault(); answer($("typed").value); };
document.addEventListener("keydown", event => {
  const asking = screen.asking;
  if (!asking || document.activeElement === $("typed") && $("typed").value) return;
  const n = Number(event.key);
  if (n >= 1 && n <= asking.choices.length) { event.preventDefault(); answer(asking.choices[n - 1]); }
});
