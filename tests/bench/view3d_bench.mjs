// Benchmark of the dashboard's 3D view (web/src/view3d.ts, scene3d.ts) in Debian's headless
// Chromium with SwiftShader WebGL: for N points of a synthetic coloured building (walls and
// floor sampled at random, written as the station's binary PLY), the PLY's parse time, the
// draw time of one frame and the share of the canvas the points cover. The built web/dist is
// served from disk and the ground station's API is answered in the page (playwright routes),
// so no process, port or DDS domain is involved; the real stack's 3D view is checked by
// tests/e2e/dashboard_e2e.mjs --view3d.
//
//   node tests/bench/view3d_bench.mjs [--points 50000,150000,300000] [--frames 5] [--out DIR]
//                                     [--check]
// Screenshots of each size land in --out.
//
// --check (the CTest smoke run): every size loads with exactly N points and covers at least
// MIN_SHARE of the canvas; a wrong picture fails, a slow one only prints.
// Exit 0 = pass, 1 = fail, 77 = skipped (no Chromium, no built dashboard, no playwright-core).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import { WEBGL_FLAGS, dist, launchChromium, loadChromium } from '../e2e/e2e_util.mjs';
import { mapPointsShare as mapShare } from '../e2e/view3d_pixels.mjs';

const argv = process.argv.slice(2);
const flag = (name) => argv.includes(`--${name}`);
const value = (name, fallback) => {
  const i = argv.indexOf(`--${name}`);
  return i >= 0 && i + 1 < argv.length ? argv[i + 1] : fallback;
};
const sizes = value('points', '50000,150000,300000').split(',').map(Number);
const frames = Number(value('frames', '5'));
const check = flag('check');
const out = path.resolve(value('out', path.join(os.tmpdir(), 'view3d_bench')));
const MIN_SHARE = 0.05; // of the canvas' pixels that the map's points change
for (const n of sizes) {
  if (!Number.isInteger(n) || n <= 0) {
    console.error(`--points: "${value('points')}" is not a list of positive integers`);
    process.exit(2);
  }
}

const chromium = loadChromium();

