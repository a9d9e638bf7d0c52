#!/usr/bin/env node
// Independent check of a carenav MCAP log with Foxglove's own readers.
//
//   node tools/mcap-validate/validate.mjs FILE.mcap EXPECTED.json
//
// Reads FILE with BOTH @mcap/core's McapIndexedReader (over @mcap/nodejs's
// FileHandleReadable) and McapStreamReader, recomputes every chunk CRC, the data
// section CRC and the summary CRC here (with @foxglove/crc, not our C++ code), and
// compares topics, schema names/encodings, message encodings, per-channel and
// total message counts, and log-time order against EXPECTED.json:
//
//   { "message_count": N, "compression": "zstd" | "",
//     "channels": [ { "topic", "schema_name", "schema_encoding", "message_encoding",
//                     "message_count" }, ... ] }
//
// or a carenav run summary JSON (`carenav --log F.mcap --summary S.json`), whose
// "log" object has that shape.
//
// zstd chunks are decompressed with fzstd (pure JavaScript, no native or WASM
// build step). Exit 0 when everything matches, 1 with one line per problem.
import { existsSync } from "node:fs";
import { open, readFile } from "node:fs/promises";

const here = new URL(".", import.meta.url);
if (!existsSync(new URL("node_modules/@mcap/core", here)) || !existsSync(new URL("node_modules/fzstd", here))) {
  console.error(
    "mcap-validate: tools/mcap-validate/node_modules is missing: run scripts/setup.sh " +
      "(or npm ci --prefix tools/mcap-validate)",
  );
  process.exit(1);
}
const { McapIndexedReader, McapStreamReader } = await import("@mcap/core");
const { FileHandleReadable } = await import("@mcap/nodejs");
const { crc32 } = await import("@foxglove/crc");
const { decompress } = await import("fzstd");

const [file, expectedPath] = process.argv.slice(2);
if (!file || !expectedPath) {
  console.error("usage: validate.mjs FILE.mcap EXPECTED.json");
  process.exit(1);
}

const problems = [];
const fail = (msg) => problems.push(msg);
const decompressHandlers = {
  zstd: (buffer, size) => decompress(buffer, new Uint8Array(Number(size))),
};

function checkChannels(label, channels, schemas, counts, expected) {
  const byTopic = new Map();
  for (const ch of channels.values()) byTopic.set(ch.topic, ch);
  const want = new Set(expected.channels.map((c) => c.topic));
  for (const topic of byTopic.keys()) if (!want.has(topic)) fail(`${label}: unexpected channel ${topic}`);
  let total = 0;
  for (const e of expected.channels) {
    const ch = byTopic.get(e.topic);
    if (!ch) {
      fail(`${label}: channel ${e.topic} missing`);
      continue;
    }
    const schema = schemas.get(ch.schemaId);
    if (!schema) fail(`${label}: ${e.topic}: schema ${ch.schemaId} missing`);
    else {
      if (schema.name !== e.schema_name) fail(`${label}: ${e.topic}: schema name ${schema.name}, expected ${e.schema_name}`);
      if (schema.encoding !== e.schema_encoding)
        fail(`${label}: ${e.topic}: schema encoding ${schema.encoding}, expected ${e.schema_encoding}`);
    }
    if (ch.messageEncoding !== e.message_encoding)
      fail(`${label}: ${e.topic}: message encoding ${ch.messageEncoding}, expected ${e.message_encoding}`);
    const n = counts.get(ch.id) ?? 0;
    total += n;
    if (n !== e.message_count) fail(`${label}: ${e.topic}: ${n} messages, expected ${e.message_count}`);
  }
  if (total !== expected.message_count) fail(`${label}: ${total} messages in all, expected ${expected.message_count}`);
}

function checkMessage(label, channels, msg, lastTime, textDecoder) {
  const ch = channels.get(msg.channelId);
  if (!ch) {
    fail(`${label}: message on unknown channel ${msg.channelId}`);
    return lastTime;
  }
  if (ch.messageEncoding === "json") {
    try {
      JSON.parse(textDecoder.decode(msg.data));
    } catch (e) {
      fail(`${label}: ${ch.topic} seq ${msg.sequence}: not valid JSON: ${e.message}`);
    }
  }
  return msg.logTime;
}

