// mission.mcap export time and size against bundle.zip on the hospital section (issue 19
// §2 target: <= 1 s): a 5-robot mission through `cartomatic mission --operator`, started
// through the API, aborted after ARG simulated seconds (default 180), then three timed
// downloads of each. No CTest smoke yet (a hospital mission takes minutes; see
// docs/benchmarks.md).
//   CARTOMATIC_BIN=build/bin [BENCH_DOMAIN=79] [BENCH_OUT=out/mcap_export_bench] \
//     node tests/bench/mcap_export_bench.mjs [SECONDS]
import fs from 'node:fs';
import { api, connectFoxglove, startMission, until } from '../e2e/foxglove_client.mjs';
const m = await startMission({ bin: process.env.CARTOMATIC_BIN ?? 'build/bin', domain: Number(process.env.BENCH_DOMAIN ?? 79), robots: 5, out: process.env.BENCH_OUT ?? "out/mcap_export_bench",
  world: ['--map', process.env.HOSPITAL_MAP ?? '../shared/data/maps/hospital_section.yaml'] });
try {
  const started = await api(m.url, m.token, 'POST', '/api/v1/missions', { robots: 5 });
  let t = 0;
  const fox = await connectFoxglove(`${m.url.replace(/^http/, 'ws')}/foxglove?token=${m.token}`, { want: (x) => x === '/fleet', onMessage: (_x, v) => { t = v.t; } });
  await until('mission time', () => t >= Number(process.argv[2] ?? 180), 900000);
  fox.client.close();
  await api(m.url, m.token, 'POST', `/api/v1/missions/${started.id}/abort`, {});
  await new Promise((r) => setTimeout(r, 5000));
  for (let i = 0; i < 3; ++i) {
    const t0 = performance.now();
    const mcap = await api(m.url, m.token, 'GET', `/api/v1/missions/${started.id}/mission.mcap`);
    const ms = performance.now() - t0;
    const t1 = performance.now();
    const bundle = await api(m.url, m.token, 'GET', `/api/v1/missions/${started.id}/bundle.zip`);
    console.log(`hospital t=${t.toFixed(0)} s: mission.mcap ${mcap.length} B in ${ms.toFixed(0)} ms; bundle.zip ${bundle.length} B in ${(performance.now() - t1).toFixed(0)} ms`);
    fs.writeFileSync(process.env.MCAP_OUT ?? 'hospital.mcap', mcap);
  }
} finally { await m.stop(); }
