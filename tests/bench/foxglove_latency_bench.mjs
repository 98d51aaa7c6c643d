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
//        [--samples 200] [--workers 5] [--domain 79] [--check] [--p99-ms 30]
//        [--cpu-us-per-message 1500]
//
// --workers 0 runs every client on the main thread (the bench before
// 2026-12-21). --check: exit 1 unless every client kept its connection and
// got its samples, each client's fleet states arrived in the order the
// station built them (wall_ns increasing), a tile update is under 6.5 kB,
// the station's CPU per delivered /fleet message is at most
// --cpu-us-per-message, and p99 <= --p99-ms (0: no latency bound). Exit 77:
// the npm packages are not installed.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { Worker, isMainThread, parentPort, workerData } from 'node:worker_threads';
import { api, connectFoxglove, loadClientLibraries, percentile, root, sleep, startMission, until } from '../e2e/foxglove_client.mjs';

const WARMUP = 20;  // First messages per client not counted.

// N clients on /fleet: per client its latencies (after WARMUP, SAMPLES of
// them), its message count, and whether wall_ns ever went backwards.
async function runClients({ wsUrl, count, samples }, onAllConnected) {
  const clients = [];
  const latencies = [];
  const seen = new Array(count).fill(0);
  const lastWall = new Array(count).fill(0);
  const stats = { closed: 0, outOfOrder: 0 };
  for (let i = 0; i < count; ++i) {
    const c = await connectFoxglove(wsUrl, {
      want: (topic) => topic === '/fleet',
      onMessage: (_topic, value, _event, receivedMs) => {
        if (value.wall_ns <= lastWall[i]) ++stats.outOfOrder;
        lastWall[i] = value.wall_ns;
        if (++seen[i] <= WARMUP || seen[i] > WARMUP + samples) return;
        latencies.push(receivedMs - value.wall_ns / 1e6);
      },
    });
    c.ws.on('close', () => { ++stats.closed; });
    clients.push(c);
  }
  const total = () => seen.reduce((a, b) => a + b, 0);
  onAllConnected(total());
  await until(`${samples} /fleet messages at each of ${count} clients`,
    () => seen.every((n) => n >= WARMUP + samples) || stats.closed > 0, 300000);
  const result = { latencies, messages: total(), closed: stats.closed, outOfOrder: stats.outOfOrder,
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
const WORKERS = Math.min(CLIENTS, Number(args.workers ?? 5));
const check = Boolean(args.check);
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
const mission = await startMission({ bin, domain: args.domain ?? '79', robots: 3,
  out: path.join(os.tmpdir(), `foxglove_bench_${process.pid}`), world: ['--generate-building', '5', '--seed', '3'] });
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
  // The station's CPU rate with the tile client only: what the mission costs
  // it without the /fleet clients (3 s of wall clock; an estimate).
  const base0 = cpuMs(station);
  const baseWall0 = performance.now();
  await sleep(3000);
  const baseRate = (cpuMs(station) - base0) / (performance.now() - baseWall0);  // ms per ms.
  // Each group of clients: a worker thread, or (--workers 0) the main thread.
  const groups = [];
  const per = WORKERS > 0 ? Math.ceil(CLIENTS / WORKERS) : CLIENTS;
  for (let first = 0; first < CLIENTS; first += per) {
    const data = { wsUrl, count: Math.min(per, CLIENTS - first), samples: SAMPLES };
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
  const latencies = results.flatMap((r) => r.latencies).sort((a, b) => a - b);
  const sum = (key) => results.reduce((a, r) => a + r[key], 0);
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
process.exit(!check || ok ? 0 : 1);
