// What the Foxglove e2e test and benchmark share: the mission with its ground
// station (`cartomatic mission --operator`, started by the test through the
// REST API), and a Foxglove WebSocket client from the npm package
// @foxglove/ws-protocol (the library Foxglove's own viewer is built on) over
// the `ws` package, decoding each JSON message.
import { createRequire } from 'node:module';
import path from 'node:path';
import { root, sleep, spawnMission, until } from './e2e_util.mjs';

export { root, sleep, until };
const require = createRequire(path.join(root, 'web', 'package.json'));

export function loadClientLibraries() {
  const { FoxgloveClient } = require('@foxglove/ws-protocol');
  const WebSocket = require('ws');
  return { FoxgloveClient, WebSocket };
}

// Starts `cartomatic mission --operator` (plus `extra` flags) and resolves its
// dashboard URL and token once printed; `stop()` ends it (SIGINT, then SIGKILL after 60 s).
export async function startMission({ bin, domain, robots, out, world, extra = [] }) {
  const mission = spawnMission(bin, [
    ...world, ...extra, '--robots', String(robots), '--time-limit', '1800',
    '--operator', '--gcs-port', '0', '--domain', String(domain), '--out', out,
  ]);
  try {
    const { url, token } = await mission.dashboard();
    return { url: url.replace(/\/+$/, ''), token, stop: mission.stop, log: mission.log, pid: mission.pid };
  } catch (e) {
    await mission.stop();
    throw e;
  }
}

export async function api(base, token, method, route, body) {
  const response = await fetch(base + route, {
    method,
    headers: { Authorization: `Bearer ${token}`, ...(body !== undefined ? { 'Content-Type': 'application/json' } : {}) },
    body: body !== undefined ? JSON.stringify(body) : undefined,
  });
  const type = response.headers.get('content-type') ?? '';
  const data = type.includes('json') ? await response.json() : Buffer.from(await response.arrayBuffer());
  if (!response.ok) throw new Error(`${method} ${route}: ${response.status} ${JSON.stringify(data)}`);
  return data;
}

// A Foxglove client that subscribes to every advertised channel whose topic
// `want(topic)` accepts and hands each decoded message to `onMessage(topic,
// value, event, receivedMs)` (receivedMs: the wall clock in ms when the frame
// reached the handler, before its JSON was decoded). `decode(topic, event)`
// (default: always) says whether to JSON-decode a message; value is null when
// not (the bench takes most of its samples from the message header's log
// time). Resolves once the server's serverInfo arrived.
export function connectFoxglove(wsUrl, { want = () => true, onMessage, headers, decode = () => true } = {}) {
  const { FoxgloveClient, WebSocket } = loadClientLibraries();
  const ws = new WebSocket(wsUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL], { headers });
  const client = new FoxgloveClient({ ws });
  const decoder = new TextDecoder();
  const state = { client, ws, channels: new Map(), topicOfSub: new Map(), subOfTopic: new Map(), serverInfo: null, statuses: [] };
  client.on('advertise', (channels) => {
    for (const channel of channels) {
      state.channels.set(channel.id, channel);
      if (!want(channel.topic) || state.subOfTopic.has(channel.topic)) continue;
      const sub = client.subscribe(channel.id);
      state.topicOfSub.set(sub, channel.topic);
      state.subOfTopic.set(channel.topic, sub);
    }
  });
  client.on('status', (s) => state.statuses.push(s));
  client.on('message', (event) => {
    const receivedMs = performance.timeOrigin + performance.now();  // Wall clock, before decoding.
    const topic = state.topicOfSub.get(event.subscriptionId);
    if (topic === undefined || !onMessage) return;
    const bytes = new Uint8Array(event.data.buffer, event.data.byteOffset, event.data.byteLength);
    onMessage(topic, decode(topic, event) ? JSON.parse(decoder.decode(bytes)) : null, event, receivedMs);
  });
  return new Promise((resolve, reject) => {
    client.on('serverInfo', (info) => { state.serverInfo = info; resolve(state); });
    client.on('error', (e) => reject(e instanceof Error ? e : new Error(String(e?.message ?? e))));
    client.on('close', (e) => reject(new Error(`closed before serverInfo: ${e?.code ?? ''}`)));
  });
}

// The HTTP status a refused upgrade answers with (or 101 when accepted).
export function upgradeStatus(wsUrl, { protocols, headers } = {}) {
  const { WebSocket } = loadClientLibraries();
  return new Promise((resolve) => {
    const ws = new WebSocket(wsUrl, protocols, { headers });
    ws.on('unexpected-response', (_req, res) => { resolve(res.statusCode); ws.terminate(); });
    ws.on('open', () => { resolve(101); ws.close(); });
    ws.on('error', () => resolve(-1));
  });
}

export function percentile(sorted, p) {
  if (sorted.length === 0) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
}
