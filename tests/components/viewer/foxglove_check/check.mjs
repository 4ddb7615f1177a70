// viewer_foxglove_test: the viewer's Foxglove WebSocket endpoint of a running graph, read with the
// reference client (@foxglove/ws-protocol's FoxgloveClient over the `ws` package):
//  - the graph (foxglove_ping.yaml: a 1 kHz JointState source into the viewer) runs under the CLI;
//  - the client connects (retrying until the endpoint listens), gets serverInfo (clientPublish,
//    cdr) and the advertised channels /joint_states and /tf (cdr, ros2msg), subscribes to both;
//  - every frame decodes with @foxglove/rosmsg2-serialization from the advertised schema parsed by
//    @foxglove/rosmsg: the joint names are the URDF's, the positions finite, q[0] changes;
//  - after 100 joint states: bad input on a second connection (not JSON, an unknown op, a
//    subscription to an unknown channel, a binary frame of an unknown opcode, a message on a
//    channel never advertised) gets one error status each, and the frames keep coming;
//  - it advertises /selfmotion/goal and sends one valid PoseStamped and one truncated one: an info
//    status for the first, an error status for the second;
//  - a client without the subprotocol is refused at the handshake;
//  - SIGINT ends the graph; its summary counts 1 goal received, 1 rejected, the bad requests.
// Every wait is on an event, under one overall timeout (TIMEOUT_S, default 150 s).
// Usage: node check.mjs CLI GRAPH OUT_DIR PORT   (SELFMOTION_DOMAIN from the environment)
import wsProtocol from "@foxglove/ws-protocol";  // CommonJS: no named exports
import rosmsg from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import { ros2humble } from "@foxglove/rosmsg-msgs-common";
import WebSocket from "ws";
import { spawn } from "node:child_process";
import { createWriteStream, readFileSync } from "node:fs";
import { join } from "node:path";

const { FoxgloveClient } = wsProtocol;
const { parse } = rosmsg;

const [cli, graph, outDir, port] = process.argv.slice(2);
const url = `ws://127.0.0.1:${port}`;
const expectedNames = ["joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6", "joint_7"];
const wanted = 100;
const summaryPath = join(outDir, "summary.json");
const logPath = join(outDir, "graph.log");

let graphProcess = null;
let stopping = false;
function fail(why) {
  console.error(`FAIL: ${why} (the graph's log: ${logPath})`);
  if (graphProcess && graphProcess.exitCode === null) graphProcess.kill("SIGKILL");
  process.exit(1);
}
const overall = setTimeout(() => fail(`not done within ${process.env.TIMEOUT_S ?? 150} s`),
  1000 * Number(process.env.TIMEOUT_S ?? 150));

// An event as a promise: resolves when `test` first returns a value other than undefined.
function waitFor(emitter, event, test = (x) => x) {
  return new Promise((resolve) => {
    const listener = (...args) => {
      const r = test(...args);
      if (r !== undefined) {
        emitter.off(event, listener);
        resolve(r);
      }
    };
    emitter.on(event, listener);
  });
}

// --- the graph ---
const log = createWriteStream(logPath);
graphProcess = spawn(cli, ["run", graph, "--duration", "300", "--summary", summaryPath],
  { env: process.env, stdio: ["ignore", "pipe", "pipe"] });
graphProcess.stdout.pipe(log);
graphProcess.stderr.pipe(log);
const graphExit = new Promise((resolve) => graphProcess.on("exit", (code, signal) => resolve({ code, signal })));
graphExit.then(({ code, signal }) => {
  if (!stopping) fail(`the graph exited early (code ${code}, signal ${signal})`);
});

// Connects once the endpoint listens: a refused attempt (error event) is retried after 200 ms.
// setup(ws) runs before the handshake, so that no message of the server is missed.
async function connect(setup) {
  for (;;) {
    const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    const opened = new Promise((resolve) => {
      ws.once("open", () => resolve(true));
      ws.once("error", () => resolve(false));
    });
    const context = setup(ws);
    if (await opened) return context;
    await new Promise((r) => setTimeout(r, 200));
  }
}

