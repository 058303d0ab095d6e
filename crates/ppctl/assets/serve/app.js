// The page of `ppctl serve` (docs/serve.md): a slider a key, each move a run by the server's
// /api/run (the run `ppctl run --set KEY=VALUE` makes), redrawn with uPlot.
//
// window.ppctl holds the page's state for tests and for the curious: `answer` (the last run's
// JSON), `plotted` (the arrays given to the e(t) plot), `drawn` (the overrides of the run
// drawn, as JSON), `runs` (runs drawn), `lastRedrawMs` (from the input that asked for the run
// to the frame after it was drawn), `tuned` (the last /api/tune answer: the search "Tune" asked
// for) and `tunedSet` (the overrides it gave the page, its values at four significant digits, as
// JSON; null if it gave none). Which keys get a slider, and the controller kinds, are the
// server's: `slider` on each row of /api/keys, and /api/kinds.
"use strict";

const page = {
  id: Math.random().toString(36).slice(2),
  scenario: "",
  set: {},
  compare: "",
  rows: [],
  answer: null,
  other: null,
  plotted: null,
  runs: 0,
  lastRedrawMs: null,
  inputAt: null,
  tuned: null,
  tunedSet: null,
};
window.ppctl = page;

const $ = (id) => document.getElementById(id);

// The launch's token, from the address `ppctl serve` printed (`?token=…`): every API request
// carries it, so that no other page can drive the server.
const TOKEN = new URLSearchParams(location.search).get("token") || "";

/** A request to the API, with the token. */
function api(path, options = {}) {
  return fetch(path, { ...options, headers: { ...(options.headers || {}), "x-ppctl-token": TOKEN } });
}

function element(tag, className, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
}

/** `v` at four significant digits: a slider's value, a tuned gain's in its field. */
function digits4(v) {
  return Number(v.toPrecision(4));
}

/** A number for a label: four significant digits. */
function short(v) {
  if (v === null || v === undefined) return "—";
  if (typeof v !== "number") return String(v);
  const a = Math.abs(v);
  if (a !== 0 && (a >= 1e5 || a < 1e-3)) return v.toExponential(3);
  return String(digits4(v));
}

function status(text) {
  $("status").textContent = text;
}

// ---- the state in the URL: #scenario=NAME&set=JSON&compare=KIND ----

function readHash() {
  const p = new URLSearchParams(location.hash.slice(1));
  let set = {};
  try {
    set = JSON.parse(p.get("set") || "{}");
  } catch (_) {
    set = {};
  }
  return { scenario: p.get("scenario"), set, compare: p.get("compare") || "" };
}

function writeHash() {
  const p = new URLSearchParams();
  p.set("scenario", page.scenario);
  if (Object.keys(page.set).length) p.set("set", JSON.stringify(page.set));
  if (page.compare) p.set("compare", page.compare);
  history.replaceState(null, "", "#" + p.toString());
}

// ---- the API ----

async function post(path, body, signal) {
  const r = await api(path, {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify(body),
    signal,
  });
  const json = await r.json().catch(() => ({ error: r.statusText, key: null }));
  return { status: r.status, body: json };
}

async function loadKeys() {
  const q = new URLSearchParams({ scenario: page.scenario, set: JSON.stringify(page.set) });
  const r = await api("/api/keys?" + q);
  const json = await r.json().catch(() => ({ error: r.statusText }));
  if (!r.ok) {
    showError(json);
    return json;
  }
  page.rows = json.keys;
  page.limits = json.limits;
  buildControls();
  return true;
}

/** Loads the keys with the overrides of the page's address, dropping each one refused (by the
 * key the server names) until the rest are taken; the overrides dropped, with why. */
async function loadKeysDropping() {
  const dropped = [];
  for (;;) {
    const answer = await loadKeys();
    if (answer === true) return dropped;
    const key = answer.key;
    const gone = Object.keys(page.set).filter((k) => key && (k === key || k.startsWith(key + ".") || key.startsWith(k + ".")));
    if (gone.length === 0) {
      // Not one override's fault: the scenario as written.
      dropped.push(...Object.keys(page.set).map((k) => `${k} = ${JSON.stringify(page.set[k])}`));
      page.set = {};
      if ((await loadKeys()) !== true) return null;
      dropped.push("(" + answer.error + ")");
      return dropped;
    }
    for (const k of gone) {
      dropped.push(`${k} = ${JSON.stringify(page.set[k])} (${answer.error})`);
      delete page.set[k];
    }
  }
}