async function indexed(expected, bytes) {
  const handle = await open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({
      readable: new FileHandleReadable(handle),
      decompressHandlers,
    });
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    // Data section CRC: every byte from the start of the file up to the Data End record.
    if (reader.dataSectionCrc === undefined || reader.dataSectionCrc === 0) fail("indexed: Data End holds no CRC");
    else {
      const computed = crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
      if (computed !== reader.dataSectionCrc)
        fail(`data section CRC mismatch: stored ${reader.dataSectionCrc}, computed ${computed}`);
    }
    // Summary CRC: from summary_start up to and including the Footer's summary_offset_start.
    const footerStart = bytes.length - 8 - 9 - 20;
    if (reader.footer.summaryCrc === 0) fail("indexed: Footer holds no summary CRC");
    else {
      const computed = crc32(bytes.subarray(Number(reader.footer.summaryStart), footerStart + 9 + 16));
      if (computed !== reader.footer.summaryCrc)
        fail(`summary CRC mismatch: stored ${reader.footer.summaryCrc}, computed ${computed}`);
    }
    // Chunk CRCs, recomputed from the raw chunk records the index points at.
    if (reader.chunkIndexes.length === 0) fail("indexed: no chunk indexes");
    for (const ci of reader.chunkIndexes) {
      const at = Number(ci.chunkStartOffset);
      if (bytes[at] !== 0x06) {
        fail(`chunk index points at offset ${at}, which is not a Chunk record`);
        continue;
      }
      let p = at + 9 + 16;
      const usize = Number(view.getBigUint64(p, true));
      const stored = view.getUint32(p + 8, true);
      const clen = view.getUint32(p + 12, true);
      const compression = new TextDecoder().decode(bytes.subarray(p + 16, p + 16 + clen));
      p += 16 + clen;
      const rlen = Number(view.getBigUint64(p, true));
      const records = bytes.subarray(p + 8, p + 8 + rlen);
      if (compression !== ci.compression) fail(`chunk at ${at}: compression ${compression}, index says ${ci.compression}`);
      if (expected.compression !== undefined && compression !== expected.compression)
        fail(`chunk at ${at}: compression '${compression}', expected '${expected.compression}'`);
      let data;
      try {
        data = compression === "" ? records : compression === "zstd" ? decompress(records) : undefined;
      } catch (e) {
        fail(`chunk at ${at}: ${compression} decompression failed: ${e.message}`);
        continue;
      }
      if (!data) {
        fail(`chunk at ${at}: unsupported compression ${compression}`);
        continue;
      }
      if (data.length !== usize) fail(`chunk at ${at}: ${data.length} uncompressed bytes, header says ${usize}`);
      const computed = crc32(data);
      if (stored === 0) fail(`chunk at ${at}: no CRC`);
      else if (computed !== stored) fail(`chunk at ${at}: CRC mismatch: stored ${stored}, computed ${computed}`);
    }
    const counts = new Map();
    let last = -1n;
    const td = new TextDecoder();
    for await (const msg of reader.readMessages({ validateCrcs: true })) {
      counts.set(msg.channelId, (counts.get(msg.channelId) ?? 0) + 1);
      if (msg.logTime < last) fail(`indexed: log time ${msg.logTime} after ${last}: not in log-time order`);
      last = checkMessage("indexed", reader.channelsById, msg, last, td);
    }
    checkChannels("indexed", reader.channelsById, reader.schemasById, counts, expected);
    const stats = reader.statistics;
    if (!stats) fail("indexed: no Statistics record");
    else if (Number(stats.messageCount) !== expected.message_count)
      fail(`indexed: Statistics count ${stats.messageCount} messages, expected ${expected.message_count}`);
    return reader.chunkIndexes.length;
  } finally {
    await handle.close();
  }
}

function stream(expected, bytes, chunkCount) {
  const reader = new McapStreamReader({ includeChunks: true, decompressHandlers, validateCrcs: true });
  const channels = new Map();
  const schemas = new Map();
  const counts = new Map();
  const td = new TextDecoder();
  let chunks = 0;
  let last = -1n;
  // Feed in odd-sized pieces so records straddle append() calls.
  for (let off = 0; off < bytes.length; off += 65521) reader.append(bytes.subarray(off, off + 65521));
  for (let rec; (rec = reader.nextRecord()); ) {
    if (rec.type === "Schema") schemas.set(rec.id, rec);
    else if (rec.type === "Channel") channels.set(rec.id, rec);
    else if (rec.type === "Chunk") ++chunks;
    else if (rec.type === "Message") {
      counts.set(rec.channelId, (counts.get(rec.channelId) ?? 0) + 1);
      if (rec.logTime < last) fail(`stream: log time ${rec.logTime} after ${last} in file order`);
      last = checkMessage("stream", channels, rec, last, td);
    }
  }
  if (!reader.done()) fail(`stream: file not complete (${reader.bytesRemaining()} bytes left unparsed)`);
  if (chunks !== chunkCount) fail(`stream: ${chunks} chunks, the summary indexes ${chunkCount}`);
  checkChannels("stream", channels, schemas, counts, expected);
}

try {
  let expected = JSON.parse(await readFile(expectedPath, "utf8"));
  // A carenav run summary (--summary with --log) holds the expectations under "log".
  if (expected.channels === undefined && expected.log !== undefined) expected = expected.log;
  const bytes = new Uint8Array(await readFile(file));
  const chunkCount = await indexed(expected, bytes);
  stream(expected, bytes, chunkCount);
} catch (e) {
  fail(`error: ${e.message}`);
}
if (problems.length > 0) {
  for (const p of problems) console.error(`mcap-validate: ${file}: ${p}`);
  process.exit(1);
}
console.log(`mcap-validate: ${file}: OK`);
