// Reads an MCAP file back with the npm package @mcap/core (issue 19 §2):
// once through the summary (McapIndexedReader: the chunk indexes, statistics
// and message indexes a seeking reader such as Foxglove uses) and once
// record by record (McapStreamReader, which checks the chunks' CRCs), and
// reports per channel: schema, message count and time range. Zstd chunks are
// decompressed with the npm package fzstd. Every message must parse as JSON.
//
//   node tests/e2e/mcap_readback.mjs FILE [--expect-topics /robot0/pose,...]
//
// Exit 0 = the file reads back consistently, 1 = not, 77 = packages missing.
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '..', '..', 'web', 'package.json'));

export function loadMcapLibraries() {
  const { McapIndexedReader, McapStreamReader } = require('@mcap/core');
  const { decompress } = require('fzstd');
  return { McapIndexedReader, McapStreamReader, decompress };
}

// { channels: Map(topic -> {schema, count, start, end}), messages, problems: [] }
export async function readMcap(bytes) {
  const { McapIndexedReader, McapStreamReader, decompress } = loadMcapLibraries();
  const decompressHandlers = { zstd: (buffer, size) => decompress(buffer, new Uint8Array(Number(size))) };
  const problems = [];
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const channels = new Map();
  for (const channel of reader.channelsById.values()) {
    channels.set(channel.topic, { id: channel.id, schema: reader.schemasById.get(channel.schemaId)?.name, count: 0, start: null, end: null });
  }
  const decoder = new TextDecoder();
  let messages = 0;
  let last = 0n;
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const topic = reader.channelsById.get(m.channelId).topic;
    const c = channels.get(topic);
    ++c.count;
    ++messages;
    if (c.start === null || m.logTime < c.start) c.start = m.logTime;
    if (c.end === null || m.logTime > c.end) c.end = m.logTime;
    if (m.logTime < last) problems.push(`message on ${topic} out of log-time order`);
    last = m.logTime;
    try {
      JSON.parse(decoder.decode(m.data));
    } catch (e) {
      problems.push(`${topic}: message ${c.count} is not JSON (${e.message})`);
    }
  }
  const stats = reader.statistics;
  if (!stats) problems.push('no Statistics record in the summary');
  else {
    if (stats.messageCount !== BigInt(messages)) problems.push(`statistics count ${stats.messageCount} != ${messages} read`);
    for (const [topic, c] of channels) {
      const n = stats.channelMessageCounts.get(c.id) ?? 0n;
      if (n !== BigInt(c.count)) problems.push(`${topic}: statistics say ${n}, read ${c.count}`);
    }
  }
  if (reader.chunkIndexes.length === 0) problems.push('no chunk index');
  // A seek: one topic in the second half of the time range, through the indexes only.
  if (stats && messages > 0) {
    const mid = (stats.messageStartTime + stats.messageEndTime) / 2n;
    let n = 0;
    for await (const m of reader.readMessages({ startTime: mid })) {
      if (m.logTime < mid) problems.push('readMessages({startTime}) returned an earlier message');
      ++n;
    }
    if (n === 0) problems.push('nothing after the middle of the time range');
  }
  // Record by record, CRCs checked.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let streamed = 0;
  for (let record; (record = stream.nextRecord());) if (record.type === 'Message') ++streamed;
  if (!stream.done()) problems.push('the stream reader did not reach the end magic');
  if (streamed !== messages) problems.push(`stream reader saw ${streamed} messages, indexed reader ${messages}`);
  return { channels, messages, chunks: reader.chunkIndexes.length, compression: reader.chunkIndexes[0]?.compression ?? '', problems };
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const file = process.argv[2];
  const expectArg = process.argv.indexOf('--expect-topics');
  const expected = expectArg > 0 ? process.argv[expectArg + 1].split(',') : [];
  try {
    loadMcapLibraries();
  } catch (e) {
    console.log(`SKIP: @mcap/core or fzstd not installed in web/node_modules: ${e.message}`);
    process.exit(77);
  }
  const result = await readMcap(new Uint8Array(fs.readFileSync(file)));
  for (const [topic, c] of result.channels) {
    console.log(`${topic}\t${c.schema}\t${c.count}\t${Number(c.start ?? 0n) / 1e9}..${Number(c.end ?? 0n) / 1e9} s`);
  }
  for (const t of expected) if (!(result.channels.get(t)?.count > 0)) result.problems.push(`no messages on ${t}`);
  console.log(`${result.messages} messages, ${result.chunks} chunks (${result.compression || 'uncompressed'})`);
  for (const p of result.problems) console.log(`FAIL ${p}`);
  process.exit(result.problems.length ? 1 : 0);
}
