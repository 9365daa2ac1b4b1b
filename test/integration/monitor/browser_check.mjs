// Drives headless Chromium over the DevTools protocol (no npm packages: Node's own fetch and
// WebSocket, node --experimental-websocket on Node 20) against naostack-monitor's page.
//   node --experimental-websocket browser_check.mjs CHROMIUM URL SCREENSHOT_DIR ROBOT_A ROBOT_B
// Talks to the test on stdout/stdin, one line each:
//   out "ROWS <json>"      both robots shown online
//   out "READY"            then waits for "stopped" on stdin (the test stopped ROBOT_B's stack)
//   out "OFFLINE <s>"      seconds until ROBOT_B's row said offline
//   out "RELOADS <n>"      page reloaded n times, rows back each time
//   out "PROCESSES <json>" live view of ROBOT_A: [restarts text, [[process, state], ...]]
//   out "SCREENSHOT <f>"   live view of ROBOT_A saved (PNG), also the whole page
//   out "ERRORS <n>"       uncaught page exceptions
//   out "DONE"
import { spawn } from "node:child_process";
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { createInterface } from "node:readline";

const [chromium, url, shotDir, robotA, robotB] = process.argv.slice(2);
const say = (s) => process.stdout.write(s + "\n");
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const fail = (msg) => { say("FAIL " + msg); cleanup(); process.exit(1); };
let finished = false;  // DONE said: the browser is being closed

const profile = mkdtempSync(join(tmpdir(), "naostack-chromium-"));
const browser = spawn(chromium, [
  "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
  "--disable-default-apps", "--disable-extensions", "--mute-audio",
  "--user-data-dir=" + profile, "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0",
  "--window-size=1500,1000", "about:blank",
], { stdio: ["ignore", "ignore", "pipe"] });
function cleanup() {
  try { browser.kill("SIGKILL"); } catch (e) { /* gone */ }
  try { rmSync(profile, { recursive: true, force: true }); } catch (e) { /* best effort */ }
}
process.on("exit", cleanup);
setTimeout(() => fail("timeout"), 150000).unref();

const wsUrl = await new Promise((resolve) => {
  let err = "";
  browser.stderr.on("data", (d) => {
    err += d.toString();
    const m = err.match(/DevTools listening on (ws:\/\/\S+)/);
    if (m) resolve(m[1]);
  });
  // After DONE the browser is closed on purpose: chromium exiting then ends the check with
  // success (seen in CI: Browser.close made it exit before its reply, and the check either failed
  // after passing or, waiting for the reply, never ended).
  browser.on("exit", () => {
    if (!finished) fail("chromium exited: " + err.slice(-500));
    cleanup();
    process.exit(0);
  });
});
const port = new URL(wsUrl).port;
let page = null;
for (let i = 0; i < 50 && !page; i++) {
  const list = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
  page = list.find((t) => t.type === "page");
  if (!page) await sleep(100);
}
if (!page) fail("no page target");

const ws = new WebSocket(page.webSocketDebuggerUrl);
await new Promise((r, j) => { ws.onopen = r; ws.onerror = j; });
let nextId = 1;
const pending = new Map();
let exceptions = 0;
ws.onmessage = (ev) => {
  const msg = JSON.parse(ev.data);
  if (msg.id && pending.has(msg.id)) {
    const { resolve, reject } = pending.get(msg.id);
    pending.delete(msg.id);
    msg.error ? reject(new Error(msg.error.message)) : resolve(msg.result);
  } else if (msg.method === "Runtime.exceptionThrown") {
    exceptions++;
    process.stderr.write("page exception: " + JSON.stringify(msg.params.exceptionDetails).slice(0, 400) + "\n");
  }
};
const cdp = (method, params = {}) => new Promise((resolve, reject) => {
  const id = nextId++;
  pending.set(id, { resolve, reject });
  ws.send(JSON.stringify({ id, method, params }));
});
// During a reload there is no page to evaluate in ("Not attached to an active page", context
// destroyed): that is "not yet", not a failure.
const evaluate = async (expr) => {
  try {
    const r = await cdp("Runtime.evaluate", { expression: expr, returnByValue: true, awaitPromise: true });
    return r.result ? r.result.value : undefined;
  } catch (e) {
    return undefined;
  }
};
const rows = () => evaluate(
  "JSON.stringify([...document.querySelectorAll('tr.robot')].map(t => [t.dataset.robot, t.dataset.status]))")
  .then((s) => JSON.parse(s || "[]"));