// --- the reference client ---
const { client, serverInfo, advertised } = await connect((ws) => {
  const client = new FoxgloveClient({ ws });
  return { client, serverInfo: waitFor(client, "serverInfo"), advertised: waitFor(client, "advertise") };
});
client.on("error", (e) => fail(`client error: ${e}`));
const info = await serverInfo;
if (!info.capabilities.includes("clientPublish")) fail(`serverInfo capabilities ${info.capabilities}`);
if (!info.supportedEncodings?.includes("cdr")) fail(`serverInfo supportedEncodings ${info.supportedEncodings}`);
const baseFrame = info.metadata?.base_frame ?? "";
const channels = await advertised;
const byTopic = new Map(channels.map((c) => [c.topic, c]));
const readers = new Map();
for (const [topic, schemaName] of [["/joint_states", "sensor_msgs/msg/JointState"], ["/tf", "tf2_msgs/msg/TFMessage"]]) {
  const c = byTopic.get(topic);
  if (!c) fail(`${topic} not advertised (got ${channels.map((x) => x.topic)})`);
  if (c.encoding !== "cdr" || c.schemaEncoding !== "ros2msg" || c.schemaName !== schemaName) {
    fail(`${topic}: ${c.encoding} ${c.schemaEncoding} ${c.schemaName}`);
  }
  readers.set(c.id, { topic, reader: new MessageReader(parse(c.schema, { ros2: true })) });
}

const subscriptions = new Map();  // subscription id -> channel id
for (const topic of ["/joint_states", "/tf"]) {
  const channelId = byTopic.get(topic).id;
  subscriptions.set(client.subscribe(channelId), channelId);
}
let jointStates = 0, tfs = 0, tfFrames = 0;
let qMin = Infinity, qMax = -Infinity, lastStamp = -1n;
const progress = new EventTarget();
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const channelId = subscriptions.get(subscriptionId);
  if (channelId === undefined) fail(`a message on subscription ${subscriptionId}, never subscribed`);
  const { topic, reader } = readers.get(channelId);
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  let m;
  try {
    m = reader.readMessage(bytes);
  } catch (e) {
    fail(`${topic}: frame ${jointStates + tfs} does not decode: ${e}`);
  }
  if (topic === "/joint_states") {
    if (m.name.join(",") !== expectedNames.join(",")) fail(`/joint_states names ${m.name}`);
    if (m.position.length !== 7 || !Array.from(m.position).every(Number.isFinite)) fail(`/joint_states positions ${m.position}`);
    const stamp = BigInt(m.header.stamp.sec) * 1000000000n + BigInt(m.header.stamp.nanosec);
    if (stamp !== timestamp) fail(`/joint_states: frame timestamp ${timestamp}, header stamp ${stamp}`);
    if (stamp <= lastStamp) fail(`/joint_states: stamp ${stamp} after ${lastStamp}`);
    lastStamp = stamp;
    qMin = Math.min(qMin, m.position[0]);
    qMax = Math.max(qMax, m.position[0]);
    ++jointStates;
  } else {
    if (m.transforms.length === 0) fail("/tf: no transforms");
    for (const t of m.transforms) {
      const r = t.transform.rotation;
      if (t.header.frame_id !== baseFrame) fail(`/tf: parent ${t.header.frame_id}, base frame ${baseFrame}`);
      if (Math.abs(Math.hypot(r.x, r.y, r.z, r.w) - 1) > 1e-9) fail(`/tf ${t.child_frame_id}: rotation not unit`);
    }
    tfFrames = m.transforms.length;
    ++tfs;
  }
  progress.dispatchEvent(new Event("frame"));
});
const frames = (n) => new Promise((resolve) => {
  const check = () => {
    if (jointStates >= n && tfs >= 1) {
      progress.removeEventListener("frame", check);
      resolve();
    }
  };
  progress.addEventListener("frame", check);
  check();
});
await frames(wanted);
if (!(qMax - qMin > 1e-3)) fail(`/joint_states q[0] does not change: [${qMin}, ${qMax}]`);