// ---- the controls: one slider and field a number of each key the key table marks `slider` ----

function groupOf(key) {
  if (key === "controller.ts" || key.startsWith("controller.funnel.")) return "Funnel";
  if (key.startsWith("controller.")) return "Controller";
  if (key.startsWith("sampled.")) return "Digital loop";
  return "Plant, actuator, disturbance";
}

/** The slider's scale for a key of value `v`: the key table's range where finite. */
function scaleOf(key, row, v) {
  if (key === "sampled.rate") return { lo: 20, hi: 10000, log: true };
  if (key.startsWith("sampled.noise_std")) return { lo: 0, hi: 0.01, log: false };
  const lo = row.min;
  const hi = row.max;
  const finite = (x) => typeof x === "number" && Number.isFinite(x);
  if (finite(lo) && finite(hi)) return { lo, hi, log: lo > 0 && hi / lo > 100 };
  if (v > 0 && (!finite(lo) || lo >= 0)) return { lo: v / 10, hi: v * 10, log: true };
  const w = Math.max(1, Math.abs(v));
  return { lo: finite(lo) ? Math.max(lo, v - w) : v - w, hi: finite(hi) ? Math.min(hi, v + w) : v + w, log: false };
}

const STEPS = 1000;

function toValue(s, p) {
  const u = p / STEPS;
  const v = s.log ? s.lo * Math.pow(s.hi / s.lo, u) : s.lo + u * (s.hi - s.lo);
  return digits4(v);
}

function toPosition(s, v) {
  if (!Number.isFinite(v)) return 0;
  const u = s.log ? Math.log(v / s.lo) / Math.log(s.hi / s.lo) : (v - s.lo) / (s.hi - s.lo);
  return Math.round(Math.min(1, Math.max(0, u)) * STEPS);
}

function control(row, key, value) {
  const box = element("div", "key");
  box.dataset.key = key;
  const id = "key-" + key.replace(/[^a-z0-9]/gi, "-");
  const label = element("label", "", key);
  label.htmlFor = id;
  label.title = row.meaning;
  const s = scaleOf(key, row, value);
  const slider = element("input");
  slider.type = "range";
  slider.min = 0;
  slider.max = STEPS;
  slider.step = 1;
  slider.value = toPosition(s, value);
  slider.setAttribute("aria-label", key + " slider");
  slider.dataset.key = key;
  const field = element("input");
  field.type = "text";
  field.id = id;
  field.value = String(value);
  field.dataset.key = key;
  field.setAttribute("aria-label", key);
  slider.addEventListener("input", () => {
    const v = toValue(s, Number(slider.value));
    field.value = String(v);
    page.set[key] = v;
    page.inputAt = performance.now();
    schedule();
  });
  field.addEventListener("change", () => {
    const text = field.value.trim();
    const v = Number(text);
    page.set[key] = text !== "" && Number.isFinite(v) ? v : text;
    if (Number.isFinite(v)) slider.value = toPosition(s, v);
    page.inputAt = performance.now();
    schedule();
  });
  const rowBox = element("div", "row");
  rowBox.append(slider, field);
  box.append(label, rowBox, element("div", "range", `${short(s.lo)} … ${short(s.hi)}${s.log ? " (log)" : ""} · ${row.range}`));
  return box;
}

