// Reads a recorder's recording.mcap back with the reference readers and checks it against the
// CSV files of the same run (recorder_mcap_graph_test):
//  - @mcap/core's stream reader: magic, every record, footer (CRCs checked where not 0);
//  - @mcap/core's indexed reader: the summary's schemas, channels and statistics;
//  - per port, the messages of /selfmotion/<port> (and /joint_states, /tf for joint_state) are the
//    CSV's rows: as many, in order, log_time = publish_time = time_ns;
//  - every /joint_states message decodes with @foxglove/rosmsg2-serialization and the ROS 2 Humble
//    definitions of @foxglove/rosmsg-msgs-common; positions, velocities, efforts equal the CSV's
//    (to 1e-12), header.stamp = time_ns, the names are the URDF's; every /tf decodes too;
//  - every /selfmotion/ message decodes with @foxglove/omgidl-serialization from the channel's
//    omgidl schema (the IDL text), and its scalars and arrays equal the CSV row's columns.
// Usage: node check.mjs RUN_DIR JOINT_NAME,... ; prints one line of figures, exits 1 on a failure.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { ros2humble } from "@foxglove/rosmsg-msgs-common";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader as IdlReader } from "@foxglove/omgidl-serialization";
import { readFileSync, readdirSync } from "node:fs";
import { join } from "node:path";

const [dir, namesArg] = process.argv.slice(2);
const jointNames = (namesArg ?? "").split(",").filter((s) => s);
let failures = 0;
const fail = (msg) => {
  failures++;
  if (failures <= 20) console.error("FAIL: " + msg);
};
const check = (ok, msg) => {
  if (!ok) fail(msg);
};

const bytes = new Uint8Array(readFileSync(join(dir, "recording.mcap")));

// --- the whole file, record by record ---
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
const records = [];
for (let r; (r = stream.nextRecord()); ) records.push(r);
check(stream.done(), "stream reader: not done after the last record (no footer and magic?)");
const kinds = records.map((r) => r.type);
check(kinds[0] === "Header", `first record ${kinds[0]}, want Header`);
check(kinds[kinds.length - 1] === "Footer", `last record ${kinds[kinds.length - 1]}, want Footer`);
check(kinds.includes("DataEnd"), "no DataEnd record");
const messages = records.filter((r) => r.type === "Message");

// --- the summary ---
const reader = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  },
});
check(reader.statistics !== undefined, "no Statistics in the summary");
const channels = [...reader.channelsById.values()];
const byTopic = new Map(channels.map((c) => [c.topic, c]));
check(Number(reader.statistics.messageCount) === messages.length,
  `statistics: ${reader.statistics.messageCount} messages, the data section has ${messages.length}`);
for (const c of channels) {
  const n = messages.filter((m) => m.channelId === c.id).length;
  check(Number(reader.statistics.channelMessageCounts.get(c.id)) === n,
    `statistics: ${c.topic} counts ${reader.statistics.channelMessageCounts.get(c.id)}, the file has ${n}`);
  const s = reader.schemasById.get(c.schemaId);
  check(s !== undefined, `${c.topic}: schema ${c.schemaId} missing from the summary`);
  check(c.messageEncoding === "cdr", `${c.topic}: message encoding ${c.messageEncoding}`);
}

// --- CSV ---
// A CSV number: std::to_chars writes infinities and NaN as inf, -inf, nan.
const csvNumber = (cell) => ({ inf: Infinity, "-inf": -Infinity, nan: NaN, "-nan": NaN })[cell] ?? Number(cell);
function readCsv(path) {
  const lines = readFileSync(path, "utf8").split("\n").filter((l) => l.length);
  const header = lines[0].split(",");
  const col = (name) => header.indexOf(name);
  return { col, rows: lines.slice(1).map((l) => l.split(",")) };
}
const ports = readdirSync(dir).filter((f) => f.endsWith(".csv")).map((f) => f.slice(0, -4)).sort();
check(ports.length > 0, "no CSV files");