// --- bad input on a second connection: one error status each, nothing else changes ---
const rawStatuses = [];
const raw = await connect((ws) => {
  ws.on("message", (data, isBinary) => {
    if (isBinary) return;
    const m = JSON.parse(data.toString());
    if (m.op === "status") rawStatuses.push(m);
  });
  return ws;
});
const bad = [
  ["not JSON", "{op: subscribe"],
  ["an unknown op", JSON.stringify({ op: "frobnicate" })],
  ["an unknown channel", JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 99 }] })],
  ["a binary frame of an unknown opcode", Buffer.from([0x07, 1, 2, 3])],
  ["a message on a channel never advertised", Buffer.from([0x01, 9, 0, 0, 0, 0, 1, 0, 0])],
];
const errorsSeen = new Promise((resolve) => {
  const check = () => {
    if (rawStatuses.filter((s) => s.level === 2).length >= bad.length) resolve();
  };
  raw.on("message", check);
});
for (const [, payload] of bad) raw.send(payload);
await errorsSeen;
for (const s of rawStatuses) if (s.level !== 2) fail(`bad input answered with status level ${s.level}: ${s.message}`);
const before = jointStates;
await frames(before + 10);

// --- goals on /selfmotion/goal ---
const goalChannel = client.advertise({ topic: "/selfmotion/goal", encoding: "cdr", schemaName: "geometry_msgs/msg/PoseStamped" });
const root = ros2humble["geometry_msgs/PoseStamped"];
const writer = new MessageWriter([root, ...Object.values(ros2humble).filter((d) => d !== root)]);
const goal = writer.writeMessage({
  header: { stamp: { sec: 1, nanosec: 2 }, frame_id: baseFrame },
  pose: { position: { x: 0.4, y: -0.1, z: 0.6 }, orientation: { x: 0, y: 0, z: 0, w: 1 } },
});
const goalAnswered = waitFor(client, "status", (s) => (s.message.includes("goal") ? s : undefined));
client.sendMessage(goalChannel, goal);
const accepted = await goalAnswered;
if (accepted.level !== 0 || !accepted.message.includes("goal 1 received")) fail(`goal answered: ${JSON.stringify(accepted)}`);
const badGoalAnswered = waitFor(client, "status", (s) => (s.message.includes("goal") ? s : undefined));
client.sendMessage(goalChannel, goal.subarray(0, 20));
const rejected = await badGoalAnswered;
if (rejected.level !== 2 || !rejected.message.includes("rejected")) fail(`truncated goal answered: ${JSON.stringify(rejected)}`);

// --- no subprotocol: refused ---
const refused = await new Promise((resolve) => {
  const plain = new WebSocket(url);
  plain.once("open", () => { plain.close(); resolve(false); });
  plain.once("error", () => resolve(true));
  plain.once("unexpected-response", () => resolve(true));
});
if (!refused) fail("a client without the foxglove.websocket.v1 subprotocol was accepted");

// --- the graph's summary ---
client.close();
raw.close();
stopping = true;
graphProcess.kill("SIGINT");
const { code } = await graphExit;
if (code !== 0) fail(`the graph exited with ${code} after SIGINT`);
const summary = JSON.parse(readFileSync(summaryPath, "utf8"));
const n = (key) => summary[`viewer.foxglove_${key}`];
if (n("goals_received") !== 1) fail(`summary: foxglove_goals_received ${n("goals_received")}, expected 1`);
if (n("goals_rejected") !== 1) fail(`summary: foxglove_goals_rejected ${n("goals_rejected")}, expected 1`);
if (n("bad_requests") !== bad.length + 1) fail(`summary: foxglove_bad_requests ${n("bad_requests")}, expected ${bad.length + 1}`);
if (!(n("messages_sent") >= jointStates + tfs)) fail(`summary: foxglove_messages_sent ${n("messages_sent")} < ${jointStates + tfs} received`);
if (!(n("clients") >= 2)) fail(`summary: foxglove_clients ${n("clients")}`);
clearTimeout(overall);
console.log(`viewer_foxglove_test: ${jointStates} /joint_states and ${tfs} /tf frames (${tfFrames} transforms each) decoded, ` +
  `q[0] in [${qMin.toFixed(3)}, ${qMax.toFixed(3)}]; ${bad.length} bad inputs answered with errors; ` +
  `goals: ${n("goals_received")} received, ${n("goals_rejected")} rejected; ${n("messages_sent")} messages sent`);
