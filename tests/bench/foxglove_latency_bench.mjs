// Fleet-state latency through the ground station's Foxglove endpoint (issue
// 19 targets): `cartomatic mission --operator` (gcs-server, simulator, robots
// on DDS), the mission started through the REST API, then N clients of the
// npm package @foxglove/ws-protocol subscribed to /fleet, spread over
// --workers worker threads (each its own event loop, so that one thread
// decoding every client's frames is not what is measured). A sample is one
// /fleet message at one client: its latency is the worker's wall clock when
// the frame reached the client's handler (before its JSON is decoded) minus
// the station's wall clock when it built that fleet state (`wall_ns`; one
// machine, one clock). One more client subscribes to the map tiles and
// reports bytes per map update (one foxglove.Grid tile per message).
//
// The station's CPU (utime + stime of the gcs-server process, /proc/PID/stat)
// is read when every client is connected and when every client has its
// samples: the bench prints it per /fleet message delivered, a figure that
// does not depend on how loaded the machine is (the wall-clock latency does).
//
//   node tests/bench/foxglove_latency_bench.mjs --bin BUILD/bin [--clients 50]
//        [--samples 200] [--workers 2] [--decode every|K] [--domain 79] [--check] [--p99-ms 30]
//        [--cpu-us-per-message 1500]
//
// fox6: the bench also splits each sample's latency at the first client that
// got the same fleet state ("built -> first client": the station, the wire,
// one client's wake-up; "first client -> this client": the fan-out and the
// clients' queueing), prints the channels' rates and sizes (a census client
// for 3 s), the /fleet frame size, the clients' JSON decode time and the
// header's log time against wall_ns. --decode K (default every): each client
// JSON-decodes every K-th /fleet message only (checking that its header log
// time is its wall_ns) and times the others from the 13-byte message header
// that @foxglove/ws-protocol parses, as the dashboard's bench finds its
// fields without a JSON parse; the figure is then "fleet state built (the
// station clock in the header) -> the npm client's message event".
//
// --workers 0 runs every client on the main thread (the bench before
// 2026-12-21). --check: exit 1 unless every client kept its connection and
// got its samples, each client's fleet states arrived in the order the
// station built them (header log time increasing), a tile update is under 6.5 kB,
// the station's CPU per delivered /fleet message is at most
// --cpu-us-per-message, and p99 <= --p99-ms (0: no latency bound). Exit 77:
// the npm packages are not installed.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { Worker, isMainThread, parentPort, workerData } from 'node:worker_threads';
import { api, connectFoxglove, loadClientLibraries, percentile, root, sleep, startMission, until } from '../e2e/foxglove_client.mjs';

const WARMUP = 20;  // First messages per client not counted.

// N clients on /fleet: per client its samples (after WARMUP, SAMPLES of
// them), its message count, and whether the log time ever went backwards. A
// sample is [wallMs, receivedMs, decodeUs, logMinusWallUs, bytes]: wallMs the
// station's time of the fleet state (wall_ns when the message was decoded,
// else the message header's log time), decodeUs the client's JSON decode
// (0 when not decoded), logMinusWallUs the header's log time minus wall_ns
// (NaN when not decoded). --decode every: each client JSON-decodes every
// message; --decode K: every K-th one (and checks that its log time is its
// wall_ns), the others give their time from the 13-byte header alone.
async function runClients({ wsUrl, count, samples, decodeEvery }, onAllConnected) {
  const clients = [];
  const records = [];
  const seen = new Array(count).fill(0);
  const lastLog = new Array(count).fill(0n);
  const stats = { closed: 0, outOfOrder: 0, badContent: 0, decoded: 0 };
  for (let i = 0; i < count; ++i) {
    const c = await connectFoxglove(wsUrl, {
      want: (topic) => topic === '/fleet',
      decode: () => decodeEvery <= 1 || (seen[i] + 1) % decodeEvery === 0,
      onMessage: (_topic, value, event, receivedMs) => {
        const decodeUs = value ? 1000 * (performance.timeOrigin + performance.now() - receivedMs) : 0;
        const logNs = event.timestamp;
        if (logNs <= lastLog[i]) ++stats.outOfOrder;
        lastLog[i] = logNs;
        let wallMs = Number(logNs) / 1e6;
        let logMinusWallUs = NaN;
        if (value) {
          ++stats.decoded;
          if (!Array.isArray(value.robots) || value.robots.length === 0) ++stats.badContent;
          // Timed from the header, the header's log time must be the state's
          // wall_ns (a double: exact to 256 ns at today's epoch).
          if (decodeEvery > 1 && Math.abs(Number(logNs) - value.wall_ns) > 1000) ++stats.badContent;
          logMinusWallUs = (Number(logNs) - value.wall_ns) / 1000;
          wallMs = value.wall_ns / 1e6;
        }
        if (++seen[i] <= WARMUP || seen[i] > WARMUP + samples) return;
        records.push([wallMs, receivedMs, decodeUs, logMinusWallUs, event.data.byteLength]);
      },
    });
    c.ws.on('close', () => { ++stats.closed; });
    clients.push(c);
  }
  const total = () => seen.reduce((a, b) => a + b, 0);
  onAllConnected(total());
  await until(`${samples} /fleet messages at each of ${count} clients`,
    () => seen.every((n) => n >= WARMUP + samples) || stats.closed > 0, 300000);
  const result = { records, messages: total(), closed: stats.closed, outOfOrder: stats.outOfOrder,
    badContent: stats.badContent, decoded: stats.decoded,
    short: seen.filter((n) => n < WARMUP + samples).length };
  for (const c of clients) c.client.close();
  return result;
}

