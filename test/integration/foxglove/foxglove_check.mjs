// The Foxglove bridge seen by Foxglove's own client and decoders (npm, package.json beside this):
// @foxglove/ws-protocol's FoxgloveClient over the `ws` WebSocket, @foxglove/omgidl-parser and
// @foxglove/omgidl-serialization for the cdr channels, @foxglove/schemas' JSON schemas (ajv) for
// the foxglove.* channels.
//   node foxglove_check.mjs live URL ROBOT SIM_ROBOT
//   node foxglove_check.mjs replay URL EXPECTED_JSON
//   node foxglove_check.mjs channels URL TOPIC...
// Talks to the test on stdout (one line each, "FAIL <why>" and exit 1 on the first failure) and
// stdin (live: "stopped" once the test stopped ROBOT).
import wsProtocol from "@foxglove/ws-protocol";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";
import foxgloveSchemas from "@foxglove/schemas/jsonschema.js";
import Ajv from "ajv";
import WebSocket from "ws";
import { createInterface } from "node:readline";

// CommonJS packages: their exports through the default import.
const { FoxgloveClient } = wsProtocol;
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;

const [mode, url, ...args] = process.argv.slice(2);
const say = (s) => process.stdout.write(s + "\n");
const fail = (msg) => {
  say("FAIL " + msg);
  process.exit(1);
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
setTimeout(() => fail("timeout (the check took over 120 s)"), 120000).unref();
const stdinLines = [];
let stdinWaiter = null;
createInterface({ input: process.stdin }).on("line", (l) => {
  stdinLines.push(l.trim());
  if (stdinWaiter) stdinWaiter();
});
async function waitStdin(text) {
  while (!stdinLines.includes(text)) await new Promise((r) => (stdinWaiter = r));
}
async function until(cond, ms, what) {
  const end = Date.now() + ms;
  while (!cond()) {
    if (Date.now() > end) fail(what);
    await sleep(20);
  }
}

// One client: its channels by topic, and every message by subscription, in arrival order.
function connect(name) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const c = { name, ws, client, info: null, channels: new Map(), byId: new Map(), removed: [], messages: new Map(),
              states: [], times: 0, statuses: [], errors: [] };
  // PlaybackState (server binary opcode 5) is newer than this client library: read it off the
  // socket before the client sees it, and hand it everything else.
  const clientOnMessage = ws.onmessage;
  ws.onmessage = (event) => {
    const d = event.data;
    if (d instanceof ArrayBuffer && new Uint8Array(d)[0] === 5) {
      const v = new DataView(d);
      const len = v.getUint32(15, true);
      c.states.push({ status: v.getUint8(1), currentNs: v.getBigUint64(2, true), speed: v.getFloat32(10, true),
                      didSeek: v.getUint8(14) !== 0,
                      requestId: new TextDecoder().decode(new Uint8Array(d, 19, len)) });
      return;
    }
    clientOnMessage(event);
  };
  client.on("serverInfo", (i) => (c.info = i));
  client.on("advertise", (chs) => {
    for (const ch of chs) {
      c.channels.set(ch.topic, ch);
      c.byId.set(ch.id, ch);
    }
  });
  client.on("unadvertise", (ids) => {
    for (const id of ids) {
      const ch = c.byId.get(id);
      if (ch) {
        c.removed.push(ch.topic);
        c.channels.delete(ch.topic);
      }
    }
  });
  client.on("message", (m) => {
    if (!c.messages.has(m.subscriptionId)) c.messages.set(m.subscriptionId, []);
    c.messages.get(m.subscriptionId).push({ t: m.timestamp, data: new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength).slice(), at: Date.now() });
  });
  client.on("time", () => c.times++);
  client.on("status", (s) => c.statuses.push(s));
  client.on("error", (e) => c.errors.push(String(e)));
  c.subscribe = (topic) => {
    const ch = c.channels.get(topic);
    if (!ch) fail(`${name}: no channel ${topic}`);
    const id = client.subscribe(ch.id);
    c.messages.set(id, []);
    return id;
  };
  c.open = new Promise((resolve, reject) => {
    ws.on("open", resolve);
    ws.on("error", reject);
  });
  return c;
}

const readers = new Map();
function cdrReader(ch) {
  if (ch.encoding !== "cdr" || ch.schemaEncoding !== "omgidl") fail(`${ch.topic}: ${ch.encoding}/${ch.schemaEncoding}, expected cdr/omgidl`);
  if (!readers.has(ch.schemaName)) {
    const defs = parseIDL(ch.schema);
    if (!defs.some((d) => d.name === ch.schemaName)) fail(`${ch.topic}: the IDL defines no ${ch.schemaName}`);
    readers.set(ch.schemaName, new MessageReader(ch.schemaName, defs));
  }
  return readers.get(ch.schemaName);
}