const waitFor = async (pred, timeoutMs) => {
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    if (await pred()) return (Date.now() - t0) / 1000;
    await sleep(50);
  }
  return -1;
};
const status = (r, name) => (r.find((x) => x[0] === name) || [])[1];

await cdp("Page.enable");
await cdp("Runtime.enable");
await cdp("Emulation.setDeviceMetricsOverride", { width: 1500, height: 1000, deviceScaleFactor: 1, mobile: false });
await cdp("Page.navigate", { url });

// 1. Both robots in the table, online.
if (await waitFor(async () => {
  const r = await rows();
  return status(r, robotA) === "online" && status(r, robotB) === "online";
}, 30000) < 0) fail("rows never showed both robots online: " + JSON.stringify(await rows()));
say("ROWS " + JSON.stringify(await rows()));

// 2. The test stops robot B's stack; its row turns offline.
say("READY");
const stdin = createInterface({ input: process.stdin });
await new Promise((r) => stdin.once("line", r));
const t = await waitFor(async () => status(await rows(), robotB) === "offline", 10000);
if (t < 0) fail("robot B never went offline");
say("OFFLINE " + t.toFixed(2));
if (status(await rows(), robotA) !== "online") fail("robot A went offline too");

// 3. Reload the page many times; the rows come back every time.
const reloads = 25;
for (let i = 0; i < reloads; i++) {
  // A reload asked for while the previous one still commits is refused ("Not attached to an
  // active page"): ask again once the page is there.
  let reloaded = false;
  for (let attempt = 0; attempt < 20 && !reloaded; attempt++) {
    try {
      await cdp("Page.reload", { ignoreCache: i % 2 === 0 });
      reloaded = true;
    } catch (e) {
      await sleep(100);
    }
  }
  if (!reloaded) fail("reload " + i + " refused");
  await waitFor(async () => (await evaluate("document.readyState")) === "complete", 5000);
  if (i % 5 === 4 && await waitFor(async () => status(await rows(), robotA) === "online", 10000) < 0) {
    fail("rows missing after reload " + i);
  }
}
if (await waitFor(async () => status(await rows(), robotA) === "online" && status(await rows(), robotB) === "offline",
  10000) < 0) fail("rows wrong after the reloads");
say("RELOADS " + reloads);

// 4. Live view of robot A: thumbnail drawn (not the empty background), map and frame rates.
await evaluate(`fetch('/api/select?robot=' + encodeURIComponent(${JSON.stringify(robotA)}), {method: 'POST'}).then(r => r.status)`);
if (await waitFor(() => evaluate(`(() => {
    if (document.getElementById('liverobot').textContent !== ${JSON.stringify(robotA)}) return false;
    const g = document.getElementById('cam0').getContext('2d');
    const p = g.getImageData(160, 200, 1, 1).data;  // lower middle: the field, green
    return p[1] > p[0] + 20 && p[1] > p[2] + 20 && document.querySelectorAll('#rates tbody tr').length > 0;
  })()`), 15000) < 0) fail("live view never drawn");
const procs = () => evaluate(`JSON.stringify([document.getElementById('restarts').textContent,
  [...document.querySelectorAll('#notready tbody tr.proc')].map(t => [...t.cells].map(c => c.textContent))])`)
  .then((s) => JSON.parse(s || "null"));
if (await waitFor(async () => { const p = await procs(); return p && p[1].length > 0; }, 10000) < 0) {
  fail("no not-ready processes in the live view: " + JSON.stringify(await procs()));
}
say("PROCESSES " + JSON.stringify(await procs()));
await sleep(300);
const full = await cdp("Page.captureScreenshot", { format: "png" });
writeFileSync(join(shotDir, "monitor.png"), Buffer.from(full.data, "base64"));
const box = JSON.parse(await evaluate(
  "(() => { const r = document.getElementById('live').getBoundingClientRect(); return JSON.stringify([r.x, r.y, r.width, r.height]); })()"));
const live = await cdp("Page.captureScreenshot", {
  format: "png", clip: { x: box[0], y: box[1] - 30, width: Math.min(box[2], 1480), height: box[3] + 30, scale: 1 } });
const liveFile = join(shotDir, "monitor_live.png");
writeFileSync(liveFile, Buffer.from(live.data, "base64"));
say("SCREENSHOT " + liveFile);
say("ERRORS " + exceptions);
say("DONE");
finished = true;
try { await cdp("Browser.close"); } catch (e) { /* closing */ }
ws.close();
cleanup();
process.exit(0);
