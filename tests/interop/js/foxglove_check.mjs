// A Foxglove client, built on Foxglove's own @foxglove/ws-protocol client and the `ws` package,
// watching nextview's foxglove_bridge the way Foxglove does: every message decoded with
// @foxglove/rosmsg2-serialization from the schema the server advertised.
//
// Usage: node foxglove_check.mjs MODE URL [options]
//   watch    connect (retrying until --connect-timeout-s), subscribe to --subscribe topics as
//            they are advertised, decode everything until the server closes or --duration-s,
//            then unsubscribe and check that nothing arrives after; checks /tf object frames
//            against the scene model (poses within 1e-6).
//   stall    two clients: one subscribes to --subscribe and stops reading for --stall-s, the
//            other watches /nextview/status; reports the watcher's largest gap per component.
//   malformed  sends bad frames on one connection, watches /nextview/status on another.
//   follow   waits for --topic to be advertised (prints "advertised"), then for it to be
//            unadvertised once its writer leaves (prints "unadvertised").
//   latched  a first client subscribes to --topic and gets its latched sample; a second one,
//            subscribing while the first still watches, must get it too.
//   time     expects the `time` capability and time frames within --time-range-s LO,HI (seconds).
//   publish  advertises --topic as geometry_msgs/msg/PoseStamped and sends a goal in the world
//            frame, one in "map" and one cut short; the bridge's status must count one taken and
//            two refused, or with --expect-refusal 1 (client publishing off) refuse the advertisement.
// Options: --layout FILE (watch: every topic a Foxglove layout names must be advertised),
//          --subprotocol NAME, --subscribe a,b,c, --expect-topics a,b,c, --duration-s N,
//          --connect-timeout-s N, --stall-s N.
// Prints one JSON object on stdout; exits 1 on any failure.
import { readFileSync } from "node:fs";
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";
const { FoxgloveClient } = wsProtocol;
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";

