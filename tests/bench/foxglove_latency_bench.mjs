// Fleet-state latency through the ground station's Foxglove endpoint (issue
// 19 targets): `cartomatic mission --operator` (gcs-server, simulator, robots
// on DDS), the mission started through the REST API, then N clients of the
// npm package @foxglove/ws-protocol subscribed to /fleet. A sample is one
// /fleet message at one client: its latency is the client's wall clock on
// decoding minus the station's wall clock when it built that fleet state
// (`wall_ns`; one machine, one clock). One more client subscribes to the map
// tiles and reports bytes per map update (one foxglove.Grid tile per message).
//
//   node tests/bench/foxglove_latency_bench.mjs --bin BUILD/bin [--clients 50]
//        [--samples 200] [--domain 79] [--check]
//
// --check: exit 1 unless p99 <= --p99-ms (default 30), every client kept its connection and
// a tile update is under 6.5 kB. Exit 77: the npm packages are not installed.
import os from 'node:os';
import path from 'node:path';
import { api, connectFoxglove, loadClientLibraries, percentile, root, sleep, startMission, until } from '../e2e/foxglove_client.mjs';

const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]?.startsWith('--') ? '1' : all[i + 1] ?? '1']] : pairs), []));
const bin = args.bin ?? path.join(root, 'build', 'bin');
const CLIENTS = Number(args.clients ?? 50);
const SAMPLES = Number(args.samples ?? 200);  // /fleet messages per client measured.
const WARMUP = 20;                            // First messages per client not counted.
const check = Boolean(args.check);
// The target is 30 ms; the CTest smoke passes a looser bound (a
// regression guard that holds on a loaded shared machine, docs/benchmarks.md).
const P99_MS = Number(args['p99-ms'] ?? 30);
try {
  loadClientLibraries();
} catch (e) {
  console.log(`SKIP: @foxglove/ws-protocol or ws missing in web/node_modules: ${e.message}`);
  process.exit(77);
}
const mission = await startMission({ bin, domain: args.domain ?? '79', robots: 3,
  out: path.join(os.tmpdir(), `foxglove_bench_${process.pid}`), world: ['--generate-building', '5', '--seed', '3'] });
let ok = false;
const clients = [];
try {
  const wsUrl = `${mission.url.replace(/^http/, 'ws')}/foxglove?token=${mission.token}`;
  await api(mission.url, mission.token, 'POST', '/api/v1/missions', { robots: 3 });
  const latencies = [];
  const seen = new Array(CLIENTS).fill(0);
  let closed = 0;
  for (let i = 0; i < CLIENTS; ++i) {
    const c = await connectFoxglove(wsUrl, {
      want: (topic) => topic === '/fleet',
      onMessage: (_topic, value) => {
        if (++seen[i] <= WARMUP || seen[i] > WARMUP + SAMPLES) return;
        latencies.push(performance.timeOrigin + performance.now() - value.wall_ns / 1e6);
      },
    });
    c.ws.on('close', () => { ++closed; });
    clients.push(c);
  }
  const tileBytes = [];
  const tiles = await connectFoxglove(wsUrl, {
    want: (topic) => topic.startsWith('/map/tile/'),
    onMessage: (_topic, _value, event) => tileBytes.push(event.data.byteLength),
  });
  clients.push(tiles);
  await until(`${SAMPLES} /fleet messages at each of ${CLIENTS} clients`,
    () => seen.every((n) => n >= WARMUP + SAMPLES) || closed > 0, 300000);
  latencies.sort((a, b) => a - b);
  const p50 = percentile(latencies, 50);
  const p99 = percentile(latencies, 99);
  const meanTile = tileBytes.reduce((a, b) => a + b, 0) / Math.max(1, tileBytes.length);
  console.log(`foxglove_latency_bench: ${CLIENTS} clients, ${latencies.length} samples: p50 ${p50.toFixed(2)} ms, ` +
    `p99 ${p99.toFixed(2)} ms, max ${latencies.at(-1).toFixed(2)} ms; ${closed} disconnected`);
  console.log(`foxglove_latency_bench: map updates: ${tileBytes.length} tile messages, mean ${meanTile.toFixed(0)} bytes ` +
    `(binary frame of one foxglove.Grid tile, 64x64 cells)`);
  ok = p99 <= P99_MS && closed === 0 && tileBytes.length > 0 && meanTile < 6500;
  if (check) console.log(ok ? `CHECK PASS: p99 <= ${P99_MS} ms, no client dropped, tile updates < 6.5 kB` : 'CHECK FAIL');
} catch (e) {
  console.log(`foxglove_latency_bench: error: ${e.stack ?? e}`);
  ok = false;
} finally {
  for (const c of clients) c.client.close();
  await sleep(200);
  await mission.stop();
}
process.exit(!check || ok ? 0 : 1);