// --- a synthetic building: a 24 m x 16 m floor with 4 rooms, walls 2.5 m high ---
function mulberry32(seed) {
  return () => {
    seed = (seed + 0x6d2b79f5) | 0;
    let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
const WALLS = [
  // [x0, y0, x1, y1, r, g, b]
  [0, 0, 24, 0, 200, 190, 170], [24, 0, 24, 16, 200, 190, 170], [24, 16, 0, 16, 200, 190, 170],
  [0, 16, 0, 0, 200, 190, 170], [12, 0, 12, 7, 90, 140, 200], [12, 9, 12, 16, 90, 140, 200],
  [0, 8, 5, 8, 190, 90, 80], [7, 8, 17, 8, 120, 180, 110], [19, 8, 24, 8, 190, 90, 80],
];
function syntheticPly(n, seed = 7) {
  const rand = mulberry32(seed);
  const lengths = WALLS.map(([x0, y0, x1, y1]) => Math.hypot(x1 - x0, y1 - y0));
  const wallArea = lengths.reduce((a, b) => a + b, 0) * 2.5;
  const floorArea = 24 * 16;
  const header = Buffer.from('ply\nformat binary_little_endian 1.0\ncomment view3d_bench\n' +
    `element vertex ${n}\nproperty float x\nproperty float y\nproperty float z\n` +
    'property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n', 'latin1');
  const body = Buffer.alloc(n * 15);
  for (let i = 0; i < n; ++i) {
    let x, y, z, r, g, b;
    if (rand() * (wallArea + floorArea) < floorArea) {
      x = rand() * 24; y = rand() * 16; z = 0;
      const tile = (Math.floor(x) + Math.floor(y)) % 2 ? 150 : 130;
      r = tile; g = tile; b = tile - 10;
    } else {
      let u = rand() * lengths.reduce((a, c) => a + c, 0);
      let k = 0;
      while (u > lengths[k] && k < WALLS.length - 1) u -= lengths[k++];
      const [x0, y0, x1, y1, wr, wg, wb] = WALLS[k];
      const s = u / lengths[k];
      x = x0 + s * (x1 - x0); y = y0 + s * (y1 - y0); z = rand() * 2.5;
      const shade = 0.75 + 0.25 * (z / 2.5);
      r = Math.round(wr * shade); g = Math.round(wg * shade); b = Math.round(wb * shade);
    }
    const o = i * 15;
    body.writeFloatLE(x, o); body.writeFloatLE(y, o + 4); body.writeFloatLE(z, o + 8);
    body[o + 12] = r; body[o + 13] = g; body[o + 14] = b;
  }
  return Buffer.concat([header, body]);
}

// --- the ground station's API, answered in the page ---
const mission = {
  id: 1, state: 'finished', robots: [1, 2], time_limit_s: 1800, strategy: 'minpos',
  created_wall_ms: Date.now() - 600000, started_t: 0, ended_t: 600, elapsed_s: 600,
  end_reason: 'all_finished', explored_m2: 384, coverage: null,
};
const robot = (id, x, y, theta) => ({
  id, x, y, theta, v: 0, w: 0, battery: 0.8, mode: 'done', alive: true, last_seen_s: 0,
  target: null, path: [], distance: 40, frontiers: 0, localisation: 'ok', localisation_quality: 1,
  detail: '',
});
const api = {
  '/api/v1/session': { authenticated: true },
  '/api/v1/fleet': { t: 600, wall_ms: Date.now(), mission, robots: [robot(1, 3, 4, 0), robot(2, 20, 12, 2)] },
  '/api/v1/missions': { missions: [mission] },
  '/api/v1/missions/1/trajectories.json': { robots: {
    1: [[0, 2, 2, 0], [100, 6, 4, 0], [200, 6, 12, 1.6], [300, 10, 12, 0]],
    2: [[0, 2, 2, 0], [100, 18, 4, 0], [200, 20, 12, 1.6]] } },
  '/api/v1/missions/1/coverage.json': { samples: [] },
  '/api/v1/missions/1/events.json': { events: [] },
};
const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.map': 'application/json' };

// WebGL without a GPU: ANGLE on SwiftShader (docs/operations.md, "The 3D view in tests").
const browser = await launchChromium(chromium, { extraArgs: WEBGL_FLAGS });
fs.mkdirSync(out, { recursive: true });
let failed = false;
const rows = [];
try {
  for (const n of sizes) {
    const ply = syntheticPly(n);
    const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.routeWebSocket(/\/api\/v1\/live/, () => {}); // never answers: the page keeps its REST picture
    await page.route('http://dashboard.test/**', async (route) => {
      const url = new URL(route.request().url());
      if (url.pathname === '/api/v1/missions/1/map3d.ply') {
        return route.fulfill({ status: 200, contentType: 'application/octet-stream', body: ply });
      }
      if (url.pathname in api) return route.fulfill({ json: api[url.pathname] });
      if (url.pathname.startsWith('/api/')) return route.fulfill({ status: 404, json: { error: { code: 'NOT_FOUND', message: 'no such resource' } } });
      const file = path.join(dist, url.pathname === '/' ? 'index.html' : url.pathname);
      if (!file.startsWith(dist) || !fs.existsSync(file)) return route.fulfill({ status: 404, body: 'not found' });
      return route.fulfill({ body: fs.readFileSync(file), contentType: TYPES[path.extname(file)] ?? 'application/octet-stream' });
    });
    await page.goto('http://dashboard.test/');
    await page.waitForSelector('#view-3d', { timeout: 20000 });
    const t0 = Date.now();
    await page.click('#view-3d');
    await page.waitForFunction(() => window.__cartomatic.map3dState === 'ready', null, { timeout: 60000 });
    const openMs = Date.now() - t0;
    const points = await page.evaluate(() => window.__cartomatic.map3dPoints);
    const parseMs = Number(await page.getAttribute('#map3d-pane', 'data-parse-ms'));
    const drawMs = [];
    for (let i = 0; i < frames; ++i) drawMs.push(await page.evaluate(() => window.__cartomatic.map3dRenderNow()));
    drawMs.sort((a, b) => a - b);
    const share = await mapShare(page);
    await page.screenshot({ path: path.join(out, `view3d_${n}.png`) });
    const row = { n, points, parseMs, drawMs: drawMs[Math.floor(drawMs.length / 2)], openMs, share };
    rows.push(row);
    console.log(`${n} points: parse ${parseMs.toFixed(1)} ms, draw ${row.drawMs.toFixed(1)} ms (median of ${frames}), ` +
      `open-to-ready ${openMs} ms (incl. the three.js chunk), points cover ${(100 * share).toFixed(1)} % of the canvas`);
    if (errors.length) throw new Error(`page errors: ${errors.join(' | ')}`);
    if (check && points !== n) throw new Error(`the view reports ${points} points for a PLY of ${n}`);
    if (check && share < MIN_SHARE) throw new Error(`the points cover ${(100 * share).toFixed(1)} % of the canvas (< ${100 * MIN_SHARE} %)`);
    await context.close();
  }
  console.log(`${rows.length} passed, 0 failed`);
} catch (e) {
  failed = true;
  console.error(`FAIL: ${e.stack ?? e}`);
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);

/** Share of the 3D canvas' pixels that change when the map's points are hidden. */
