// The dashboard's semantic layers (issue 15 §4, web/src/semantic_layers.ts) in Debian's
// headless Chromium: the built web/dist served from disk and the ground station's API
// answered in the page (playwright routes, as tests/bench/view3d_bench.mjs does), with a
// topology.json of two rooms and a corridor joined by two doors and a walls.geojson of one
// wall of each type (the format of the `walls` branch: LineStrings in mission-frame metres,
// properties {"id", "type", "confidence", "length_m"}).
//
//   node tests/e2e/topology_layers.mjs [--out DIR]
//
// Checks: the map canvas shows pixels of every layer's colour (each wall type, rooms,
// corridor, doors, graph), each toggle removes its colour, and a click in a room opens the
// panel with its label, area and doors. Screenshots in --out.
// Exit 0 = pass, 1 = fail, 77 = skipped (no Chromium, no built dashboard, no playwright-core).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { dist, launchChromium, loadChromium, parseArgs } from './e2e_util.mjs';
import { COLORS, countColors, frame } from './semantic_pixels.mjs';

const out = path.resolve(parseArgs().out ?? path.join(os.tmpdir(), 'topology_layers'));
const chromium = loadChromium();

// Around the origin: the view starts centred on (0, 0) at 20 px/m when there are no tiles.
const rect = (x0, y0, x1, y1) => [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
const topology = {
  frame: 'cartomatic mission frame, metres', version: 1, final: true,
  spaces: [
    { id: 0, kind: 'corridor', polygon: rect(-10, -1.2, 10, 1.2), area_m2: 48, centroid: [0, 0], label: 'corridor 1', doors: [0, 1] },
    { id: 1, kind: 'room', polygon: rect(-10, 1.4, -2, 7), area_m2: 44.8, centroid: [-6, 4.2], label: 'room 1', doors: [0] },
    { id: 2, kind: 'room', polygon: rect(2, 1.4, 10, 7), area_m2: 44.8, centroid: [6, 4.2], label: 'room 2', doors: [1] },
  ],
  doors: [
    { id: 0, position: [-6, 1.3], yaw: Math.PI / 2, width_m: 0.9, spaces: [0, 1] },
    { id: 1, position: [6, 1.3], yaw: Math.PI / 2, width_m: 0.9, spaces: [0, 2] },
  ],
  edges: [{ from: 0, to: 1, door: 0 }, { from: 0, to: 2, door: 1 }],
};
const wall = (id, type, x0, y0, x1, y1) => ({
  type: 'Feature',
  geometry: { type: 'LineString', coordinates: [[x0, y0], [x1, y1]] },
  properties: { id, type, confidence: 0.9, length_m: Math.hypot(x1 - x0, y1 - y0) },
});
const walls = {
  type: 'FeatureCollection', frame: 'cartomatic mission frame, metres',
  features: [
    wall(0, 'plaster', -10, -1.3, 10, -1.3), wall(1, 'brick', -10, 7.1, -2, 7.1),
    wall(2, 'glass', 2, 7.1, 10, 7.1), wall(3, 'unknown', -10.1, -5, -10.1, -2),
    wall(4, 'steel', 10.1, -5, 10.1, -2),
  ],
};
const mission = {
  id: 1, state: 'finished', robots: [1], time_limit_s: 1800, strategy: 'minpos',
  created_wall_ms: Date.now() - 600000, started_t: 0, ended_t: 600, elapsed_s: 600,
  end_reason: 'all_finished', explored_m2: 140, coverage: null,
};
const api = {
  '/api/v1/session': { authenticated: true },
  '/api/v1/fleet': { t: 600, wall_ms: Date.now(), mission, robots: [] },
  '/api/v1/missions': { missions: [mission] },
  '/api/v1/missions/1/trajectories.json': { robots: {} },
  '/api/v1/missions/1/coverage.json': { samples: [] },
  '/api/v1/missions/1/events.json': { events: [] },
  '/api/v1/missions/1/topology.json': topology,
  '/api/v1/missions/1/walls.geojson': walls,
};
const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.map': 'application/json' };

const browser = await launchChromium(chromium);
fs.mkdirSync(out, { recursive: true });
let failed = false;
let passed = 0;
const expect = (ok, what) => {
  if (!ok) throw new Error(what);
  ++passed;
};
try {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.routeWebSocket(/\/api\/v1\/live/, () => {});
  await page.route('http://dashboard.test/**', async (route) => {
    const url = new URL(route.request().url());
    if (url.pathname in api) return route.fulfill({ json: api[url.pathname] });
    if (url.pathname.startsWith('/api/')) return route.fulfill({ status: 404, json: { error: { code: 'NOT_FOUND', message: 'no such resource' } } });
    const file = path.join(dist, url.pathname === '/' ? 'index.html' : url.pathname);
    if (!file.startsWith(dist) || !fs.existsSync(file)) return route.fulfill({ status: 404, body: 'not found' });
    return route.fulfill({ body: fs.readFileSync(file), contentType: TYPES[path.extname(file)] ?? 'application/octet-stream' });
  });
  await page.goto('http://dashboard.test/');
  await page.waitForSelector('#semantic-toolbar input[data-layer="rooms"]', { timeout: 20000 });
  // The layers appear once the files are fetched.
  const deadline = Date.now() + 20000;
  let counts;
  for (;;) {
    await frame(page);
    counts = await countColors(page, COLORS);
    if ((counts.door > 0 && counts.plaster > 0) || Date.now() > deadline) break;
    await page.waitForTimeout(200);
  }
  await page.screenshot({ path: path.join(out, 'layers.png') });
  console.log('pixels per colour:', JSON.stringify(counts));
  for (const k of Object.keys(COLORS)) expect(counts[k] >= 20, `no ${k} pixels on the map (${counts[k]})`);

  // Room and corridor fills: the toggle changes the pixels inside a room.
  const pixelAt = (x, y) => page.evaluate(([wx, wy]) => {
    const c = document.querySelector('#map-canvas');
    const r = c.getBoundingClientRect();
    const dpr = c.width / r.width;
    // The view's centre is (0, 0) at 20 px/m (no tiles: no auto-fit).
    const sx = Math.round((r.width / 2 + wx * 20) * dpr);
    const sy = Math.round((r.height / 2 - wy * 20) * dpr);
    return Array.from(c.getContext('2d').getImageData(sx, sy, 1, 1).data.slice(0, 3));
  }, [x, y]);
  const roomWith = await pixelAt(-8, 5.5);
  const corridorWith = await pixelAt(-8, 0.6);
  expect(roomWith[2] > roomWith[0] + 20, `room fill is not blue: ${roomWith}`);
  expect(corridorWith[1] > corridorWith[0] + 20, `corridor fill is not green: ${corridorWith}`);
  for (const [layer, key] of [['walls', 'plaster'], ['doors', 'door'], ['graph', 'graph']]) {
    await page.uncheck(`#semantic-toolbar input[data-layer="${layer}"]`);
    await frame(page);
    const c = await countColors(page, { [key]: COLORS[key] });
    expect(c[key] < counts[key] / 10, `unchecking ${layer} leaves ${c[key]} of ${counts[key]} ${key} pixels`);
    await page.check(`#semantic-toolbar input[data-layer="${layer}"]`);
  }
  await page.uncheck('#semantic-toolbar input[data-layer="rooms"]');
  await frame(page);
  const roomWithout = await pixelAt(-8, 5.5);
  expect(roomWithout.join() !== roomWith.join(), 'unchecking rooms leaves the room fill');
  await page.check('#semantic-toolbar input[data-layer="rooms"]');
  await frame(page);

  // A click in room 1 opens its panel.
  const box = await page.locator('#map-canvas').boundingBox();
  await page.mouse.click(box.x + box.width / 2 - 8 * 20, box.y + box.height / 2 - 5.5 * 20);
  await page.waitForSelector('#room-panel:not([hidden])', { timeout: 5000 });
  const text = await page.textContent('#room-panel');
  console.log('room panel:', text);
  expect(text.includes('room 1'), `panel text lacks the label: ${text}`);
  expect(text.includes('44.8 m²'), `panel text lacks the area: ${text}`);
  expect(text.includes('1 door') && text.includes('0.90 m to corridor 1'), `panel text lacks the door: ${text}`);
  await page.screenshot({ path: path.join(out, 'room_panel.png') });
  expect(errors.length === 0, `page errors: ${errors.join(' | ')}`);
  await context.close();
  console.log(`${passed} passed, 0 failed`);
} catch (e) {
  failed = true;
  console.error(`FAIL: ${e.stack ?? e}`);
  console.log(`${passed} passed, 1 failed`);
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
