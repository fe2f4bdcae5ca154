// Drives the operator page in headless Chromium over the DevTools protocol
// (Node's built-in WebSocket, no packages): enters a token, starts a checkout
// from the page, waits for items to appear, saves a screenshot.
//
//   node --experimental-websocket operator_page_browser.mjs URL TOKEN SCENE_JSON SCREENSHOT.png
// Prints one JSON line with what the page showed; exit 0 when items appeared.
import { spawn } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync, writeFileSync, existsSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const [url, token, scene, screenshot] = process.argv.slice(2);
const chromium = process.env.CHROMIUM || "/usr/bin/chromium";
const profile = mkdtempSync(join(tmpdir(), "checkoutd-chromium-"));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const browser = spawn(chromium, [
  "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
  "--disable-dev-shm-usage", `--user-data-dir=${profile}`, "--remote-debugging-port=0",
  "--window-size=1280,1000", "about:blank",
], { stdio: ["ignore", "ignore", "pipe"] });
let stderr = "";
browser.stderr.on("data", (d) => { stderr += d; });

function fail(msg) {
  console.log(JSON.stringify({ ok: false, error: msg, chromium_stderr: stderr.slice(-2000) }));
  cleanup(1);
}
function cleanup(code) {
  try { browser.kill("SIGKILL"); } catch (e) { /* gone */ }
  setTimeout(() => { rmSync(profile, { recursive: true, force: true }); process.exit(code); }, 300);
}
setTimeout(() => fail("timed out"), 90000).unref();

// Chromium writes its DevTools port and browser path into the profile.
let endpoint = null;
for (let i = 0; i < 300 && !endpoint; ++i) {
  const f = join(profile, "DevToolsActivePort");
  if (existsSync(f)) {
    const [port, path] = readFileSync(f, "utf8").trim().split("\n");
    if (port && path) endpoint = `ws://127.0.0.1:${port}${path}`;
  }
  if (!endpoint) await sleep(100);
}
if (!endpoint) fail("chromium did not open a DevTools port");

const ws = new WebSocket(endpoint);
await new Promise((res, rej) => { ws.onopen = res; ws.onerror = () => rej(new Error("devtools connect failed")); });
let nextId = 1;
const pending = new Map();
const waiters = [];
ws.onmessage = (m) => {
  const msg = JSON.parse(m.data);
  if (msg.id && pending.has(msg.id)) {
    const { resolve, reject } = pending.get(msg.id);
    pending.delete(msg.id);
    if (msg.error) reject(new Error(JSON.stringify(msg.error)));
    else resolve(msg.result);
  } else if (msg.method) {
    for (const w of [...waiters]) if (w.method === msg.method) { waiters.splice(waiters.indexOf(w), 1); w.resolve(msg.params); }
  }
};
function send(method, params = {}, sessionId) {
  const id = nextId++;
  ws.send(JSON.stringify({ id, method, params, sessionId }));
  return new Promise((resolve, reject) => pending.set(id, { resolve, reject }));
}
const once = (method) => new Promise((resolve) => waiters.push({ method, resolve }));

const { targetId } = await send("Target.createTarget", { url: "about:blank" });
const { sessionId } = await send("Target.attachToTarget", { targetId, flatten: true });
const page = (method, params) => send(method, params, sessionId);
async function js(expression) {
  const r = await page("Runtime.evaluate", { expression, returnByValue: true, awaitPromise: true });
  if (r.exceptionDetails) throw new Error("page script failed: " + JSON.stringify(r.exceptionDetails));
  return r.result.value;
}
async function until(expression, what, ms = 30000) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    if (await js(expression)) return;
    await sleep(100);
  }
  fail("page never showed " + what);
}

await page("Page.enable");
await page("Runtime.enable");
await page("Emulation.setDeviceMetricsOverride", { width: 1280, height: 1000, deviceScaleFactor: 1, mobile: false });
const loaded = once("Page.loadEventFired");
await page("Page.navigate", { url });
await loaded;

await js(`document.getElementById("token").value = ${JSON.stringify(token)};
          document.getElementById("token-form").requestSubmit(); true`);
await until(`!!document.querySelector(".lane button.start") && !document.querySelector(".lane button.start").disabled`,
  "an idle lane with a start button");
await js(`document.querySelector("details").open = true;
          document.getElementById("scene").value = ${JSON.stringify(scene)};
          document.querySelector(".lane button.start").click(); true`);
await until(`document.querySelectorAll("#items tbody tr").length >= 3`, "three items");
await until(`document.getElementById("grasp-img").naturalWidth > 0 && document.getElementById("crop-img").naturalWidth > 0`,
  "the grasp overlay and the barcode crop");
await until(`["completed","needs_attention"].includes(document.getElementById("co-state").textContent)`, "the end state");
await js(`document.getElementById("ledger-form").requestSubmit(); true`);
await until(`document.querySelectorAll("#ledger tbody tr.link").length >= 1`, "the ledger view");
await sleep(300);

const seen = await js(`({
  items: [...document.querySelectorAll("#items tbody tr")].map((r) => r.innerText.replace(/\\t/g, " | ")),
  total: document.getElementById("total").textContent,
  state: document.getElementById("co-state").textContent,
  stream: document.getElementById("stream-state").textContent,
  events: document.querySelectorAll("#events li").length,
  attention: [...document.querySelectorAll("#attention li")].map((l) => l.textContent),
  ledger_rows: document.querySelectorAll("#ledger tbody tr").length,
  message: document.getElementById("message").textContent,
})`);
const shot = await page("Page.captureScreenshot", { format: "png", captureBeyondViewport: true });
writeFileSync(screenshot, Buffer.from(shot.data, "base64"));
console.log(JSON.stringify({ ok: true, ...seen }));
try { await send("Browser.close"); } catch (e) { /* closing */ }
cleanup(0);
