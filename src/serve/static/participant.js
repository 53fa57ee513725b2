// The participant's page: one grid of the current generation, collect/save toggles, submit.
// The private token is the page's own path (/p/TOKEN); every request carries it.
"use strict";
const token = location.pathname.split("/")[2];
const api = "/api/p/" + token;
const $ = (id) => document.getElementById(id);
let shown = null;          // the generation on screen
let choice = new Map();    // card number -> "collect" | "save"
let saved = null;          // the choice as last stored by the server (JSON text)
let confirmNone = false;

function say(text, error) {
  $("status").textContent = text;
  $("status").className = error ? "error" : "";
}

function current() {
  const collect = [], save = [];
  for (const [n, c] of [...choice.entries()].sort((a, b) => a[0] - b[0])) {
    collect.push(n);
    if (c === "save") save.push(n);
  }
  return { collect, save };
}

function refresh() {
  for (const li of $("grid").children) {
    const n = Number(li.dataset.card), c = choice.get(n);
    li.className = "card" + (c === "save" ? " saved" : c ? " collected" : "");
    li.querySelector(".collect").setAttribute("aria-pressed", String(c !== undefined));
    li.querySelector(".save").setAttribute("aria-pressed", String(c === "save"));
  }
  const { collect, save } = current();
  const changed = JSON.stringify({ collect, save }) !== saved;
  $("summary").textContent = `${collect.length} collected, ${save.length} saved` +
    (saved !== null && !changed ? " (submitted)" : "");
  $("submit").textContent = confirmNone ? "Yes, I liked none of them" :
    saved === null ? "Submit" : "Submit changes";
  $("submit").disabled = saved !== null && !changed && !confirmNone;
}

function toggle(n, what) {
  const c = choice.get(n);
  if (what === "save") {
    if (c === "save") choice.set(n, "collect"); else choice.set(n, "save");
  } else {
    if (c) choice.delete(n); else choice.set(n, "collect");
  }
  confirmNone = false;
  refresh();
}

function build(state) {
  const grid = $("grid");
  grid.textContent = "";
  for (const card of state.cards) {
    const li = document.createElement("li");
    li.dataset.card = card.card;
    const h = document.createElement("h3");
    h.textContent = "Face " + card.card;
    const img = document.createElement("img");
    img.src = card.src;
    img.alt = "Animated face " + card.card;
    img.width = Math.max(256, state.size[0]);
    img.height = Math.max(256, state.size[1]);
    const row = document.createElement("div");
    row.className = "choices";
    for (const [cls, label] of [["collect", "Collect"], ["save", "Save"]]) {
      const b = document.createElement("button");
      b.type = "button";
      b.className = cls;
      b.textContent = label;
      b.setAttribute("aria-label", label + " face " + card.card);
      b.addEventListener("click", () => toggle(card.card, cls));
      row.appendChild(b);
    }
    li.append(h, img, row);
    grid.appendChild(li);
  }
}

async function load() {
  let state;
  try {
    const r = await fetch(api, { cache: "no-store" });
    state = await r.json();
    if (!r.ok) throw new Error(state.error || r.statusText);
  } catch (e) {
    say("Cannot reach the study server (" + e.message + "). Retrying…", true);
    return;
  }
  $("title").textContent = "Rate the faces — round " + state.generation;
  const waiting = state.state === "wait";
  $("wait").hidden = !waiting;
  $("grid").hidden = waiting;
  $("bar").hidden = waiting;
  $("help").hidden = waiting;
  if (waiting) { shown = null; say(""); return; }
  if (shown !== state.generation) {
    shown = state.generation;
    choice = new Map();
    for (const n of state.collect) choice.set(n, "collect");
    for (const n of state.save) choice.set(n, "save");
    saved = state.state === "submitted" ? JSON.stringify({ collect: state.collect, save: state.save }) : null;
    confirmNone = false;
    build(state);
    say(saved !== null ? "You already submitted this round; your choices are shown. You can change them until the next round starts." : "");
    refresh();
  }
}

async function submit() {
  const { collect, save } = current();
  if (collect.length === 0 && !confirmNone) {
    confirmNone = true;
    say("You have not chosen any face. If you liked none of them, press the button again.");
    refresh();
    $("submit").focus();
    return;
  }
  $("submit").disabled = true;
  try {
    const r = await fetch(api + "/submit", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ generation: shown, collect, save }),
    });
    const body = await r.json();
    if (!r.ok) throw new Error(body.error || r.statusText);
    saved = JSON.stringify({ collect, save });
    confirmNone = false;
    say("Saved. Thank you! Please wait for the next round: this page updates by itself. You can still change your choices until then.");
  } catch (e) {
    say("Not saved: " + e.message, true);
  }
  refresh();
}

$("submit").addEventListener("click", submit);
load();
setInterval(load, 2000);