const [mode, url, ...rest] = process.argv.slice(2);
const opt = { subprotocol: FoxgloveClient.SUPPORTED_SUBPROTOCOL, subscribe: [], "expect-topics": [] };
for (let i = 0; i < rest.length; i += 2) {
  const key = rest[i].replace(/^--/, "");
  const value = rest[i + 1];
  opt[key] = key === "subscribe" || key === "expect-topics" ? value.split(",").filter((t) => t) : value;
}
const durationS = Number(opt["duration-s"] ?? 30);
const connectTimeoutS = Number(opt["connect-timeout-s"] ?? 60);
const failures = [];
const fail = (message) => {
  if (failures.length < 20) failures.push(message);
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/// Connects a FoxgloveClient, retrying while the server is not up yet. `setup(client)` runs
/// before the connection opens: the server's first frames may come with the handshake.
async function connect(subprotocol, setup = () => null) {
  const deadline = Date.now() + connectTimeoutS * 1000;
  for (;;) {
    const ws = new WebSocket(url, [subprotocol]);
    const client = new FoxgloveClient({ ws });
    const state = setup(client);
    const opened = await new Promise((resolve) => {
      ws.once("open", () => resolve(true));
      ws.once("error", () => resolve(false));
    });
    if (opened) {
      if (ws.protocol !== subprotocol) fail(`server selected subprotocol '${ws.protocol}', asked for ${subprotocol}`);
      return { ws, client, state };
    }
    if (Date.now() > deadline) throw new Error(`no server at ${url} within ${connectTimeoutS} s`);
    await sleep(250);
  }
}

/// Channels and their decoders as advertised; subscriptions by topic.
function track(client, wanted, onMessage) {
  const state = { serverInfo: null, channels: new Map(), everAdvertised: new Set(), readers: new Map(), subs: new Map(), counts: {} };
  client.on("serverInfo", (info) => (state.serverInfo = info));
  client.on("status", (s) => (state.lastStatus = s));
  client.on("advertise", (channels) => {
    for (const c of channels) {
      state.channels.set(c.id, c);
      state.everAdvertised.add(c.topic);
      if (c.schemaEncoding !== "ros2msg" || c.encoding !== "cdr")
        fail(`${c.topic}: advertised as ${c.schemaEncoding}/${c.encoding}, not ros2msg/cdr`);
      try {
        state.readers.set(c.id, new MessageReader(parse(c.schema, { ros2: true })));
      } catch (e) {
        fail(`${c.topic}: schema does not parse: ${e.message}`);
      }
      if ((wanted === "*" || wanted.includes(c.topic)) && !state.subs.has(c.topic))
        state.subs.set(c.topic, { id: client.subscribe(c.id), channel: c.id });
    }
  });
  client.on("unadvertise", (ids) => {
    for (const id of ids) {
      const c = state.channels.get(id);
      if (c && state.subs.get(c.topic)?.channel === id) state.subs.delete(c.topic);
      state.channels.delete(id);
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const entry = [...state.subs.entries()].find(([, s]) => s.id === subscriptionId);
    if (!entry) {
      state.afterUnsubscribe = (state.afterUnsubscribe ?? 0) + 1;
      return;
    }
    const [topic, sub] = entry;
    let message;
    try {
      message = state.readers.get(sub.channel).readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    } catch (e) {
      fail(`${topic}: message does not decode: ${e.message}`);
      return;
    }
    state.counts[topic] = (state.counts[topic] ?? 0) + 1;
    onMessage?.(topic, message, timestamp);
  });
  return state;
}

/// The topics a Foxglove layout's panels name.
function layoutTopics(file) {
  const layout = JSON.parse(readFileSync(file, "utf8"));
  const topics = new Set();
  for (const config of Object.values(layout.configById)) {
    for (const t of Object.keys(config.topics ?? {})) topics.add(t);
    if (config.imageMode?.imageTopic) topics.add(config.imageMode.imageTopic);
    if (config.topicPath) topics.add(config.topicPath.split(".")[0]);
    if (config.publish?.poseTopic) topics.add(config.publish.poseTopic);
  }
  return topics;
}

const stampKey = (h) => `${h.stamp.sec}.${h.stamp.nanosec}`;

/// Rotation vector -> quaternion [x, y, z, w].
function quaternionOf(r) {
  const angle = Math.hypot(r[0], r[1], r[2]);
  if (angle < 1e-12) return [r[0] / 2, r[1] / 2, r[2] / 2, 1];
  const s = Math.sin(angle / 2) / angle;
  return [r[0] * s, r[1] * s, r[2] * s, Math.cos(angle / 2)];
}

async function watch() {
  const models = new Map();  // stamp -> SceneModel
  const objectFrames = [];   // [stamp, transform]
  const shapeMarkers = [];   // the "shape" markers of scene_model/markers
  let cameraFrames = 0;
  const { ws, client, state } = await connect(opt.subprotocol, (c) =>
    track(c, opt.subscribe, (topic, m) => {
      if (topic === "/scene_model/objects") models.set(stampKey(m.header), m);
      if (topic === "/scene_model/markers") for (const k of m.markers) if (k.ns === "shape") shapeMarkers.push(k);
      if (topic === "/tf")
        for (const t of m.transforms) {
          if (t.child_frame_id.startsWith("object_")) objectFrames.push(t);
          if (t.child_frame_id.includes("optical")) cameraFrames++;
        }
    }),
  );
  const closed = new Promise((r) => ws.once("close", r));
  await Promise.race([closed, sleep(durationS * 1000)]);
  const open = ws.readyState === WebSocket.OPEN;
  let afterUnsubscribe = 0;
  if (open) {
    // Unsubscribing stops the data: nothing may arrive once the server had a moment.
    for (const [, s] of state.subs) client.unsubscribe(s.id);
    const subs = [...state.subs.values()].map((s) => s.id);
    state.subs.clear();
    // Frames already in the server's socket buffers may still come; then nothing may.
    await sleep(1500);
    state.afterUnsubscribe = 0;
    await sleep(1500);
    afterUnsubscribe = state.afterUnsubscribe;
    if (afterUnsubscribe > 0) fail(`${afterUnsubscribe} messages arrived after unsubscribing ${subs.length} subscriptions`);
    ws.close();
  }
  if (!state.serverInfo) fail("no serverInfo");
  else if (!state.serverInfo.supportedEncodings?.includes("cdr")) fail("serverInfo does not offer cdr");
  // Ever advertised: at the end the loop's writers leave and their channels go.
  const advertised = state.everAdvertised;
  for (const t of opt["expect-topics"]) if (!advertised.has(t) && !state.counts[t]) fail(`${t} was never advertised`);
  for (const t of opt.subscribe) if (!state.counts[t]) fail(`no message on ${t}`);
  if (opt.layout) for (const t of layoutTopics(opt.layout)) if (!advertised.has(t)) fail(`layout ${opt.layout} names ${t}, never advertised`);
  // Each object frame on /tf, and each object's shape marker, is the dominant component's
  // mean of the scene model with its stamp.
  const checkPose = (what, header, id, p, q) => {
    const model = models.get(stampKey(header));
    if (!model) return false;
    const object = model.objects.find((o) => o.instance_id === id);
    if (!object) {
      fail(`${what}: no object ${id} in the scene model of its stamp`);
      return false;
    }
    const dominant = object.components.reduce((a, b) => (b.weight > a.weight ? b : a));
    const mean = Array.from(dominant.mean);
    const dp = Math.max(Math.abs(p.x - mean[0]), Math.abs(p.y - mean[1]), Math.abs(p.z - mean[2]));
    const e = quaternionOf(mean.slice(3));
    const dot = Math.abs(q.x * e[0] + q.y * e[1] + q.z * e[2] + q.w * e[3]);
    const dAngle = 2 * Math.acos(Math.min(1, dot));
    if (dp > 1e-6 || dAngle > 1e-6) fail(`${what}: off the model by ${dp} m, ${dAngle} rad`);
    if (header.frame_id !== model.header.frame_id)
      fail(`${what}: frame ${header.frame_id}, the model's frame is ${model.header.frame_id}`);
    return true;
  };
  let framesChecked = 0;
  for (const t of objectFrames) {
    const id = Number(t.child_frame_id.slice("object_".length));
    if (checkPose(`/tf ${t.child_frame_id}`, t.header, id, t.transform.translation, t.transform.rotation)) framesChecked++;
  }
  let shapesChecked = 0;
  for (const k of shapeMarkers)
    if (checkPose(`shape marker ${k.id}`, k.header, k.id, k.pose.position, k.pose.orientation)) shapesChecked++;
  if (opt.subscribe.includes("/scene_model/markers") && opt.subscribe.includes("/scene_model/objects") && shapesChecked === 0)
    fail("no shape marker could be matched with a scene model");
  if (opt.subscribe.includes("/tf") && opt.subscribe.includes("/scene_model/objects") && framesChecked === 0)
    fail("no object frame on /tf could be matched with a scene model");
  return {
    server: state.serverInfo?.name,
    capabilities: state.serverInfo?.capabilities,
    subprotocol: ws.protocol,
    advertised: [...advertised].sort(),
    counts: state.counts,
    object_frames_checked: framesChecked,
    shape_markers_checked: shapesChecked,
    camera_frames: cameraFrames,
    after_unsubscribe: afterUnsubscribe,
    server_closed: !open,
  };
}

/// The largest gap between heartbeats of each component, from `from` on.
function heartbeatGaps(arrivals, from) {
  const gaps = {};
  for (const [component, times] of Object.entries(arrivals)) {
    const t = times.filter((x) => x >= from);
    let gap = 0;
    for (let i = 1; i < t.length; i++) gap = Math.max(gap, t[i] - t[i - 1]);
    gaps[component] = { heartbeats: t.length, largest_gap_s: gap / 1000 };
  }
  return gaps;
}

async function stall() {
  const stallS = Number(opt["stall-s"] ?? 10);
  const arrivals = {};
  let bridgeStatus = null;
  const watcher = await connect(opt.subprotocol, (c) =>
    track(c, ["/nextview/status"], (topic, m) => {
      (arrivals[m.component_name] ??= []).push(Date.now());
      if (m.component_name === "foxglove_bridge") bridgeStatus = m;
    }),
  );
  const stalled = await connect(opt.subprotocol, (c) => track(c, opt.subscribe));
  const stalledState = stalled.state;
  await sleep(2000);  // subscribed and receiving
  const before = stalledState.counts;
  stalled.ws._socket.pause();  // stop reading: the server's sends pile up for this client only
  const stallStart = Date.now();
  await sleep(stallS * 1000);
  const gaps = heartbeatGaps(arrivals, stallStart);
  const status = bridgeStatus;
  stalled.ws._socket.resume();
  stalled.ws.terminate();
  watcher.ws.close();
  const counters = Object.fromEntries((status?.counters ?? []).map((c) => [c.name, Number(c.value)]));
  const drops = Object.entries(counters).filter(([k, v]) => k.startsWith("dropped.") && v > 0);
  if (drops.length === 0) fail("the bridge counted no drops for the stalled client");
  for (const [component, g] of Object.entries(gaps))
    if (g.largest_gap_s > 3) fail(`${component}: a ${g.largest_gap_s} s gap between heartbeats during the stall`);
  if (Object.keys(gaps).length === 0) fail("no heartbeat during the stall");
  return { received_before_stall: before, heartbeat_gaps: gaps, drops: Object.fromEntries(drops) };
}

async function malformed() {
  let heartbeats = 0;
  const watcher = await connect(opt.subprotocol, (c) => track(c, ["/nextview/status"], () => heartbeats++));
  const watcherState = watcher.state;
  await sleep(1500);
  // A raw connection: frames no well-behaved client sends.
  const raw = new WebSocket(url, [opt.subprotocol]);
  await new Promise((r) => raw.once("open", r));
  const statuses = [];
  raw.on("message", (data, isBinary) => {
    if (isBinary) return;
    const m = JSON.parse(data.toString());
    if (m.op === "status") statuses.push(m);
  });
  const bad = [
    "{not json",
    JSON.stringify({ op: "noSuchOp" }),
    JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 999999 }] }),
    JSON.stringify({ op: "subscribe" }),
    JSON.stringify({ op: "unsubscribe", subscriptionIds: [4242] }),
    // Hostile: nested 100000 deep (a recursive reply would overflow the stack), a number out
    // of every range, and more ids than any viewer sends.
    `{"op":"unsubscribe","subscriptionIds":${"[".repeat(100000)}${"]".repeat(100000)}}`,
    '{"op":"subscribe","subscriptions":[{"id":1e400,"channelId":1}]}',
    JSON.stringify({ op: "unsubscribe", subscriptionIds: Array.from({ length: 20000 }, (_, i) => i) }),
  ];
  for (const frame of bad) raw.send(frame);
  raw.send(Buffer.from([0x7f, 1, 2]));  // unknown binary opcode
  raw.send(Buffer.from([0x01]));  // client message too short
  const beatsBefore = heartbeats;
  await sleep(3000);
  const errors = statuses.filter((s) => s.level === 2).length;
  if (errors < bad.length + 2) fail(`${errors} error statuses for ${bad.length + 2} bad frames: ${JSON.stringify(statuses)}`);
  if (raw.readyState !== WebSocket.OPEN) fail("the server closed the connection that sent bad frames");
  if (heartbeats <= beatsBefore) fail("the other client stopped receiving during the bad frames");
  if (watcherState.lastStatus) fail(`the other client got a status: ${JSON.stringify(watcherState.lastStatus)}`);
  raw.close();
  watcher.ws.close();
  // A new client is served as before.
  let served = false;
  const again = await connect(opt.subprotocol, (c) => track(c, ["/nextview/status"], () => (served = true)));
  await sleep(2500);
  if (!served) fail("a client connecting after the bad frames received nothing");
  again.ws.close();
  return { statuses: statuses.map((s) => s.message), heartbeats_during: heartbeats - beatsBefore };
}