// foxglove.* messages: valid against @foxglove/schemas' JSON schema, no field the schema does not
// define, and the advertised schema's fields are Foxglove's.
const ajv = new Ajv({ strict: false, allErrors: true });
function officialSchema(name) {
  const s = foxgloveSchemas[name.replace(/^foxglove\./, "")];
  if (!s) fail(`no @foxglove/schemas definition ${name}`);
  return s;
}
function unknownKeys(value, schema, path, out) {
  if (schema.type === "object" && value && typeof value === "object") {
    for (const [k, v] of Object.entries(value)) {
      if (!schema.properties || !(k in schema.properties)) out.push(path + "." + k);
      else unknownKeys(v, schema.properties[k], path + "." + k, out);
    }
  } else if (schema.type === "array" && Array.isArray(value)) {
    value.forEach((v, i) => unknownKeys(v, schema.items, `${path}[${i}]`, out));
  }
  return out;
}
function checkFoxglove(ch, bytes) {
  if (ch.encoding !== "json" || ch.schemaEncoding !== "jsonschema") fail(`${ch.topic}: ${ch.encoding}/${ch.schemaEncoding}`);
  const official = officialSchema(ch.schemaName);
  const advertised = JSON.parse(ch.schema);
  const notFoxglove = unknownKeys(advertised.properties ? Object.fromEntries(Object.keys(advertised.properties).map((k) => [k, null])) : {}, official, "schema", []);
  if (notFoxglove.length) fail(`${ch.topic}: advertised schema has fields ${notFoxglove} that ${ch.schemaName} has not`);
  const msg = JSON.parse(new TextDecoder().decode(bytes));
  const validate = ajv.compile(official);
  if (!validate(msg)) fail(`${ch.topic}: not a valid ${ch.schemaName}: ${ajv.errorsText(validate.errors)}`);
  const extra = unknownKeys(msg, official, "msg", []);
  if (extra.length) fail(`${ch.topic}: fields ${extra.slice(0, 5)} are not in ${ch.schemaName}`);
  return msg;
}
const b64len = (s) => Buffer.from(s, "base64").length;