function buildControls() {
  const box = $("controls");
  box.textContent = "";
  const groups = new Map(
    ["Funnel", "Controller", "Plant, actuator, disturbance", "Digital loop"].map((g) => [g, []]),
  );
  let sampled = false;
  for (const row of page.rows) {
    if (row.key === "controller.kind") $("kind").value = row.value;
    if (row.key === "sampled.rate") sampled = true;
    if (!row.slider) continue;
    const v = row.value;
    const entries = Array.isArray(v) ? v.map((x, i) => [`${row.key}.${i}`, x]) : [[row.key, v]];
    for (const [key, x] of entries) {
      if (typeof x === "number") groups.get(groupOf(key)).push(control(row, key, x));
    }
  }
  if (!sampled || "sampled.rate" in page.set) {
    // A continuous scenario: a digital loop on demand (the keys of [sampled] appear with it).
    const toggle = element("label", "", " sample the controller (a digital loop)");
    const check = element("input");
    check.type = "checkbox";
    check.checked = "sampled.rate" in page.set;
    toggle.prepend(check);
    check.addEventListener("change", async () => {
      if (check.checked) page.set["sampled.rate"] = 1000;
      else for (const k of Object.keys(page.set)) if (k.startsWith("sampled.")) delete page.set[k];
      await loadKeys();
      schedule();
    });
    groups.get("Digital loop").unshift(toggle);
  }
  for (const [name, items] of groups) {
    if (!items.length) continue;
    const set = element("fieldset");
    set.append(element("legend", "", name), ...items);
    box.append(set);
  }
}

// ---- runs ----

let inFlight = null;
let frame = null;

function schedule() {
  if (frame !== null) return;
  frame = requestAnimationFrame(() => {
    frame = null;
    run();
  });
}

/** The overrides every controller of a comparison takes: not the main law's own keys. */
function commonSet() {
  const out = {};
  for (const [k, v] of Object.entries(page.set)) {
    const own = k === "controller" || (k.startsWith("controller.") && !k.startsWith("controller.funnel.") && k !== "controller.ts");
    if (!own) out[k] = v;
  }
  return out;
}

async function run() {
  writeHash();
  if (inFlight) inFlight.abort();
  const ctl = new AbortController();
  inFlight = ctl;
  const started = page.inputAt ?? performance.now();
  page.inputAt = null;
  const asked = JSON.stringify(page.set);
  status("running…");
  let main;
  let other = null;
  try {
    const calls = [post("/api/run", { scenario: page.scenario, set: page.set, page: page.id }, ctl.signal)];
    if (page.compare) {
      calls.push(
        post(
          "/api/compare",
          { scenario: page.scenario, set: commonSet(), controllers: [page.compare], page: page.id + "-compare" },
          ctl.signal,
        ),
      );
    }
    [main, other] = await Promise.all(calls);
  } catch (e) {
    if (e.name !== "AbortError") status("error: " + e);
    return;
  }
  if (ctl !== inFlight || main.status === 409) return;
  inFlight = null;
  if (main.status !== 200) {
    showError(main.body);
    status("refused");
    return;
  }
  clearError();
  page.answer = main.body;
  page.other = other && other.status === 200 ? other.body : null;
  if (other && other.status !== 200) $("message").textContent = "compare: " + other.body.error;
  draw();
  showResult();
  page.drawn = asked;
  // The line of the last search stays, greyed once the overrides are no longer its values.
  $("tuned").classList.toggle("stale", asked !== page.tunedSet);
  await new Promise((r) => requestAnimationFrame(() => r()));
  page.lastRedrawMs = performance.now() - started;
  page.runs += 1;
  $("timing").textContent = `input to redrawn plots: ${page.lastRedrawMs.toFixed(0)} ms`;
  status("done");
}

function showError(body) {
  clearError();
  $("message").textContent = body.error || "error";
  $("outcome").textContent = "refused";
  $("outcome").className = "failed";
  // What is drawn is no longer this input's run: faded, and no metrics shown for it.
  $("plots").classList.add("stale");
  $("metrics").textContent = "";
  $("provenance").textContent = page.answer ? "plots: the last run accepted, not this input" : "";
  if (body.key) {
    for (const k of document.querySelectorAll(".key")) {
      const key = k.dataset.key;
      if (key === body.key || key.startsWith(body.key + ".")) k.classList.add("error");
    }
  }
}

function clearError() {
  $("message").textContent = "";
  $("plots").classList.remove("stale");
  for (const k of document.querySelectorAll(".key.error")) k.classList.remove("error");
}