/// The bridge's latest heartbeat counters, by name.
async function bridgeCounters(client, state, waitMs) {
  let counters = null;
  const deadline = Date.now() + waitMs;
  while (Date.now() < deadline) {
    if (state.bridgeStatus) counters = Object.fromEntries(state.bridgeStatus.counters.map((c) => [c.name, Number(c.value)]));
    if (counters && counters["client_published"] + (counters["rejected.client_publication"] ?? 0) >= 3) break;
    await sleep(200);
  }
  return counters ?? {};
}

async function publish() {
  const topic = opt.topic ?? "/nextview/goal_pose";
  const expectRefusal = opt["expect-refusal"] === "1";
  const statuses = [];
  const { ws, client, state } = await connect(opt.subprotocol, (c) => {
    const st = track(c, ["/nextview/status"], (t, m) => {
      if (m.component_name === "foxglove_bridge") st.bridgeStatus = m;
    });
    c.on("status", (s) => statuses.push(s));
    return st;
  });
  const deadline = Date.now() + 20000;
  while (!state.serverInfo && Date.now() < deadline) await sleep(50);
  const canPublish = state.serverInfo?.capabilities?.includes("clientPublish");
  if (expectRefusal) {
    if (canPublish) fail("the server offers clientPublish though it is off");
    client.advertise({ topic, encoding: "cdr", schemaName: "geometry_msgs/msg/PoseStamped" });
    await sleep(1500);
    if (!statuses.some((s) => s.level === 2)) fail("advertising without clientPublish got no error status");
    ws.close();
    return { statuses: statuses.map((s) => s.message) };
  }
  if (!canPublish) fail("the server does not offer clientPublish");
  // The goal topic's schema as the server advertises it (the bridge's own writer is on it).
  let schema = null;
  while (!schema && Date.now() < deadline) {
    schema = [...state.channels.values()].find((c) => c.topic === topic)?.schema;
    await sleep(50);
  }
  if (!schema) throw new Error(`${topic} was never advertised`);
  const writer = new MessageWriter(parse(schema, { ros2: true }));
  const goal = (frame) => ({
    header: { stamp: { sec: 1, nanosec: 0 }, frame_id: frame },
    pose: { position: { x: 0.25, y: 0, z: 0.5 }, orientation: { x: 0, y: 0, z: 0, w: 1 } },
  });
  const channel = client.advertise({ topic, encoding: "cdr", schemaName: "geometry_msgs/msg/PoseStamped" });
  await sleep(300);
  client.sendMessage(channel, writer.writeMessage(goal("world")));
  client.sendMessage(channel, writer.writeMessage(goal("map")));
  client.sendMessage(channel, writer.writeMessage(goal("world")).slice(0, 10));
  const counters = await bridgeCounters(client, state, 8000);
  if (counters["client_published"] !== 1) fail(`client_published ${counters["client_published"]}, expected 1`);
  if (counters["rejected.client_publication"] !== 2)
    fail(`rejected.client_publication ${counters["rejected.client_publication"]}, expected 2`);
  client.unadvertise(channel);
  ws.close();
  return { counters };
}

