// The researcher's page: participants, advance, render progress, charts, gallery, export.
// The admin token is the page's own path (/admin/TOKEN); every request carries it.
"use strict";
const token = location.pathname.split("/")[2];
const api = "/api/admin/" + token;
const $ = (id) => document.getElementById(id);
let drawn = null; // "generation/rendered" of the charts and gallery on screen
let said = null;  // the state an error was shown in: a later state clears it

function say(text, error) {
  $("status").textContent = text;
  $("status").className = error ? "error" : "";
  said = error ? "pending" : null;
}

function el(tag, text) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  return e;
}

async function post(path, body) {
  const r = await fetch(api + path, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body || {}),
  });
  const b = await r.json();
  if (!r.ok) throw new Error(b.error || r.statusText);
  return b;
}

function render(s) {
  $("title").textContent = `Study: generation ${s.generation}, arms ${s.arms.join(", ")}`;
  const people = $("people");
  people.textContent = "";
  for (const p of s.participants) {
    const tr = el("tr");
    tr.appendChild(el("td", p.name));
    tr.appendChild(el("td", p.submitted ? "yes, " + p.time : "not yet"));
    const a = el("a", location.origin + p.link);
    a.href = p.link;
    const td = el("td");
    td.appendChild(a);
    tr.appendChild(td);
    people.appendChild(tr);
  }
  $("count").textContent = `${s.submitted} of ${s.participants.length} submitted generation ${s.generation}.`;
  $("auto").checked = s.auto_advance;
  const busy = s.work.running !== null || s.advancing;
  if (!busy && $("status").textContent.startsWith("Advancing")) say("");
  // An error stays until the study moves on (a submit, a generation, the server back).
  const now = `${s.generation}/${s.submitted}/${busy}`;
  if (said === "pending") said = now;
  else if (said !== null && said !== now) say("");
  $("advance").disabled = busy;
  const work = $("work");
  work.textContent = "";
  if (s.work.running) {
    work.appendChild(el("p", "Working: " + s.work.running));
    for (const [arm, [done, total]] of Object.entries(s.work.progress)) {
      const p = el("p", arm + " ");
      const bar = el("progress");
      bar.max = total; bar.value = done;
      p.append(bar, ` ${done} / ${total}`);
      work.appendChild(p);
    }
  }
  if (s.work.error) work.appendChild(el("p", "Last job failed: " + s.work.error));
  const key = s.generation + "/" + (s.gallery[0] && s.gallery[0].ids.length) + "/" + s.submitted;
  if (key !== drawn) {
    drawn = key;
    const charts = $("charts");
    charts.textContent = "";
    for (const m of ["f_mean", "f_max", "sim_i"]) {
      const img = el("img");
      img.src = `${api}/chart/${m}?v=${encodeURIComponent(key)}`;
      img.alt = m + " by generation, one line per arm";
      charts.appendChild(img);
    }
    const gallery = $("gallery");
    gallery.textContent = "";
    for (const g of s.gallery) {
      const div = el("div");
      div.className = "arm";
      div.appendChild(el("h3", g.arm));
      const ul = el("ul");
      g.ids.forEach((id, i) => {
        const li = el("li"), fig = el("figure"), img = el("img");
        img.src = g.srcs[i];
        img.alt = g.arm + " " + id;
        fig.append(img, el("figcaption", id));
        li.appendChild(fig);
        ul.appendChild(li);
      });
      if (g.ids.length === 0) div.appendChild(el("p", "rendering…"));
      div.appendChild(ul);
      gallery.appendChild(div);
    }
  }
}

let asked = 0, answered = 0; // numbers of the requests sent and of the newest one drawn
async function load() {
  const mine = ++asked;
  try {
    const r = await fetch(api, { cache: "no-store" });
    const s = await r.json();
    if (!r.ok) throw new Error(s.error || r.statusText);
    // An answer overtaken by a newer one (a button's reload beside the poll) is old news.
    if (mine < answered) return;
    answered = mine;
    render(s);
  } catch (e) {
    if (mine < answered) return;
    say("Cannot reach the study server (" + e.message + "). Retrying…", true);
    said = "offline";
  }
}

$("advance").addEventListener("click", async () => {
  try { await post("/advance"); say("Advancing: breeding and rendering the next generation."); }
  catch (e) { say("Cannot advance: " + e.message, true); }
  load();
});
$("auto").addEventListener("change", async () => {
  try { await post("/auto-advance", { on: $("auto").checked }); say(""); }
  catch (e) { say("Cannot change auto-advance: " + e.message, true); }
  load();
});
$("csv").href = api + "/export.csv";
$("json").href = api + "/export.json";
// One poll at a time: the next starts 2 s after the last one ended.
(async function poll() {
  try { await load(); } finally { setTimeout(poll, 2000); }
})();