function showResult() {
  const a = page.answer;
  $("outcome").textContent = a.describe;
  $("outcome").className = a.outcome;
  const left = a.funnel_left_at;
  if (a.outcome === "left" && left !== null && left !== undefined) {
    // The recorded sample where e first lay outside: its value and the bounds there (a run
    // that stopped says its own in its reason, at the instant it stopped).
    const c = a.columns;
    let i = c.t.findIndex((t) => t >= left - 1e-12);
    if (i < 0) i = c.t.length - 1;
    $("outcome").textContent += ` · e = ${short(c.e[i])} against (${short(c.lower[i])}, ${short(c.upper[i])}) at t = ${short(c.t[i])}`;
  }
  if (a.reason) $("message").textContent = a.reason;
  const table = $("metrics");
  table.textContent = "";
  for (const [name, value] of Object.entries(a.metrics || {})) {
    const tr = element("tr");
    tr.append(element("td", "", name), element("td", "", short(value)));
    table.append(tr);
  }
  $("provenance").textContent = a.provenance;
  // The compared law's own outcome, in its colour, as `ppctl compare` gives it.
  const law = page.other && page.other.laws[0];
  const other = $("compare-outcome");
  other.textContent = law ? `${law.name}: ${law.describe}` : "";
  other.className = law ? law.outcome : "";
  other.title = law && law.reason ? law.reason : "";
}

// ---- tuning: the search `ppctl tune SCENARIO.toml` makes, then the sliders take its best ----

/** What a search found, in a line: how many of its candidates were feasible and the best's
 * IAE and peak |u|; or, none feasible, the least violating one's outcome and the constraints
 * it breaks. */
function tunedLine(t) {
  const metrics = `iae ${short(t.iae)}, peak |u| ${short(t.peak_abs_u)}`;
  if (t.feasible_found) return `tuned: ${t.feasible} of ${t.evaluations} feasible; ${metrics}`;
  const broken = (t.constraints || []).filter((c) => !c.holds).map((c) => c.name);
  return (
    `tuned: none of ${t.evaluations} feasible (the least violating: ${t.describe}, ${metrics}, ` +
    `breaking ${broken.join(", ") || "a constraint"}); the fields keep their values`
  );
}

/** A search's overrides `set` with each value it found (`values`, keyed `controller.k.0`) at
 * four significant digits, as a slider would give it: a field shows 2.967, not
 * 2.967496921053118, and the next run takes what the field shows. The other overrides are the
 * page's own and stay as they were. */
function rounded(set, values) {
  const out = {};
  for (const [k, v] of Object.entries(set)) {
    if (typeof v === "number" && k in values) out[k] = digits4(v);
    else if (Array.isArray(v)) out[k] = v.map((x, i) => (typeof x === "number" && `${k}.${i}` in values ? digits4(x) : x));
    else out[k] = v;
  }
  return out;
}

/** "Tune": a search of the main gains from the current values and overrides (the server's
 * small budget); a feasible best goes into the overrides (at four significant digits), so the
 * fields show it, and runs. A slider moved meanwhile supersedes the search (the server cuts
 * it, 409). */
async function tune() {
  const button = $("tune");
  button.disabled = true;
  writeHash();
  const asked = JSON.stringify(page.set);
  const budget = (page.limits && page.limits.tune_budget) || "";
  status(`tuning… (${budget} evaluations)`);
  $("tuned").textContent = "";
  let r;
  try {
    r = await post("/api/tune", { scenario: page.scenario, set: page.set, page: page.id });
  } catch (e) {
    status("error: " + e);
    return;
  } finally {
    button.disabled = false;
  }
  if (r.status === 409) {
    // The page's newer run cut it; that run's status stands.
    $("tuned").textContent = "tuning cut: a newer run from this page";
    return;
  }
  if (r.status !== 200) {
    // The plots are still this input's run: only the search was refused.
    $("message").textContent = "tune: " + r.body.error;
    status("tune refused");
    return;
  }
  page.tuned = r.body;
  $("tuned").textContent = tunedLine(r.body);
  $("tuned").classList.remove("stale");
  if (JSON.stringify(page.set) !== asked) {
    $("tuned").textContent += " (not taken: the overrides changed meanwhile)";
    return;
  }
  if (!r.body.feasible_found) {
    status("tuned: none feasible");
    return;
  }
  page.set = rounded(r.body.set, r.body.values);
  page.tunedSet = JSON.stringify(page.set);
  if ((await loadKeys()) === true) await run();
}

