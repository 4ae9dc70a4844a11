// Reads a recording with readers written elsewhere (@mcap/core, @foxglove/omgidl-serialization):
// validates the file's CRCs, chunk index and summary, decodes every message with the schema the
// file carries, and compares each decoded message with flight-recorder's CSV export.
// usage: node mcap_external_check.cjs FILE.mcap CSV_DIR [COMPRESSION]   (NODE_PATH names the node_modules)
// With COMPRESSION ("zstd", "lz4", "" for none), every chunk must be compressed that way.
"use strict";
const fs = require("fs");
const path = require("path");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const { crc32 } = require("@foxglove/crc");

function fail(msg) {
  console.error("mcap_external_check: FAIL: " + msg);
  process.exit(1);
}

function parseCsv(text) {
  const rows = [];
  let row = [], field = "", quoted = false;
  for (let i = 0; i < text.length; ++i) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') { field += '"'; ++i; }
      else if (c === '"') quoted = false;
      else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ",") { row.push(field); field = ""; }
    else if (c === "\n") { row.push(field); rows.push(row); row = []; field = ""; }
    else field += c;
  }
  if (field !== "" || row.length) { row.push(field); rows.push(row); }
  return rows;
}

// Same flattening as the CSV export: arrays name_i, nested structs name.field, char arrays one string.
// The IDL parser reads `char` as uint8, so char arrays are found by name in the schema text.
function flatten(value, name, out, charFields) {
  const leaf = name.slice(name.lastIndexOf(".") + 1);
  if (ArrayBuffer.isView(value) && charFields.has(leaf)) {
    const s = Buffer.from(value.buffer, value.byteOffset, value.byteLength).toString("latin1");
    const nul = s.indexOf("\0");
    out.push([name, nul >= 0 ? s.slice(0, nul) : s]);
  } else if (Array.isArray(value) || ArrayBuffer.isView(value)) {
    Array.from(value).forEach((v, i) => flatten(v, `${name}_${i}`, out, charFields));
  } else if (value !== null && typeof value === "object") {
    for (const [k, v] of Object.entries(value)) flatten(v, name ? `${name}.${k}` : k, out, charFields);
  } else {
    out.push([name, value]);
  }
}

function same(decoded, text) {
  if (typeof decoded === "bigint") return BigInt(text) === decoded;
  if (typeof decoded === "number") return Number(text) === decoded || (Number.isNaN(decoded) && text.toLowerCase().includes("nan"));
  if (typeof decoded === "boolean") return text === String(decoded);
  return String(decoded) === text;
}