async function time() {
  const [lo, hi] = (opt["time-range-s"] ?? "0,1e12").split(",").map(Number);
  const times = [];
  const { ws, state } = await connect(opt.subprotocol, (c) => {
    c.on("time", ({ timestamp }) => times.push(Number(timestamp) / 1e9));
    return track(c, []);
  });
  await sleep(Number(opt["duration-s"] ?? 4) * 1000);
  ws.close();
  if (!state.serverInfo?.capabilities?.includes("time")) fail("the server does not offer the time capability");
  if (times.length < 5) fail(`${times.length} time frames`);
  for (let i = 1; i < times.length; i++) if (times[i] < times[i - 1]) fail(`time went back: ${times[i - 1]} -> ${times[i]}`);
  for (const t of times) if (t < lo || t > hi) fail(`time ${t} s outside [${lo}, ${hi}]`);
  return { time_frames: times.length, first_s: times[0], last_s: times[times.length - 1] };
}

async function latched() {
  const topic = opt.topic ?? "/tf_static";
  const got = [0, 0];
  const first = await connect(opt.subprotocol, (c) => track(c, [topic], () => got[0]++));
  const deadline = Date.now() + 20000;
  while (got[0] === 0 && Date.now() < deadline) await sleep(50);
  if (got[0] === 0) fail(`the first client got nothing on ${topic}`);
  const second = await connect(opt.subprotocol, (c) => track(c, [topic], () => got[1]++));
  const later = Date.now() + 10000;
  while (got[1] === 0 && Date.now() < later) await sleep(50);
  if (got[1] === 0) fail(`the second client got nothing on ${topic} (latched samples reach only the first?)`);
  first.ws.close();
  second.ws.close();
  return { first_client_samples: got[0], second_client_samples: got[1] };
}