async function live() {
  const [robot, sim] = args;
  const a = connect("A");
  await a.open;
  await until(() => a.info, 5000, "no serverInfo");
  if (a.ws.protocol !== "foxglove.websocket.v1") fail(`subprotocol ${a.ws.protocol}`);
  const want = [
    `${robot}/team/health`, `${robot}/nao/thumbnail`, `${robot}/nao/field_boundary`, `${robot}/nao/obstacle_model`,
    `${robot}/foxglove/upper/thumbnail`, `${robot}/foxglove/upper/thumbnail_annotations`,
    `${robot}/foxglove/upper/annotations`, `${robot}/foxglove/obstacles`,
    `${sim}/nao/camera/upper`, `${sim}/foxglove/upper/image`, `${sim}/foxglove/ground_truth`,
  ];
  await until(() => want.every((t) => a.channels.has(t)), 20000,
              `channels missing: ${want.filter((t) => !a.channels.has(t))} (have ${[...a.channels.keys()]})`);
  // Every cdr channel's schema parses and defines its type.
  let cdrChannels = 0;
  for (const ch of a.channels.values()) {
    if (ch.encoding === "cdr") {
      cdrReader(ch);
      cdrChannels++;
    }
  }
  say(`CHANNELS ${JSON.stringify({ total: a.channels.size, cdr: cdrChannels, robots: [...new Set([...a.channels.keys()].map((t) => t.split("/")[0]))] })}`);

  // The health the robot published, decoded with Foxglove's own reader.
  const health = a.subscribe(`${robot}/team/health`);
  await until(() => a.messages.get(health).length >= 2, 8000, "no team/health samples");
  const h = cdrReader(a.channels.get(`${robot}/team/health`)).readMessage(a.messages.get(health)[0].data);
  say(`HEALTH ${JSON.stringify({ robot_name: h.robot_name, player: h.player_number, team: h.team_number,
                                  battery: h.battery_charge, cpu: h.cpu_temperature_c, joint0: h.joint_temperature_c[0],
                                  joint24: h.joint_temperature_c[24], topic0: h.topics[0]?.topic })}`);

  // foxglove.* channels: what they carry is Foxglove's message type.
  const fox = [`${robot}/foxglove/upper/thumbnail`, `${robot}/foxglove/upper/thumbnail_annotations`,
               `${robot}/foxglove/upper/annotations`, `${robot}/foxglove/obstacles`, `${sim}/foxglove/upper/image`,
               `${sim}/foxglove/ground_truth`];
  const subs = fox.map((t) => [t, a.subscribe(t)]);
  await until(() => subs.every(([, id]) => a.messages.get(id).length >= 1), 15000,
              `no foxglove.* messages on ${subs.filter(([, id]) => !a.messages.get(id).length).map(([t]) => t)}`);
  const summary = {};
  for (const [t, id] of subs) {
    const ch = a.channels.get(t);
    const m = checkFoxglove(ch, a.messages.get(id).at(-1).data);
    const s = { schema: ch.schemaName };
    if (ch.schemaName === "foxglove.RawImage") {
      Object.assign(s, { width: m.width, height: m.height, encoding: m.encoding, bytes: b64len(m.data), step: m.step });
      if (b64len(m.data) !== m.step * m.height) fail(`${t}: ${b64len(m.data)} bytes of data for step ${m.step} x ${m.height}`);
    } else if (ch.schemaName === "foxglove.ImageAnnotations") {
      Object.assign(s, { circles: m.circles.length, points: m.points.map((p) => p.points.length), texts: m.texts.length });
    } else {
      const e = m.entities[0];
      Object.assign(s, { frame: e.frame_id, cubes: e.cubes.length, cylinders: e.cylinders.length, spheres: e.spheres.length });
    }
    summary[t] = s;
  }
  say(`FOXGLOVE ${JSON.stringify(summary)}`);
  for (const [, id] of subs) a.client.unsubscribe(id);
  a.client.unsubscribe(health);

  // A's rate on the camera alone, then with a second client that subscribed to every cdr channel
  // and never reads (its socket paused: the kernel buffers fill, then the bridge's queue).
  const cam = `${sim}/nao/camera/upper`;
  const camReader = cdrReader(a.channels.get(cam));
  const camSub = a.subscribe(cam);
  const window = async (ms) => {
    await sleep(500);
    const from = a.messages.get(camSub).length;
    await sleep(ms);
    const got = a.messages.get(camSub).slice(from);
    const seqs = got.map((m) => camReader.readMessage(m.data).header.seq);
    const published = seqs.length ? seqs.at(-1) - seqs[0] + 1 : 0;
    return { hz: got.length / (ms / 1000), received: got.length, published };
  };
  const alone = await window(5000);
  const b = connect("B");
  await b.open;
  await until(() => b.channels.size >= a.channels.size, 5000, "B got no channels");
  for (const ch of b.channels.values()) if (ch.encoding === "cdr") b.subscribe(ch.topic);
  await sleep(300);
  b.ws._socket.pause();  // B never reads again
  await sleep(1500);     // its buffers fill
  const withB = await window(5000);
  say(`RATE ${JSON.stringify({ alone, withB })}`);
  a.client.unsubscribe(camSub);

  // The robot goes away: its channels are unadvertised.
  say("STOP_ROBOT");
  await waitStdin("stopped");
  const t0 = Date.now();
  await until(() => ![...a.channels.keys()].some((t) => t.startsWith(robot + "/")), 15000,
              `${robot}'s channels still advertised: ${[...a.channels.keys()].filter((t) => t.startsWith(robot + "/"))}`);
  say(`REMOVED ${JSON.stringify({ s: (Date.now() - t0) / 1000, removed: a.removed.filter((t) => t.startsWith(robot + "/")).length,
                                  sim_channels: [...a.channels.keys()].filter((t) => t.startsWith(sim + "/")).length })}`);
  say(`ERRORS ${JSON.stringify(a.errors)}`);
  a.client.close();
  b.ws.terminate();
  say("DONE");
  process.exit(0);
}

// The playback control request (client binary opcode 3): command, speed, seek, request id.
function playbackRequest(c, { play, speed, seekNs, id }) {
  const idBytes = new TextEncoder().encode(id);
  const buf = new Uint8Array(1 + 1 + 4 + 1 + 8 + 4 + idBytes.length);
  const v = new DataView(buf.buffer);
  v.setUint8(0, 3);
  v.setUint8(1, play ? 0 : 1);
  v.setFloat32(2, speed, true);
  v.setUint8(6, seekNs !== undefined ? 1 : 0);
  v.setBigUint64(7, seekNs ?? 0n, true);
  v.setUint32(15, idBytes.length, true);
  buf.set(idBytes, 19);
  c.ws.send(buf);
}