if (!isMainThread) {
  const result = await runClients(workerData, (messages) => parentPort.postMessage({ type: 'connected', messages }));
  parentPort.postMessage({ type: 'done', ...result });
  await sleep(200);
  process.exit(0);
}

const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]?.startsWith('--') ? '1' : all[i + 1] ?? '1']] : pairs), []));
const bin = args.bin ?? path.join(root, 'build', 'bin');
const CLIENTS = Number(args.clients ?? 50);
const SAMPLES = Number(args.samples ?? 200);  // /fleet messages per client measured.
// fox6: 2 by default (the machine's cores): each worker thread costs CPU of
// its own (clients' CPU per message 116-173 us on 2 workers, 223-358 us on
// 5, 264 us on 10; docs/benchmarks.md "fox6").
const WORKERS = Math.min(CLIENTS, Number(args.workers ?? 2));
const check = Boolean(args.check);
// Which /fleet messages the clients JSON-decode: 'every' (the bench before
// fox6), or every K-th (the rest are timed from the message header).
const DECODE_EVERY = args.decode === undefined || args.decode === 'every' ? 1 : Number(args.decode);
if (!Number.isInteger(DECODE_EVERY) || DECODE_EVERY < 1) {
  console.log(`foxglove_latency_bench: --decode wants 'every' or a positive integer, got '${args.decode}'`);
  process.exit(2);
}
// The issue's target is 30 ms; the CTest smoke passes 0 (no latency bound:
// a loaded CI machine's wall clock says nothing about the station) and
// checks the station's CPU per message instead.
const P99_MS = Number(args['p99-ms'] ?? 30);
const CPU_US_PER_MESSAGE = Number(args['cpu-us-per-message'] ?? 1500);

// utime + stime of a process in ms (/proc/PID/stat fields 14 and 15).
const ticksPerMs = 100 / 1000;  // USER_HZ is 100 on Linux.
function cpuMs(pid) {
  const stat = fs.readFileSync(`/proc/${pid}/stat`, 'utf8');
  const fields = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
  return (Number(fields[11]) + Number(fields[12])) / ticksPerMs;
}
// The gcs-server process that `cartomatic mission` (pid) started.
function stationPid(missionPid) {
  for (const entry of fs.readdirSync('/proc')) {
    if (!/^\d+$/.test(entry)) continue;
    try {
      const stat = fs.readFileSync(`/proc/${entry}/stat`, 'utf8');
      const comm = stat.slice(stat.indexOf('(') + 1, stat.lastIndexOf(')'));
      const ppid = Number(stat.slice(stat.lastIndexOf(')') + 2).split(' ')[1]);
      if (ppid === missionPid && comm === 'gcs-server') return Number(entry);
    } catch { /* The process ended meanwhile. */ }
  }
  throw new Error(`no gcs-server child of cartomatic mission (pid ${missionPid})`);
}

try {
  loadClientLibraries();
} catch (e) {
  console.log(`SKIP: @foxglove/ws-protocol or ws missing in web/node_modules: ${e.message}`);
  process.exit(77);
}
// The mission's folder: removed after a good run, kept (and named) after a failed one.
const outDir = path.join(os.tmpdir(), `foxglove_bench_${process.pid}`);
const mission = await startMission({ bin, domain: args.domain ?? '79', robots: 3,
  out: outDir, world: ['--generate-building', '5', '--seed', '3'] });