async function follow() {
  const events = [];
  let channelId = null;
  const { ws, state } = await connect(opt.subprotocol, (c) => {
    const st = track(c, []);
    c.on("advertise", (channels) => {
      const channel = channels.find((ch) => ch.topic === opt.topic);
      if (channel && channelId === null) {
        channelId = channel.id;
        events.push("advertised");
        console.log("advertised");
      }
    });
    c.on("unadvertise", (ids) => {
      if (ids.includes(channelId) && !events.includes("unadvertised")) {
        events.push("unadvertised");
        console.log("unadvertised");
      }
    });
    return st;
  });
  const deadline = Date.now() + durationS * 1000;
  while (!events.includes("unadvertised") && Date.now() < deadline) await sleep(50);
  ws.close();
  if (!events.includes("advertised")) fail(`${opt.topic} was never advertised`);
  else if (!events.includes("unadvertised")) fail(`${opt.topic} was not unadvertised when its writer left`);
  return { events, channels_left: [...state.channels.values()].map((c) => c.topic) };
}

try {
  const modes = { watch, stall, malformed, publish, time, follow, latched };
  if (!modes[mode]) throw new Error(`unknown mode '${mode}' (watch, stall, malformed)`);
  const result = await modes[mode]();
  console.log(JSON.stringify({ ...result, failures }, null, 1));
} catch (e) {
  fail(e.stack ?? String(e));
  console.log(JSON.stringify({ failures }, null, 1));
}
process.exit(failures.length ? 1 : 0);
