// checkoutd operator page: plain DOM, one lane stream, no build step.
"use strict";

const $ = (id) => document.getElementById(id);
const state = {
  token: localStorage.getItem("checkoutd.token") || "",
  lanes: [],
  watchedLane: localStorage.getItem("checkoutd.lane") || "",
  checkout: null,   // the checkout resource shown
  lastSeq: {},      // checkout id -> last seq shown (for resuming the stream)
  ws: null,
  wsRetry: 500,
};

function money(cents) {
  if (cents === null || cents === undefined) return "—";
  const sign = cents < 0 ? "-" : "";
  const a = Math.abs(cents);
  return sign + Math.floor(a / 100) + "." + String(a % 100).padStart(2, "0");
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

// crypto.randomUUID exists only in secure contexts (https, localhost); a lane
// terminal reached over plain http on the store network still needs a key.
function newKey() {
  if (crypto.randomUUID) return crypto.randomUUID();
  return [...crypto.getRandomValues(new Uint8Array(16))].map((b) => b.toString(16).padStart(2, "0")).join("");
}

function say(text) { $("message").textContent = text || ""; }

function badge(node, text) {
  node.textContent = text;
  node.className = "badge " + text;
}

async function api(path, options = {}) {
  const headers = Object.assign({}, options.headers || {});
  if (state.token) headers.Authorization = "Bearer " + state.token;
  const res = await fetch(path, Object.assign({}, options, { headers }));
  const type = res.headers.get("Content-Type") || "";
  const body = type.includes("json") ? await res.json() : await res.text();
  if (!res.ok) {
    const detail = body && body.detail ? body.detail : res.statusText;
    const err = new Error(res.status + ": " + detail);
    err.status = res.status;
    throw err;
  }
  return body;
}

// Artifacts need the token, so they are fetched and shown as blob URLs.
async function showImage(img, url) {
  if (!url) return;
  try {
    const res = await fetch(url, { headers: { Authorization: "Bearer " + state.token } });
    if (!res.ok) return;
    const blob = await res.blob();
    if (img.dataset.blob) URL.revokeObjectURL(img.dataset.blob);
    img.dataset.blob = URL.createObjectURL(blob);
    // Tiny pictures (test fakes, small crops) are scaled up without blur.
    img.onload = () => img.classList.toggle("small", img.naturalWidth < 160);
    img.src = img.dataset.blob;
  } catch (e) { /* the next artifact will try again */ }
}

// ---- health and lanes ----

async function refreshHealth() {
  try {
    const res = await fetch("/v1/health");
    const h = await res.json();
    badge($("health"), h.status);
    $("health").title = "version " + h.version + "; plugins: " + h.plugins_loaded.join(", ");
  } catch (e) {
    badge($("health"), "offline");
  }
}

async function refreshLanes() {
  if (!state.token) { say("Enter a token to see the lanes."); return; }
  try {
    state.lanes = (await api("/v1/lanes")).lanes;
  } catch (e) {
    say(e.message);
    return;
  }
  if (!state.watchedLane || !state.lanes.some((l) => l.name === state.watchedLane)) {
    state.watchedLane = state.lanes.length ? state.lanes[0].name : "";
  }
  renderLanes();
  if (!state.ws && state.watchedLane) connectStream();
}

function renderLanes() {
  const box = $("lanes");
  box.replaceChildren();
  for (const lane of state.lanes) {
    const s = el("span", { class: "badge" });
    badge(s, lane.state);
    const div = el("div", { class: "lane" + (lane.name === state.watchedLane ? " watched" : ""), "data-lane": lane.name },
      el("span", { class: "name" }, lane.name), " ", s);
    if (lane.message) div.append(el("div", { class: "reason" }, lane.message));
    if (lane.current_checkout) div.append(el("div", { class: "mono" }, lane.current_checkout));
    const startBtn = el("button", { class: "start", onclick: () => startCheckout(lane.name) }, "Start checkout");
    startBtn.disabled = lane.state !== "idle";
    div.append(startBtn);
    if (lane.current_checkout) {
      div.append(el("button", { onclick: () => cancelCheckout(lane.current_checkout) }, "Cancel"));
    }
    if (lane.name !== state.watchedLane) {
      div.append(el("button", { onclick: () => watchLane(lane.name) }, "Watch"));
    }
    box.append(div);
  }
}

function watchLane(name) {
  state.watchedLane = name;
  localStorage.setItem("checkoutd.lane", name);
  if (state.ws) { state.ws.onclose = null; state.ws.close(); state.ws = null; }
  renderLanes();
  connectStream();
}

async function startCheckout(lane) {
  const body = { lane };
  const scene = $("scene").value.trim();
  if (scene) {
    try { body.scene = JSON.parse(scene); } catch (e) { say("Scene is not valid JSON: " + e.message); return; }
  }
  say("");
  try {
    const co = await api("/v1/checkouts", {
      method: "POST",
      headers: { "Content-Type": "application/json", "Idempotency-Key": newKey() },
      body: JSON.stringify(body),
    });
    if (lane !== state.watchedLane) watchLane(lane);
    showCheckout(co);
  } catch (e) {
    say("Start failed: " + e.message);
  }
  refreshLanes();
}

async function cancelCheckout(id) {
  try {
    showCheckout(await api("/v1/checkouts/" + encodeURIComponent(id) + ":cancel", { method: "POST" }));
  } catch (e) {
    say("Cancel failed: " + e.message);
  }
  refreshLanes();
}

// ---- the checkout shown ----
// Items and failures are kept by line / event seq, so the resource (GET) and the
// stream can arrive in any order without showing anything twice.

function newView(id) {
  return { id, state: "accepted", reason: "", stateSeq: 0, currency: "", items: new Map(), failures: new Map() };
}

function showCheckout(co) {
  if (!state.checkout || state.checkout.id !== co.id) startView(co.id, co.artifacts);
  const v = state.checkout;
  if (co.last_seq >= v.stateSeq) {
    v.state = co.state;
    v.reason = co.reason || "";
    v.stateSeq = co.last_seq;
  }
  v.currency = (co.totals && co.totals.currency) || v.currency;
  for (const it of co.items) v.items.set(it.line, it);
  for (const f of co.failures) v.failures.set(f.event_seq, f);
  render();
}

function startView(id, artifacts) {
  state.checkout = newView(id);
  $("events").replaceChildren();
  $("grasp-img").removeAttribute("src");
  $("crop-img").removeAttribute("src");
  const last = (kind) => [...(artifacts || [])].reverse().find((a) => a.kind === kind);
  if (last("grasp_overlay")) showImage($("grasp-img"), last("grasp_overlay").url);
  if (last("barcode_crop")) showImage($("crop-img"), last("barcode_crop").url);
}

function render() {
  const v = state.checkout;
  $("co-id").textContent = v.id;
  badge($("co-state"), v.state);
  $("co-reason").textContent = v.reason;
  const rows = $("items").tBodies[0];
  rows.replaceChildren();
  let total = 0;
  for (const it of [...v.items.values()].sort((a, b) => a.line - b.line)) {
    rows.append(el("tr", it.voided ? { class: "voided" } : {}, el("td", {}, it.line),
      el("td", {}, it.name || it.raw_text || "?"), el("td", { class: "mono" }, it.gtin14 || ""),
      el("td", { class: "num" }, money(it.price_cents))));
    if (!it.voided && it.price_cents) total += it.price_cents;
  }
  $("total").textContent = money(total) + " " + v.currency;
  const att = $("attention");
  att.replaceChildren();
  for (const f of v.failures.values()) if (f.needs_person) att.append(el("li", {}, f.kind + ": " + f.message));
  $("attention-actions").hidden = v.state !== "needs_attention";
}

async function resumeCheckout() {
  const v = state.checkout;
  if (!v) return;
  try {
    showCheckout(await api("/v1/checkouts/" + encodeURIComponent(v.id) + ":resume", { method: "POST" }));
  } catch (e) {
    say("Resume failed: " + e.message + (e.status === 403 ? " (needs an operator token)" : ""));
  }
}

function describe(e) {
  const p = e.payload || {};
  switch (e.type) {
    case "checkout.state": return "state " + p.state + (p.reason ? " (" + p.reason + ")" : "");
    case "grasp.planned": return "grasp planned, attempt " + p.attempt + ", " + p.count + " candidates";
    case "grasp.executed": case "item.lifted": return e.type + ": " + p.result;
    case "scan.view":
      return 'view ' + p.view + ' at ' + p.wrist_deg + '°' + (p.flipped ? ' flipped' : '') +
          (p.tilted ? ' tilted' : '') + (p.confirming ? ' (beside a lone reading)' : '') +
          ((p.reads || []).length ? ': ' + p.reads.map((r) => r.text).join(', ') : '');
    case "item.added": return "item " + p.line_no + ": " + (p.name || p.gtin14) + " " + money(p.price_cents);
    case "failure.recorded": return "failure " + p.kind + ": " + p.message;
    case "item.set_aside": return "item set aside for a person to scan: " + p.why;
    default: return e.type;
  }
}

function onEvent(e) {
  state.lastSeq[e.checkout_id] = e.seq;
  if (!state.checkout || state.checkout.id !== e.checkout_id) {
    // A new checkout on the watched lane: follow it, and fetch the whole resource.
    startView(e.checkout_id, []);
    api("/v1/checkouts/" + encodeURIComponent(e.checkout_id)).then(showCheckout).catch((err) => say(err.message));
  }
  const v = state.checkout;
  const cls = e.type === "failure.recorded" ? "failure" : e.type === "item.added" ? "item" : "";
  const list = $("events");
  list.append(el("li", { value: e.seq, class: cls }, describe(e)));
  while (list.children.length > 300) list.firstChild.remove();
  list.scrollTop = list.scrollHeight;
  const p = e.payload || {};
  if (e.type === "checkout.state") {
    if (e.seq >= v.stateSeq) {
      v.state = p.state;
      v.reason = p.reason || "";
      v.stateSeq = e.seq;
    }
    refreshLanes();
  } else if (e.type === "grasp.planned") {
    showImage($("grasp-img"), e.artifact_url);
  } else if (e.type === "item.added") {
    v.items.set(p.line_no, { line: p.line_no, name: p.name, raw_text: p.raw_text, gtin14: p.gtin14,
      price_cents: p.price_cents, voided: false });
    showImage($("crop-img"), e.artifact_url);
  } else if (e.type === "item.voided") {
    const it = v.items.get(p.voids_line);
    if (it) it.voided = true;
  } else if (e.type === "failure.recorded") {
    v.failures.set(e.seq, { kind: p.kind, message: p.message, needs_person: !!p.needs_attention });
  }
  render();
}

// ---- the lane stream (resumes from the last seq after a drop) ----

function connectStream() {
  const lane = state.watchedLane;
  if (!lane || !state.token) return;
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  let url = proto + "//" + location.host + "/v1/lanes/" + encodeURIComponent(lane) + "/stream?access_token=" +
    encodeURIComponent(state.token);
  const co = state.checkout;
  if (co && state.lastSeq[co.id]) url += "&checkout_id=" + encodeURIComponent(co.id) + "&after_seq=" + state.lastSeq[co.id];
  const ws = new WebSocket(url);
  state.ws = ws;
  badge($("stream-state"), "reconnecting");
  ws.onopen = () => { badge($("stream-state"), "live"); state.wsRetry = 500; };
  ws.onmessage = (m) => onEvent(JSON.parse(m.data));
  ws.onclose = () => {
    if (state.ws !== ws) return;
    state.ws = null;
    badge($("stream-state"), "offline");
    setTimeout(connectStream, state.wsRetry);
    state.wsRetry = Math.min(state.wsRetry * 2, 8000);
  };
}

// ---- ledger view ----

const ledgerColumns = {
  checkouts: [["id", "id"], ["lane", "lane"], ["state", "state"], ["created_at", "created"], ["item_count", "items"], ["total_cents", "total"]],
  items: [["checkout_id", "checkout"], ["line", "#"], ["name", "item"], ["gtin14", "GTIN"], ["price_cents", "price"], ["time", "time"]],
  failures: [["checkout_id", "checkout"], ["kind", "kind"], ["message", "message"], ["needs_person", "person?"], ["time", "time"]],
  totals: [["period", "day"], ["lane", "lane"], ["checkouts", "checkouts"], ["items", "items"], ["total_cents", "total"]],
};

async function showLedger(ev) {
  if (ev) ev.preventDefault();
  const kind = $("lv-kind").value;
  const q = new URLSearchParams();
  const add = (k, v) => { if (v) q.set(k, v); };
  add("lane", $("lv-lane").value.trim());
  add("since", $("lv-since").value);
  add("until", $("lv-until").value);
  if (kind === "checkouts") add("state", $("lv-state").value);
  if (kind === "failures" && $("lv-person").checked) q.set("needs_person", "true");
  const path = { checkouts: "/v1/checkouts", items: "/v1/ledger/items", failures: "/v1/ledger/failures",
    totals: "/v1/ledger/totals" }[kind];
  if (kind === "totals") q.set("by", "day");
  let rows;
  try {
    const body = await api(path + "?" + q.toString());
    rows = body.checkouts || body.items || body.failures || body.rows || [];
  } catch (e) {
    say("Ledger: " + e.message);
    return;
  }
  const cols = ledgerColumns[kind];
  const table = $("ledger");
  table.tHead.replaceChildren(el("tr", {}, ...cols.map(([, h]) => el("th", {}, h))));
  const body = table.tBodies[0];
  body.replaceChildren();
  for (const r of rows) {
    const tr = el("tr", {}, ...cols.map(([k]) => {
      const v = r[k];
      return el("td", k.endsWith("cents") ? { class: "num" } : {}, k.endsWith("cents") ? money(v) : v === null ? "" : v);
    }));
    const id = r.checkout_id || (kind === "checkouts" ? r.id : null);
    if (id) {
      tr.className = "link";
      tr.addEventListener("click", () => api("/v1/checkouts/" + encodeURIComponent(id)).then(showCheckout).catch((e) => say(e.message)));
    }
    body.append(tr);
  }
  if (!rows.length) body.append(el("tr", {}, el("td", { colspan: cols.length }, "nothing matches")));
}

// ---- start ----

$("token").value = state.token;
$("token-form").addEventListener("submit", (ev) => {
  ev.preventDefault();
  state.token = $("token").value.trim();
  localStorage.setItem("checkoutd.token", state.token);
  if (state.ws) { state.ws.onclose = null; state.ws.close(); state.ws = null; }
  say("");
  refreshLanes();
});
$("ledger-form").addEventListener("submit", showLedger);
$("resume-btn").addEventListener("click", resumeCheckout);
$("cancel-btn").addEventListener("click", () => state.checkout && cancelCheckout(state.checkout.id));
refreshHealth();
refreshLanes();
setInterval(refreshHealth, 10000);
setInterval(refreshLanes, 3000);