// ---- plots ----

const charts = {};
const COLOURS = { main: "#1f77b4", bound: "#7f7f7f", other: "#d62728", second: "#2ca02c", mark: "#333333" };

function chart(id, title, yLabel, series, data) {
  const el = $(id);
  const signature = JSON.stringify(series.map((s) => s.label));
  const old = charts[id];
  if (old && old.signature === signature) {
    old.plot.setData(data);
    return;
  }
  if (old) old.plot.destroy();
  const opts = {
    title,
    width: Math.max(320, el.clientWidth || 640),
    height: 200,
    scales: { x: { time: false } },
    axes: [{ label: "t (s)" }, { label: yLabel, size: 64 }],
    series: [{ label: "t" }, ...series],
    hooks: { draw: [markEnd] },
  };
  charts[id] = { signature, plot: new uPlot(opts, data, el) };
}

/** The vertical lines a plot carries, as the command line's figures: where the run (and the
 * compared law, in its colour) left its funnel or stopped, dotted; the funnel's t_s, dashed. */
function marks() {
  const a = page.answer;
  const law = page.other && page.other.laws[0];
  const out = [];
  if (a && a.ts !== null && a.ts !== undefined) out.push({ t: a.ts, colour: COLOURS.bound, dash: [8, 4] });
  if (a && a.end_mark !== null && a.end_mark !== undefined) out.push({ t: a.end_mark, colour: COLOURS.mark, dash: [3, 3] });
  if (law && law.end_mark !== null && law.end_mark !== undefined) out.push({ t: law.end_mark, colour: COLOURS.other, dash: [3, 3] });
  return out;
}

function markEnd(u) {
  const ctx = u.ctx;
  for (const m of marks()) {
    const x = u.valToPos(m.t, "x", true);
    if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) continue;
    ctx.save();
    ctx.strokeStyle = m.colour;
    ctx.setLineDash(m.dash);
    ctx.lineWidth = 1.5 * devicePixelRatio;
    ctx.beginPath();
    ctx.moveTo(x, u.bbox.top);
    ctx.lineTo(x, u.bbox.top + u.bbox.height);
    ctx.stroke();
    ctx.restore();
  }
}

function draw() {
  const c = page.answer.columns;
  const law = page.other && page.other.laws[0];
  const overlay = (data, series, column, label) => {
    if (!law) return [data, series];
    return [uPlot.join([data, [law.t, law[column]]]), [...series, { label: `${label} (${law.name})`, stroke: COLOURS.other }]];
  };
  let [e, eSeries] = overlay(
    [c.t, c.e, c.lower, c.upper],
    [
      { label: "e", stroke: COLOURS.main },
      { label: "lower", stroke: COLOURS.bound, dash: [6, 4] },
      { label: "upper", stroke: COLOURS.bound, dash: [6, 4] },
    ],
    "e",
    "e",
  );
  page.plotted = { t: e[0], e: e[1], lower: e[2], upper: e[3], marks: marks() };
  chart("plot-e", "e(t) and the funnel", "e", eSeries, e);
  const [y, ySeries] = overlay(
    [c.t, c.x1, c.yd],
    [
      { label: "y = x1", stroke: COLOURS.main },
      { label: "y_d", stroke: COLOURS.bound, dash: [6, 4] },
    ],
    "x1",
    "x1",
  );
  chart("plot-y", "output and reference", "y", ySeries, y);
  const [u, uSeries] = overlay(
    [c.t, c.u, c.mu],
    [
      { label: "u", stroke: COLOURS.main },
      { label: "μ (before the actuator)", stroke: COLOURS.second },
    ],
    "u",
    "u",
  );
  chart("plot-u", "control", "u", uSeries, u);
  if (!c.fbar) {
    // A plant FMU's f is not known, so neither is f̄: the run has no such column.
    if (charts["plot-f"]) charts["plot-f"].plot.destroy();
    delete charts["plot-f"];
    $("plot-f").textContent = "f̄: not known for a plant FMU, so not drawn.";
    return;
  }
  if (!charts["plot-f"]) $("plot-f").textContent = "";
  const f = c.fhat ? [c.t, c.fbar, c.fhat] : [c.t, c.fbar];
  const fSeries = [{ label: "f̄", stroke: COLOURS.main }];
  if (c.fhat) fSeries.push({ label: "f̂", stroke: COLOURS.other });
  chart("plot-f", c.fhat ? "f̄ and its estimate f̂" : "f̄ (this law has no estimate)", "f", fSeries, f);
}