const perChannel = (topic) => messages.filter((m) => m.channelId === byTopic.get(topic)?.id);
const decoder = new TextDecoder();
const figures = [];
for (const port of ports) {
  const csv = readCsv(join(dir, port + ".csv"));
  const tcol = csv.col("time_ns");
  const topic = "/selfmotion/" + port;
  const c = byTopic.get(topic);
  if (!c) {
    fail(`no channel ${topic}`);
    continue;
  }
  const s = reader.schemasById.get(c.schemaId);
  check(s.encoding === "omgidl", `${topic}: schema encoding ${s.encoding}`);
  check(/^selfmotion::msgs::\w+$/.test(s.name), `${topic}: schema name ${s.name}`);
  check(decoder.decode(s.data).includes("struct " + s.name.split("::").pop() + " {"), `${topic}: the IDL has no struct of ${s.name}`);
  const topics = port === "joint_state" ? [topic, "/joint_states", "/tf"] : [topic];
  for (const t of topics) {
    const ms = perChannel(t);
    check(ms.length === csv.rows.length, `${t}: ${ms.length} messages, ${port}.csv has ${csv.rows.length} rows`);
    for (let i = 0; i < Math.min(ms.length, csv.rows.length); i++) {
      const want = BigInt(csv.rows[i][tcol]);
      if (ms[i].logTime !== want || ms[i].publishTime !== want) {
        fail(`${t}[${i}]: log_time ${ms[i].logTime}, publish_time ${ms[i].publishTime}, CSV time_ns ${want}`);
      }
      if (ms[i].sequence !== i) fail(`${t}[${i}]: sequence ${ms[i].sequence}`);
    }
    figures.push(`${t} ${ms.length}`);
  }
  // The selfmotion CDR: encapsulation CDR_LE; decoded from the schema, the stamp and every
  // top-level scalar or array the CSV has a column of (name, name0..nameN) equal the row's.
  let idl;
  try {
    idl = new IdlReader(s.name, parseIDL(decoder.decode(s.data)));
  } catch (e) {
    fail(`${topic}: the omgidl schema does not parse: ${e}`);
    continue;
  }
  const same = (v, cell) => (typeof v === "bigint" ? v === BigInt(cell) : typeof v === "boolean" ? Number(v) === Number(cell) : Object.is(v, csvNumber(cell)) || v === csvNumber(cell));
  let compared = 0;
  perChannel(topic).forEach((m, i) => {
    if (i >= csv.rows.length) return;
    if (m.data[0] !== 0 || m.data[1] !== 1) fail(`${topic}[${i}]: encapsulation ${m.data[0]} ${m.data[1]}, want CDR_LE`);
    let msg;
    try {
      msg = idl.readMessage(m.data);
    } catch (e) {
      return fail(`${topic}[${i}] does not decode as ${s.name}: ${e}`);
    }
    const row = csv.rows[i];
    const cell = (name) => row[csv.col(name)];
    if (!same(msg.stamp.time_ns, cell("time_ns")) || !same(msg.stamp.cycle, cell("cycle"))) fail(`${topic}[${i}]: stamp differs from the CSV's`);
    for (const [key, v] of Object.entries(msg)) {
      if (typeof v !== "object" && csv.col(key) >= 0 && typeof v !== "string") {
        compared++;
        if (!same(v, cell(key))) fail(`${topic}[${i}].${key} = ${v}, CSV ${cell(key)}`);
      } else if (v !== null && typeof v === "object" && csv.col(key + "0") >= 0) {
        const a = Array.from(Object.values(v));
        for (let k = 0; k < a.length && csv.col(key + k) >= 0; k++, compared++) {
          if (!same(a[k], cell(key + k))) fail(`${topic}[${i}].${key}[${k}] = ${a[k]}, CSV ${cell(key + k)}`);
        }
      }
    }
  });
  check(compared > 0, `${topic}: no field compared with the CSV`);
}