async function replay() {
  const expected = JSON.parse(args[0]);  // {robot, topics: [..], start_ns, end_ns, records: [[topic, seq, t_ns], ...]}
  const c = connect("R");
  await c.open;
  const cdrCount = () => [...c.channels.values()].filter((ch) => ch.encoding === "cdr").length;
  await until(() => c.info && cdrCount() === expected.topics.length, 5000, "no serverInfo or channels");
  const caps = c.info.capabilities;
  if (!caps.includes("rangedPlayback") || !caps.includes("time")) fail(`capabilities ${caps}`);
  const ns = (t) => BigInt(t.sec) * 1000000000n + BigInt(t.nsec);
  if (ns(c.info.dataStartTime) !== BigInt(expected.start_ns) || ns(c.info.dataEndTime) !== BigInt(expected.end_ns))
    fail(`data range ${JSON.stringify([c.info.dataStartTime, c.info.dataEndTime])}, expected ${expected.start_ns}..${expected.end_ns}`);
  const subs = new Map();
  for (const t of expected.topics) subs.set(c.subscribe(`${expected.robot}/${t}`), t);
  // The foxglove.* scene made from the log's obstacle model, as live.
  const sceneTopic = `${expected.robot}/foxglove/obstacles`;
  await until(() => c.channels.has(sceneTopic), 3000, `no ${sceneTopic}`);
  const scene = c.subscribe(sceneTopic);
  const scenes = c.messages.get(scene);
  await sleep(300);
  // Everything arrived so far, in arrival order across channels: [topic, seq, t].
  const arrived = () => {
    const all = [];
    for (const [id, topic] of subs) {
      const reader = cdrReader(c.channels.get(`${expected.robot}/${topic}`));
      for (const m of c.messages.get(id)) all.push({ topic, seq: reader.readMessage(m.data).header.seq, t: m.t, at: m.at });
    }
    return all.sort((x, y) => (x.t < y.t ? -1 : x.t > y.t ? 1 : x.at - y.at));
  };
  const count = () => [...subs.keys()].reduce((n, id) => n + c.messages.get(id).length, 0);
  if (count() !== 0) fail("records before play (the player starts paused)");
  const n = expected.records.length;
  playbackRequest(c, { play: true, speed: 4, id: "play-1" });
  await until(() => count() >= n / 4, 10000, "play: records did not come");
  playbackRequest(c, { play: false, speed: 4, id: "pause-1" });
  await until(() => c.states.some((s) => s.requestId === "pause-1"), 3000, "no playback state for the pause");
  await sleep(100);
  const atPause = count();
  await sleep(600);
  const afterPause = count();
  const pauseState = c.states.find((s) => s.requestId === "pause-1");
  playbackRequest(c, { play: true, speed: 4, id: "play-2" });
  await until(() => c.states.some((s) => s.status === 3), 15000, "playback did not end");
  await sleep(200);
  const first = arrived();
  const scenesFirst = scenes.length;
  const sceneMsg = scenes.length ? checkFoxglove(c.channels.get(sceneTopic), scenes.at(-1).data) : null;
  const inOrder = first.every((r, i) => r.topic === expected.records[i]?.[0] && r.seq === expected.records[i][1] &&
                                        r.t === BigInt(expected.records[i][2]));
  // Seek back to the record at 3/4 and play to the end again.
  const k = Math.floor((3 * n) / 4);
  const seekNs = BigInt(expected.records[k][2]);
  for (const l of c.messages.values()) l.length = 0;
  playbackRequest(c, { play: true, speed: 8, seekNs, id: "seek-1" });
  await until(() => c.states.filter((s) => s.status === 3).length >= 2, 15000, "playback after the seek did not end");
  await sleep(200);
  const second = arrived();
  const seekOk = second.length === n - k &&
                 second.every((r, i) => r.seq === expected.records[k + i][1] && r.topic === expected.records[k + i][0]);
  const seekState = c.states.find((s) => s.requestId === "seek-1");
  say(`REPLAY ${JSON.stringify({
    records: n, received: first.length, in_order: inOrder, paused_status: pauseState.status,
    during_pause: afterPause - atPause, time_messages: c.times,
    after_seek: second.length, expected_after_seek: n - k, seek_in_order: seekOk,
    seek_state: seekState && { didSeek: seekState.didSeek, currentNs: String(seekState.currentNs), status: seekState.status },
    seek_ns: String(seekNs), scenes: scenesFirst,
    scene_cylinders: sceneMsg ? sceneMsg.entities[0].cylinders.length : -1, errors: c.errors })}`);
  c.client.close();
  say("DONE");
  process.exit(0);
}

// The given topics advertised (naostack-monitor --foxglove).
async function channels() {
  const c = connect("M");
  await c.open;
  await until(() => args.every((t) => c.channels.has(t)), 30000,
              `channels missing: ${args.filter((t) => !c.channels.has(t))} (have ${[...c.channels.keys()]})`);
  say(`HAVE ${JSON.stringify(args)}`);
  c.client.close();
  process.exit(0);
}

if (mode === "live") await live();
else if (mode === "channels") await channels();
else if (mode === "replay") await replay();
else fail(`unknown mode ${mode}`);
