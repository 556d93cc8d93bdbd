// Reads an MCAP file the way Foxglove does: @mcap/core's indexed reader (so the summary,
// chunk indexes and message indexes must be valid) with @mcap/support's decompressors, then
// decodes every message with @foxglove/rosmsg2-serialization from the schema stored in the file.
// Usage: node mcap_check.mjs FILE [--expect /topic=COUNT ...] [--stream]
//   --stream: read front to back with McapStreamReader instead (for files cut short), and
//             print how many messages precede the cut.
// Prints one line per topic: "<topic> <count>"; exits 1 on any failure or unmet expectation.
import { open } from "node:fs/promises";
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

const args = process.argv.slice(2);
const file = args[0];
const stream = args.includes("--stream");
const expectations = {};
for (let i = 1; i < args.length; i++) {
  if (args[i] === "--expect") {
    const [topic, count] = args[++i].split("=");
    expectations[topic] = Number(count);
  }
}
const decompressHandlers = await loadDecompressHandlers();
const counts = {};
const readers = new Map();
let failures = 0;
let reported = 0;
function fail(message) {
  failures++;
  if (reported++ < 10) console.error(message);
}

function decode(schema, channel, data) {
  if (!readers.has(channel.id)) {
    if (schema.encoding !== "ros2msg" || channel.messageEncoding !== "cdr")
      throw new Error(`${channel.topic}: not the ROS 2 profile (${schema.encoding}/${channel.messageEncoding})`);
    readers.set(channel.id, new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })));
  }
  return readers.get(channel.id).readMessage(data);
}

function count(topic) {
  counts[topic] = (counts[topic] ?? 0) + 1;
}

if (!stream) {
  const handle = await open(file, "r");
  const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
  if (reader.header.profile !== "ros2") {
    console.error(`profile is '${reader.header.profile}', not ros2`);
    failures++;
  }
  for (const channel of reader.channelsById.values()) {
    if (!channel.metadata.get("offered_qos_profiles")) {
      console.error(`${channel.topic}: no offered_qos_profiles metadata`);
      failures++;
    }
  }
  for await (const message of reader.readMessages()) {
    const channel = reader.channelsById.get(message.channelId);
    const schema = reader.schemasById.get(channel.schemaId);
    try {
      decode(schema, channel, message.data);
      count(channel.topic);
    } catch (e) {
      fail(`${channel.topic}: cannot decode: ${e.message}`);
    }
  }
  const stats = reader.statistics;
  const total = Object.values(counts).reduce((a, b) => a + b, 0);
  if (!stats || Number(stats.messageCount) !== total) {
    console.error(`statistics say ${stats?.messageCount} messages, read ${total}`);
    failures++;
  }
  await handle.close();
} else {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(readFileSync(file));
  const schemas = new Map();
  const channels = new Map();
  for (;;) {
    let record;
    try {
      record = reader.nextRecord();
    } catch (e) {
      console.error(`stopped at damage: ${e.message}`);
      break;
    }
    if (!record) break;
    if (record.type === "Schema") schemas.set(record.id, record);
    else if (record.type === "Channel") channels.set(record.id, record);
    else if (record.type === "Message") {
      const channel = channels.get(record.channelId);
      try {
        decode(schemas.get(channel.schemaId), channel, record.data);
        count(channel.topic);
      } catch (e) {
        fail(`${channel.topic}: cannot decode: ${e.message}`);
      }
    }
  }
  console.log(`complete: ${reader.done()}`);
}
for (const [topic, n] of Object.entries(counts).sort()) console.log(`${topic} ${n}`);
for (const [topic, n] of Object.entries(expectations)) {
  if ((counts[topic] ?? 0) !== n) {
    console.error(`${topic}: expected ${n} messages, read ${counts[topic] ?? 0}`);
    failures++;
  }
}
process.exit(failures ? 1 : 0);