let ok = false;
const workers = [];
let tiles;
try {
  const wsUrl = `${mission.url.replace(/^http/, 'ws')}/foxglove?token=${mission.token}`;
  await api(mission.url, mission.token, 'POST', '/api/v1/missions', { robots: 3 });
  const station = stationPid(mission.pid);
  const tileBytes = [];
  tiles = await connectFoxglove(wsUrl, {
    want: (topic) => topic.startsWith('/map/tile/'),
    onMessage: (_topic, _value, event) => tileBytes.push(event.data.byteLength),
  });
  // The station's CPU rate with the tile client and one census client (every
  // channel but the scene's, counted by kind: messages a second and bytes a
  // message): what the mission costs it without the /fleet clients (3 s of
  // wall clock; an estimate), and what a client subscribed to all of it gets.
  const census = new Map();
  const kindOf = (topic) => topic.replace(/^\/robot\d+\//, '/robotN/').replace(/^\/map\/tile\/.*/, '/map/tile/*');
  const censusClient = await connectFoxglove(wsUrl, {
    want: (topic) => !topic.startsWith('/scene/') && topic !== '/map3d',
    decode: () => false,
    onMessage: (topic, _value, event) => {
      const k = kindOf(topic);
      const e = census.get(k) ?? { messages: 0, bytes: 0 };
      e.messages += 1;
      e.bytes += event.data.byteLength;
      census.set(k, e);
    },
  });
  await sleep(500);  // Its subscriptions' snapshots are not counted.
  census.clear();
  const base0 = cpuMs(station);
  const baseWall0 = performance.now();
  await sleep(3000);
  const baseWallMs = performance.now() - baseWall0;
  const baseRate = (cpuMs(station) - base0) / baseWallMs;  // ms per ms.
  censusClient.client.close();
  for (const [k, e] of [...census.entries()].sort()) {
    console.log(`foxglove_latency_bench: channel ${k}: ${((1000 * e.messages) / baseWallMs).toFixed(1)} messages/s, ` +
      `mean ${(e.bytes / e.messages).toFixed(0)} B (one client, every robot)`);
  }
  // Each group of clients: a worker thread, or (--workers 0) the main thread.
  const groups = [];
  const per = WORKERS > 0 ? Math.ceil(CLIENTS / WORKERS) : CLIENTS;
  for (let first = 0; first < CLIENTS; first += per) {
    const data = { wsUrl, count: Math.min(per, CLIENTS - first), samples: SAMPLES, decodeEvery: DECODE_EVERY };
    if (WORKERS === 0) {
      let resolveConnected;
      const connected = new Promise((r) => { resolveConnected = r; });
      const done = runClients(data, resolveConnected);
      groups.push({ connected, done });
      continue;
    }
    const worker = new Worker(new URL(import.meta.url), { workerData: data });
    workers.push(worker);
    groups.push({
      connected: new Promise((resolve, reject) => {
        worker.on('message', (m) => { if (m.type === 'connected') resolve(m.messages); });
        worker.on('error', reject);
      }),
      done: new Promise((resolve, reject) => {
        worker.on('message', (m) => { if (m.type === 'done') resolve(m); });
        worker.on('error', reject);
        worker.on('exit', (code) => { if (code !== 0) reject(new Error(`worker exited ${code}`)); });
      }),
    });
  }
  const atConnect = (await Promise.all(groups.map((g) => g.connected))).reduce((a, b) => a + b, 0);
  const cpu0 = cpuMs(station);
  const clientCpu0 = process.cpuUsage();  // Every thread of this process.
  const wall0 = performance.now();
  const results = await Promise.all(groups.map((g) => g.done));
  const stationCpuMs = cpuMs(station) - cpu0;
  const clientCpu = process.cpuUsage(clientCpu0);
  const clientCpuMs = (clientCpu.user + clientCpu.system) / 1000;
  const wallMs = performance.now() - wall0;
  const sum = (key) => results.reduce((a, r) => a + r[key], 0);
  const records = results.flatMap((r) => r.records);
  const latencies = records.map(([wall, recv]) => recv - wall).sort((a, b) => a - b);
  // Per fleet state (its wall time), the first client's receipt: latency =
  // (first client - built) + (this client - first client), the station and
  // the wire against the fan-out and the clients' own queueing.
  const firstOf = new Map();
  for (const [wall, recv] of records) firstOf.set(wall, Math.min(recv, firstOf.get(wall) ?? Infinity));
  const firsts = [...firstOf.entries()].map(([wall, recv]) => recv - wall).sort((a, b) => a - b);
  const spreads = records.map(([wall, recv]) => recv - firstOf.get(wall)).sort((a, b) => a - b);
  const decodes = records.filter((r) => r[2] > 0).map((r) => r[2]).sort((a, b) => a - b);
  const logLags = records.filter((r) => !Number.isNaN(r[3])).map((r) => r[3]).sort((a, b) => a - b);
  const meanBytes = records.reduce((a, r) => a + r[4], 0) / Math.max(1, records.length);
  const badContent = sum('badContent');
  const decoded = sum('decoded');
  const delivered = sum('messages') - atConnect;
  const closed = sum('closed');
  const outOfOrder = sum('outOfOrder');
  const short = sum('short');
  const cpuPerMessageUs = (1000 * stationCpuMs) / Math.max(1, delivered);
  const fanoutUs = (1000 * (stationCpuMs - baseRate * wallMs)) / Math.max(1, delivered);
  const p50 = percentile(latencies, 50);
  const p99 = percentile(latencies, 99);
  const meanTile = tileBytes.reduce((a, b) => a + b, 0) / Math.max(1, tileBytes.length);
  console.log(`foxglove_latency_bench: ${CLIENTS} clients on ${WORKERS || 'the main'} thread(s), ${latencies.length} samples: ` +
    `p50 ${p50.toFixed(2)} ms, p99 ${p99.toFixed(2)} ms, max ${latencies.at(-1)?.toFixed(2)} ms; ${closed} disconnected, ` +
    `${short} short of samples, ${outOfOrder} out of order`);
  const f = (sorted) => `p50 ${percentile(sorted, 50).toFixed(2)} / p99 ${percentile(sorted, 99).toFixed(2)} / max ${sorted.at(-1)?.toFixed(2)}`;
  console.log(`foxglove_latency_bench: where it goes (ms): fleet state built -> first client ${f(firsts)} ` +
    `(${firsts.length} fleet states); first client -> this client ${f(spreads)}`);
  console.log(`foxglove_latency_bench: /fleet frame mean ${meanBytes.toFixed(0)} B; ${decoded} messages JSON-decoded ` +
    `(--decode ${DECODE_EVERY === 1 ? 'every' : DECODE_EVERY}), decode us ${decodes.length ? f(decodes) : 'none'}; ` +
    `header log time - wall_ns (us) ${logLags.length ? f(logLags) : 'none'}; ${badContent} decoded without robots or (--decode K) with a log time not their wall_ns`);
  console.log(`foxglove_latency_bench: station CPU ${stationCpuMs.toFixed(0)} ms over ${(wallMs / 1000).toFixed(1)} s wall ` +
    `(${((100 * stationCpuMs) / wallMs).toFixed(0)} % of a core), ${delivered} /fleet messages delivered: ` +
    `${cpuPerMessageUs.toFixed(0)} us of station CPU per message (everything the station did, divided), ` +
    `~${fanoutUs.toFixed(0)} us above its rate without the /fleet clients (${(100 * baseRate).toFixed(0)} % of a core); ` +
    `load average ${os.loadavg()[0].toFixed(1)}`);
  console.log(`foxglove_latency_bench: the clients' CPU (this process, every thread) ${clientCpuMs.toFixed(0)} ms: ` +
    `${((1000 * clientCpuMs) / Math.max(1, delivered)).toFixed(0)} us per /fleet message received`);
  console.log(`foxglove_latency_bench: map updates: ${tileBytes.length} tile messages, mean ${meanTile.toFixed(0)} bytes ` +
    `(binary frame of one foxglove.Grid tile, 64x64 cells)`);
  const problems = [];
  if (closed > 0 || short > 0) problems.push(`${closed} clients disconnected, ${short} short of samples`);
  if (outOfOrder > 0) problems.push(`${outOfOrder} fleet states out of order`);
  if (badContent > 0 || decoded === 0) problems.push(`${decoded} fleet states decoded, ${badContent} without robots or with a log time not their wall_ns`);
  if (tileBytes.length === 0 || meanTile >= 6500) problems.push(`tile updates: ${tileBytes.length}, mean ${meanTile.toFixed(0)} B (want > 0, < 6500)`);
  if (cpuPerMessageUs > CPU_US_PER_MESSAGE) problems.push(`station CPU ${cpuPerMessageUs.toFixed(0)} us per message > ${CPU_US_PER_MESSAGE}`);
  if (P99_MS > 0 && !(p99 <= P99_MS)) problems.push(`p99 ${p99.toFixed(2)} ms > ${P99_MS} ms`);
  ok = problems.length === 0;
  if (check) {
    console.log(ok ? `CHECK PASS: every client got ${SAMPLES} samples in order without being dropped, tile updates < 6.5 kB, ` +
      `station CPU <= ${CPU_US_PER_MESSAGE} us per message${P99_MS > 0 ? `, p99 <= ${P99_MS} ms` : ''}`
      : `CHECK FAIL: ${problems.join('; ')}`);
  }
} catch (e) {
  console.log(`foxglove_latency_bench: error: ${e.stack ?? e}`);
  ok = false;
} finally {
  tiles?.client.close();
  for (const w of workers) await w.terminate();
  await sleep(200);
  await mission.stop();
}
if (ok) fs.rmSync(outDir, { recursive: true, force: true });
else console.log(`foxglove_latency_bench: the mission's files are kept in ${outDir}`);
process.exit(!check || ok ? 0 : 1);