// ---- downloads ----

function download(name, text, type) {
  const a = element("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function csv() {
  const a = page.answer;
  const names = a.names;
  const lines = [names.join(",")];
  const n = a.columns.t.length;
  for (let i = 0; i < n; i++) lines.push(names.map((k) => String(a.columns[k][i])).join(","));
  return lines.join("\n") + "\n";
}

// ---- start ----

async function choose(kind) {
  // Another kind: its own defaults, the scenario's funnel, t_s and slope (as a comparison does).
  const value = (key) => (page.rows.find((r) => r.key === key) || {}).value;
  const funnel = {};
  for (const r of page.rows) if (r.key.startsWith("controller.funnel.")) funnel[r.key.slice(18)] = r.value;
  const kept = {};
  for (const [k, v] of Object.entries(page.set)) if (!k.startsWith("controller")) kept[k] = v;
  kept.controller = { kind, ts: value("controller.ts"), slope: value("controller.slope"), funnel };
  page.set = kept;
  if ((await loadKeys()) === true) schedule();
}

async function init() {
  const r = await api("/api/scenarios");
  const list = await r.json();
  if (!r.ok) {
    $("message").textContent = list.error;
    status("refused");
    return;
  }
  const pick = $("scenario");
  for (const s of list) {
    const o = element("option", "", s.name);
    o.value = s.name;
    o.title = s.description || s.origin;
    pick.append(o);
  }
  // The controller kinds, as the server's registry lists them.
  const kinds = await (await api("/api/kinds")).json();
  for (const k of kinds) {
    for (const select of [$("kind"), $("compare")]) {
      select.append(Object.assign(element("option", "", k.name), { value: k.name, title: k.summary }));
    }
  }
  const h = readHash();
  page.scenario = list.some((s) => s.name === h.scenario) ? h.scenario : list[0].name;
  page.set = h.set;
  page.compare = h.compare;
  pick.value = page.scenario;
  $("compare").value = page.compare;
  pick.addEventListener("change", async () => {
    page.scenario = pick.value;
    page.set = {};
    $("tuned").textContent = "";
    if ((await loadKeys()) === true) schedule();
  });
  $("kind").addEventListener("change", () => choose($("kind").value));
  $("compare").addEventListener("change", () => {
    page.compare = $("compare").value;
    schedule();
  });
  $("tune").addEventListener("click", tune);
  $("reset").addEventListener("click", async () => {
    page.set = {};
    if ((await loadKeys()) === true) schedule();
  });
  $("download-toml").addEventListener("click", () => {
    if (page.answer) download(`${page.scenario}.toml`, page.answer.scenario, "application/toml");
  });
  $("download-csv").addEventListener("click", () => {
    if (page.answer) download(`${page.scenario}-trajectory.csv`, csv(), "text/csv");
  });
  // An override of the address that the scenario refuses is dropped, and the page says so:
  // every field then shows a value the next run uses.
  const dropped = await loadKeysDropping();
  if (dropped === null) return;
  await run();
  if (dropped.length) {
    page.dropped = dropped;
    const said = $("message").textContent;
    $("message").textContent = "dropped from the address: " + dropped.join("; ") + (said ? " · " + said : "");
  }
}

init();