// --- ROS 2 decoding ---
function rosReader(name) {
  const root = ros2humble[name];
  return new MessageReader([root, ...Object.values(ros2humble).filter((d) => d !== root)]);
}
let maxError = 0, jointStates = 0, tfs = 0, frames = 0;
if (ports.includes("joint_state")) {
  const js = readCsv(join(dir, "joint_state.csv"));
  const jsSchema = reader.schemasById.get(byTopic.get("/joint_states")?.schemaId);
  check(jsSchema?.name === "sensor_msgs/msg/JointState" && jsSchema?.encoding === "ros2msg",
    `/joint_states schema ${jsSchema?.name} ${jsSchema?.encoding}`);
  check(decoder.decode(jsSchema?.data ?? new Uint8Array()).includes("=".repeat(80) + "\nMSG: std_msgs/Header\n"),
    "/joint_states: the definition lacks its std_msgs/Header part");
  const r = rosReader("sensor_msgs/JointState");
  const cols = (prefix) => [...Array(7).keys()].map((k) => js.col(prefix + k));
  const [cq, cv, ce] = [cols("q"), cols("q_dot"), cols("tau_measured")];
  perChannel("/joint_states").forEach((m, i) => {
    let msg;
    try {
      msg = r.readMessage(m.data);
    } catch (e) {
      return fail(`/joint_states[${i}] does not decode: ${e}`);
    }
    jointStates++;
    const row = js.rows[i];
    if (!row) return;
    const stamp = BigInt(msg.header.stamp.sec) * 1000000000n + BigInt(msg.header.stamp.nanosec);
    if (stamp !== BigInt(row[js.col("time_ns")])) fail(`/joint_states[${i}]: stamp ${stamp}, CSV ${row[js.col("time_ns")]}`);
    if (msg.header.frame_id !== "") fail(`/joint_states[${i}]: frame_id '${msg.header.frame_id}'`);
    if (msg.name.join(",") !== jointNames.join(",")) fail(`/joint_states[${i}]: names ${msg.name}, want ${jointNames}`);
    for (const [field, c] of [["position", cq], ["velocity", cv], ["effort", ce]]) {
      const v = msg[field];
      if (v.length !== 7) fail(`/joint_states[${i}].${field}: ${v.length} values`);
      for (let k = 0; k < 7; k++) {
        const want = csvNumber(row[c[k]]);
        const e = Object.is(v[k], want) ? 0 : Math.abs(v[k] - want);
        maxError = Math.max(maxError, Number.isNaN(e) ? Infinity : e);
      }
    }
  });
  check(maxError <= 1e-12, `/joint_states: largest difference to the CSV ${maxError}`);
  const tr = rosReader("tf2_msgs/TFMessage");
  perChannel("/tf").forEach((m, i) => {
    let msg;
    try {
      msg = tr.readMessage(m.data);
    } catch (e) {
      return fail(`/tf[${i}] does not decode: ${e}`);
    }
    tfs++;
    frames = msg.transforms.length;
    for (const t of msg.transforms) {
      const q = t.transform.rotation;
      const norm = Math.hypot(q.x, q.y, q.z, q.w);
      if (Math.abs(norm - 1) > 1e-9) fail(`/tf[${i}] ${t.child_frame_id}: quaternion norm ${norm}`);
      if (t.header.frame_id === "" || t.child_frame_id === "") fail(`/tf[${i}]: empty frame name`);
    }
  });
  check(frames > 0, "/tf: no transforms");
}

console.log(`mcap check: ${records.length} records, ${channels.length} channels, ${messages.length} messages (` +
  figures.join(", ") + `); every /selfmotion/ message decoded from its IDL; ${jointStates} JointState and ${tfs} TFMessage (${frames} frames) decoded; ` +
  `largest |position/velocity/effort - CSV| ${maxError}; ${failures} failure(s)`);
process.exit(failures === 0 ? 0 : 1);