async function main() {
  const [file, csvDir, wantCompression] = process.argv.slice(2);
  if (!file || !csvDir) fail("usage: mcap_external_check.cjs FILE.mcap CSV_DIR");
  const bytes = new Uint8Array(fs.readFileSync(file));
  const decompressHandlers = await loadDecompressHandlers();

  // 1. Every record in file order, chunk CRCs checked by @mcap/core.
  const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  stream.append(bytes);
  const streamed = [];
  let dataEnd, footer, chunks = 0, offset = 0;
  for (let rec; (rec = stream.nextRecord()); ) {
    if (rec.type === "Message") streamed.push(rec);
    if (rec.type === "DataEnd") dataEnd = rec;
    if (rec.type === "Footer") footer = rec;
  }
  // Top-level records walked by hand as well: every length must land on the next record.
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  for (let at = 8; at < bytes.length - 8; ) {
    const op = bytes[at];
    const len = Number(view.getBigUint64(at + 1, true));
    if (at + 9 + len > bytes.length - 8) fail(`record at ${at} runs past the end`);
    if (op === 0x06) ++chunks;
    at += 9 + len;
    offset = at;
  }
  if (offset !== bytes.length - 8) fail("records do not end at the closing magic");
  if (!stream.done()) fail("stream reader did not reach the end of the file");
  if (!dataEnd || !footer) fail("no DataEnd or Footer record");
  // 2. The data-section and summary CRCs, over the bytes the spec names.
  const footerAt = bytes.length - 8 - 29;
  const summaryStart = Number(footer.summaryStart);
  const dataEndAt = summaryStart - (1 + 8 + 4);
  if (dataEnd.dataSectionCrc !== 0 && crc32(bytes.subarray(0, dataEndAt)) !== dataEnd.dataSectionCrc) fail("data section CRC");
  if (footer.summaryCrc !== 0 && crc32(bytes.subarray(summaryStart, footerAt + 1 + 8 + 16)) !== footer.summaryCrc) fail("summary CRC");
  offset = 0;

  // 3. The summary and the chunk index, through the indexed reader.
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (off, size) => bytes.subarray(Number(off), Number(off + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const compressions = [...new Set(indexed.chunkIndexes.map((c) => c.compression))];
  if (wantCompression !== undefined && (compressions.length !== 1 || compressions[0] !== wantCompression))
    fail(`chunks compressed as [${compressions}], expected '${wantCompression}'`);
  if (indexed.chunkIndexes.length !== chunks) fail(`chunk index has ${indexed.chunkIndexes.length} entries, file ${chunks} chunks`);
  if (!indexed.statistics) fail("no Statistics record");
  if (indexed.statistics.messageCount !== BigInt(streamed.length))
    fail(`statistics say ${indexed.statistics.messageCount} messages, the file holds ${streamed.length}`);
  const viaIndex = [];
  for await (const m of indexed.readMessages({ validateCrcs: true })) viaIndex.push(m);
  if (viaIndex.length !== streamed.length) fail(`indexed read gives ${viaIndex.length} messages, stream read ${streamed.length}`);
  const perChannel = new Map();
  for (const m of viaIndex) perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0n) + 1n);
  for (const [ch, n] of indexed.statistics.channelMessageCounts)
    if ((perChannel.get(ch) ?? 0n) !== n) fail(`channel ${ch}: statistics ${n}, indexed read ${perChannel.get(ch) ?? 0n}`);

  // 4. Decode every message with the file's own schema and compare with the CSV export.
  const readers = new Map();
  for (const [id, ch] of indexed.channelsById) {
    const schema = indexed.schemasById.get(ch.schemaId);
    if (!schema || schema.encoding !== "omgidl" || ch.messageEncoding !== "cdr") fail(`channel ${ch.topic}: not omgidl/cdr`);
    const text = new TextDecoder().decode(schema.data);
    const defs = parseIDL(text);
    const charFields = new Set([...text.matchAll(/\bchar\s+(\w+)\s*\[/g)].map((x) => x[1]));
    readers.set(id, { topic: ch.topic, reader: new MessageReader(schema.name, defs), rows: null, next: 1, charFields });
  }
  let compared = 0;
  for (const m of streamed) {
    const r = readers.get(m.channelId);
    if (!r) fail(`message on unknown channel ${m.channelId}`);
    if (r.rows === null) {
      const csv = path.join(csvDir, r.topic.replace(/\//g, "_") + ".csv");
      if (!fs.existsSync(csv)) fail(`${csv} missing`);
      r.rows = parseCsv(fs.readFileSync(csv, "utf8"));
    }
    const decoded = r.reader.readMessage(m.data);
    const fields = [["log_time_ns", m.logTime], ["publish_time_ns", m.publishTime]];
    flatten(decoded, "", fields, r.charFields);
    const header = r.rows[0];
    const row = r.rows[r.next++];
    if (!row) fail(`${r.topic}: CSV has fewer rows than the file has messages`);
    if (header.length !== fields.length) fail(`${r.topic}: CSV has ${header.length} columns, the schema gives ${fields.length}`);
    fields.forEach(([name, value], i) => {
      if (header[i] !== name) fail(`${r.topic}: column ${i} is '${header[i]}', the schema says '${name}'`);
      if (!same(value, row[i])) fail(`${r.topic} row ${r.next - 1} ${name}: CSV '${row[i]}', decoded '${value}'`);
    });
    ++compared;
  }
  for (const r of readers.values())
    if (r.rows && r.next !== r.rows.length) fail(`${r.topic}: CSV has ${r.rows.length - 1} rows, the file ${r.next - 1} messages`);
  console.log(`mcap_external_check: ok: ${compared} messages in ${chunks} chunks (${compressions}) on ${readers.size} channels, ` +
              `CRCs, chunk index and statistics agree, every message decodes and equals the CSV export`);
}

main().catch((e) => fail(e.stack || String(e)));
