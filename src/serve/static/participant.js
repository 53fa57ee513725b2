// The participant's page: one grid of the current generation, collect/save toggles, submit.
// The private token is the page's own path (/p/TOKEN); every request carries it.
"use strict";
const token = location.pathname.split("/")[2];
const api = "/api/p/" + token;
const $ = (id) => document.getElementById(id);
let shown = null;          // the generation whose cards are built (null: none yet)
let highest = 0;           // the highest generation any answer named: never go back below it
let choice = new Map();    // card number -> "collect" | "save"
let saved = null;          // the choice as last stored by the server (JSON text)
let confirmNone = false;
let sending = false;       // a submit is on its way
let offline = false;       // the last poll could not reach the server
let started = false;       // a first answer has been shown
let waiting = false;       // the "next round is being prepared" notice is on screen
let syncedFrom = 0;        // polls numbered below this were sent before the last submit ended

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

// A choice as text, as the server keeps it: sorted, every save also a collect.
const asText = (c) => {
  const up = (a, b) => a - b;
  return JSON.stringify({ collect: [...new Set([...c.collect, ...c.save])].sort(up), save: [...c.save].sort(up) });
};
// Choices on screen that the server does not have.
const unsent = () => shown !== null && asText(current()) !== (saved ?? asText({ collect: [], save: [] }));

function refresh() {
  for (const li of $("grid").children) {
    const n = Number(li.dataset.card), c = choice.get(n);
    li.className = "card" + (c === "save" ? " saved" : c ? " collected" : "");
    li.querySelector(".collect").setAttribute("aria-pressed", String(c !== undefined));
    li.querySelector(".save").setAttribute("aria-pressed", String(c === "save"));
  }
  const { collect, save } = current();
  const changed = asText({ collect, save }) !== saved;
  $("summary").textContent = `${collect.length} collected, ${save.length} saved` +
    (saved !== null && !changed ? " (submitted)" : "");
  $("submit").textContent = sending ? "Sending…" : confirmNone ? "Yes, I liked none of them" :
    saved === null ? "Submit" : "Submit changes";
  $("submit").disabled = shown === null || waiting || sending ||
    (saved !== null && !changed && !confirmNone);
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
    // The GIF's own size: the page scales it to the card's width, keeping its proportions.
    img.width = state.size[0];
    img.height = state.size[1];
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

// Shows the server's choices (`state` of a submitted round).
function adopt(state) {
  choice = new Map();
  for (const n of state.collect) choice.set(n, "collect");
  for (const n of state.save) choice.set(n, "save");
  saved = asText(state);
}

function show(state, fresh) {
  $("title").textContent = "Rate the faces — round " + state.generation;
  const wait = state.state === "wait";
  const first = !started;
  started = true;
  // Why choices on screen will not count: the round they were made in ended unsent.
  // (Not while a submit is out: its answer says whether the choices counted.)
  const lost = () => shown !== null && !sending && unsent() ? `Round ${shown} ended before your ` +
    `${saved === null ? "choices were" : "last changes were"} sent; they were not counted.` : "";
  $("wait").hidden = !wait;
  $("grid").hidden = wait;
  $("bar").hidden = wait;
  $("help").hidden = wait;
  if (wait) {
    // The cards stay built (and the choices kept) in case the same round goes on.
    if (!waiting) {
      // Thanks only to those who submitted the round that ended.
      $("wait-title").textContent = saved !== null || sending ? "Thank you" :
        first ? "Please wait" : "This round has ended";
      const why = lost();
      say(why, why !== "");
      waiting = true;
    }
    refresh();
    return;
  }
  const resumed = waiting && shown === state.generation;
  waiting = false;
  const submitted = state.state === "submitted";
  if (shown !== state.generation) {
    const why = lost();
    shown = state.generation;
    confirmNone = false;
    saved = null;
    choice = new Map();
    if (submitted) adopt(state);
    build(state);
    if (why) say(why + ` Round ${shown} has started.`, true);
    else if (saved !== null) say("You already submitted this round; your choices are shown. You can change them until the next round starts.");
    else say(first ? "" : `Round ${shown} has started.`);
    if (!first) window.scrollTo(0, 0);
    refresh();
    return;
  }
  // The same round goes on after a pause (an advance that did not happen): as it was.
  if (resumed) {
    say("");
    refresh();
  }
  // Another window of the same link submitted other choices: the server's count.
  if (submitted && fresh && !sending && asText(state) !== saved) {
    if (!unsent()) {
      adopt(state);
      say("Your choices were changed in another window; they are shown here.");
    } else {
      saved = asText(state);
      say("Your choices were changed in another window. Press Submit to keep the ones shown here instead.");
    }
    refresh();
  }
}

let asked = 0, answered = 0; // numbers of the polls sent and of the newest one shown
async function load() {
  const mine = ++asked;
  let state;
  try {
    const r = await fetch(api, { cache: "no-store" });
    state = await r.json();
    if (!r.ok) throw new Error(state.error || r.statusText);
  } catch (e) {
    if (mine > answered) {
      offline = true;
      say("Cannot reach the study server (" + e.message + "). Retrying…", true);
    }
    return;
  }
  // An answer overtaken by a newer one, or one from before a round this page has seen.
  if (mine < answered || state.generation < highest) return;
  answered = mine;
  highest = state.generation;
  if (offline) {
    offline = false;
    say("");
  }
  show(state, mine >= syncedFrom);
}

async function submit() {
  if (shown === null || waiting || sending) return;
  const { collect, save } = current();
  if (collect.length === 0 && !confirmNone) {
    confirmNone = true;
    say("You have not chosen any face. If you liked none of them, press the button again.");
    refresh();
    $("submit").focus();
    return;
  }
  sending = true;
  refresh();
  const generation = shown;
  try {
    const r = await fetch(api + "/submit", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ generation, collect, save }),
    });
    const body = await r.json().catch(() => ({}));
    if (r.status === 409) {
      throw new Error(`round ${generation} has ended, so these choices were not counted. The page shows the next round as soon as it is ready.`);
    }
    if (!r.ok) throw new Error(body.error || r.statusText);
    confirmNone = false;
    if (shown === generation) {
      saved = asText({ collect, save });
      say("Saved. Thank you! Please wait for the next round: this page updates by itself. You can still change your choices until then.");
    } else {
      // The next round came while the answer was on its way: these choices counted for theirs.
      say(`Saved: your choices for round ${generation} count. Round ${shown} has started.`);
    }
  } catch (e) {
    say("Not saved: " + e.message, true);
  }
  sending = false;
  syncedFrom = asked + 1;
  refresh();
  // The button may be disabled now: keep the keyboard where the answer is.
  $("status").focus();
}

$("submit").addEventListener("click", submit);
say("Loading the faces…");
// One poll at a time: the next starts 2 s after the last one ended.
(async function poll() {
  try { await load(); } finally { setTimeout(poll, 2000); }
})();
