// The dashboard's semantic layers (issue 15 §4) against a real ground station serving a
// real mission's products: a short lockstep mission (3 robots, a generated 6-room building
// with glass fronts, `cartomatic mission --abort-after`) writes the station's store, then a
// fresh `gcs-server` is started on that store (the restart path: walls.geojson and
// topology.json are computed from the stored map and keyframes) and headless Chromium
// (Debian's /usr/bin/chromium, playwright-core) logs in and checks:
//   - walls render in the colour of each type the file has (at least plaster and brick),
//     rooms and the corridor are filled, doors and the graph are drawn;
//   - unchecking each layer removes its colour (rooms: the fill at a room's inside changes);
//   - a click inside a room opens the panel with its label, area and number of doors, as
//     the station's topology.json gives them;
//   - the missions list offers walls.geojson and topology.json as downloads (the same files).
// Everything waits for a state (the mission's exit, the station's URL, the files loaded in
// the page, a frame drawn) with generous caps; no fixed sleeps.
//
//   node tests/e2e/topology_layers_station.mjs --bin BUILD/bin --out DIR [--domain 100]
//        [--abort-after 30]
//
// Exit 0 = pass, 1 = fail, 77 = skipped (no Chromium, no built dashboard, no playwright-core).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { dist, launchChromium, loadChromium, makeLog, parseArgs, root, sleep, until } from './e2e_util.mjs';
import { COLORS, countColors, frame } from './semantic_pixels.mjs';

const args = parseArgs();
const bin = path.resolve(args.bin ?? path.join(root, 'build', 'bin'));
const out = path.resolve(args.out ?? path.join(os.tmpdir(), 'topology_layers_station'));
const domain = args.domain ?? '100';
const abortAfter = args['abort-after'] ?? '30';

const chromium = loadChromium();
for (const exe of ['cartomatic', 'gcs-server']) {
  if (!fs.existsSync(path.join(bin, exe))) {
    console.error(`FAIL: ${path.join(bin, exe)} does not exist (--bin BUILD/bin)`);
    process.exit(1);
  }
}

const log = makeLog();

// Spawns a process with its output in a log file; resolves its exit.
function run(name, exe, args) {
  const logPath = path.join(out, `${name}.log`);
  const logFile = fs.openSync(logPath, 'w');
  const child = spawn(exe, args, { stdio: ['ignore', logFile, logFile] });
  const exit = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
  return { child, exit, logPath, text: () => fs.readFileSync(logPath, 'utf8') };
}

// Polygon tests in the mission frame (metres).
const inside = (poly, x, y) => {
  let odd = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i];
    const [xj, yj] = poly[j];
    if (yi > y !== yj > y && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) odd = !odd;
  }
  return odd;
};
const segmentDistance = ([x, y], [ax, ay], [bx, by]) => {
  const dx = bx - ax;
  const dy = by - ay;
  const l2 = dx * dx + dy * dy;
  const t = l2 > 0 ? Math.max(0, Math.min(1, ((x - ax) * dx + (y - ay) * dy) / l2)) : 0;
  return Math.hypot(x - ax - t * dx, y - ay - t * dy);
};
// A point well inside a space, away from its label (below the centroid), the graph's lines
// and the walls: the fill shows there and nothing else is drawn over it.
function clearPoint(space, topology, walls) {
  const xs = space.polygon.map((p) => p[0]);
  const ys = space.polygon.map((p) => p[1]);
  const lines = [];
  for (const e of topology.edges) {
    const d = topology.doors.find((q) => q.id === e.door);
    for (const id of [e.from, e.to]) {
      const s = topology.spaces.find((q) => q.id === id);
      if (d && s) lines.push([s.centroid, d.position]);
    }
  }
  for (const f of walls.features) lines.push(f.geometry.coordinates);
  let best = null;
  for (let x = Math.min(...xs); x <= Math.max(...xs); x += 0.1) {
    for (let y = Math.min(...ys); y <= Math.max(...ys); y += 0.1) {
      if (!inside(space.polygon, x, y)) continue;
      const p = [x, y];
      let edge = Infinity;
      for (let i = 0, j = space.polygon.length - 1; i < space.polygon.length; j = i++) {
        edge = Math.min(edge, segmentDistance(p, space.polygon[j], space.polygon[i]));
      }
      const line = Math.min(Infinity, ...lines.map(([a, b]) => segmentDistance(p, a, b)));
      const label = Math.hypot(x - space.centroid[0], y - space.centroid[1]);
      const score = Math.min(edge, line, label - 1.0);
      if (!best || score > best.score) best = { p, score };
    }
  }
  return best && best.score > 0.25 ? best.p : null;
}

fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });
const scenario = {
  building: { rooms: 6, length: 18.0, resolution: 0.05, seed: 3, wall_cells: 3 },
  world3d: { glass_fraction: 0.5 },
  robots: 3, speed: 0.0, seed: 1, time_limit_s: 900, strategy: 'minpos',
};
const scenarioPath = path.join(out, 'scenario.json');
fs.writeFileSync(scenarioPath, JSON.stringify(scenario, null, 2));
const missionDir = path.join(out, 'mission');

let station = null;
let browser = null;
let failed = false;
let passed = 0;
const expect = (ok, what) => {
  if (!ok) throw new Error(what);
  ++passed;
};
try {
  // 1. The mission with its ground station, lockstep, ended by --abort-after (simulated s).
  const mission = run('mission', path.join(bin, 'cartomatic'), [
    'mission', '--scenario', scenarioPath, '--abort-after', abortAfter, '--out', missionDir,
    '--domain', domain, '--lockstep-timeout', '30',
  ]);
  // Chromium starts while the mission runs.
  const launching = launchChromium(chromium);
  launching.then((b) => { browser = b; }, () => {});
  const ended = await Promise.race([mission.exit, sleep(300000).then(() => null)]);
  if (!ended) {
    mission.child.kill('SIGINT');
    await mission.exit;
    throw new Error(`the mission did not end within 300 s (log ${mission.logPath})`);
  }
  expect(ended.code === 0, `cartomatic mission exited ${JSON.stringify(ended)}: ${mission.text().slice(-2000)}`);
  const dataDir = path.join(missionDir, 'gcs');
  expect(fs.existsSync(path.join(dataDir, 'token')), `no station store with a token in ${dataDir}`);
  log(`mission ended (${abortAfter} simulated s); store ${dataDir}`);

  // 2. A fresh station on that store.
  station = run('gcs', path.join(bin, 'gcs-server'), [
    '--data-dir', dataDir, '--web-root', dist, '--port', '0', '--domain', domain,
  ]);
  const url = await until('the station to listen', async () => {
    const m = station.text().match(/listening on (http:\/\/[^\s]+)/);
    if (!m && (await Promise.race([station.exit, sleep(0).then(() => null)]))) {
      throw new Error(`gcs-server exited: ${station.text().slice(-1000)}`);
    }
    return m?.[1];
  }, 60000);
  const token = fs.readFileSync(path.join(dataDir, 'token'), 'utf8').trim();
  log(`station at ${url}`);

  browser = await launching;
  const context = await browser.newContext({ viewport: { width: 1100, height: 760 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  await page.fill('#login-token', token);
  await page.click('#login-submit');
  await page.waitForSelector('#map-canvas', { state: 'visible', timeout: 30000 });
  log('logged in');

  // 3. The station's files, as the page loads them.
  const get = (name) => page.evaluate(async (n) => {
    const missions = (await (await fetch('/api/v1/missions')).json()).missions;
    const id = Math.max(...missions.map((m) => m.id));
    const r = await fetch(`/api/v1/missions/${id}/${n}`);
    return { status: r.status, body: r.ok ? await r.json() : await r.text() };
  }, name);
  const t = await get('topology.json');
  const w = await get('walls.geojson');
  expect(t.status === 200, `topology.json: HTTP ${t.status} ${JSON.stringify(t.body).slice(0, 300)}`);
  expect(w.status === 200, `walls.geojson: HTTP ${w.status} ${JSON.stringify(w.body).slice(0, 300)}`);
  const topology = t.body;
  const walls = w.body;
  fs.writeFileSync(path.join(out, 'topology.json'), JSON.stringify(topology, null, 1));
  fs.writeFileSync(path.join(out, 'walls.geojson'), JSON.stringify(walls, null, 1));
  const rooms = topology.spaces.filter((s) => s.kind === 'room');
  const types = new Set(walls.features.map((f) => f.properties.type));
  log(`station: ${topology.spaces.length} spaces (${rooms.length} rooms), ${topology.doors.length} doors, ` +
    `${walls.features.length} walls of types ${[...types].join(', ')}`);
  // 30 simulated s of three robots in this building (docs/benchmarks.md "walls5": 3-4 rooms,
  // 2-4 doors, 20-24 walls of all four types over the runs there).
  expect(rooms.length >= 2, `fewer than 2 rooms in topology.json: ${rooms.length}`);
  expect(topology.doors.length >= 2, `fewer than 2 doors in topology.json: ${topology.doors.length}`);
  expect(topology.edges.length >= 2, `fewer than 2 graph edges: ${topology.edges.length}`);
  expect(walls.features.length >= 10, `fewer than 10 walls in walls.geojson: ${walls.features.length}`);
  expect(types.has('plaster') && types.has('brick'), `walls.geojson lacks plaster or brick: ${[...types]}`);

  await until('the layers loaded in the page', () => page.evaluate(
    ([s, n]) => window.__cartomatic.semanticSpaces === s && window.__cartomatic.semanticWalls === n,
    [topology.spaces.length, walls.features.length]), 30000);
  // Fit the view to the map (the tiles of an ended mission may or may not have arrived).
  await page.click('#map-fit');
  await frame(page);
  const wanted = Object.fromEntries([...types].filter((k) => COLORS[k]).map((k) => [k, COLORS[k]]));
  const layerColors = { ...wanted, door: COLORS.door, graph: COLORS.graph };
  let counts;
  await until('every layer\'s colour on the canvas', async () => {
    await frame(page);
    counts = await countColors(page, layerColors);
    return Object.values(counts).every((c) => c >= 20);
  }, 20000).catch((e) => {
    throw new Error(`${e.message}; pixels per colour ${JSON.stringify(counts)}`);
  });
  await page.screenshot({ path: path.join(out, 'layers.png') });
  log('pixels per colour:', JSON.stringify(counts));
  for (const k of Object.keys(layerColors)) expect(counts[k] >= 20, `no ${k} pixels (${counts[k]})`);

  // 4. Toggles.
  const room = rooms
    .map((s) => ({ s, p: clearPoint(s, topology, walls) }))
    .filter((r) => r.p)
    .sort((a, b) => b.s.area_m2 - a.s.area_m2)[0];
  expect(room, 'no room with a clear inside to click');
  const screen = await page.evaluate(([x, y]) => window.__cartomatic.semanticToScreen(x, y), room.p);
  const pixelAt = ([sx, sy]) => page.evaluate(([x, y]) => {
    const c = document.querySelector('#map-canvas');
    const dpr = c.width / c.getBoundingClientRect().width;
    return Array.from(c.getContext('2d').getImageData(Math.round(x * dpr), Math.round(y * dpr), 1, 1).data.slice(0, 3));
  }, [sx, sy]);
  const roomWith = await pixelAt(screen);
  expect(roomWith[2] > roomWith[0] + 20, `room fill at ${room.p} is not blue: ${roomWith}`);
  for (const [layer, keys] of [['walls', Object.keys(wanted)], ['doors', ['door']], ['graph', ['graph']]]) {
    await page.uncheck(`#semantic-toolbar input[data-layer="${layer}"]`);
    await frame(page);
    const c = await countColors(page, Object.fromEntries(keys.map((k) => [k, COLORS[k]])));
    for (const k of keys) {
      expect(c[k] < counts[k] / 10, `unchecking ${layer} leaves ${c[k]} of ${counts[k]} ${k} pixels`);
    }
    await page.check(`#semantic-toolbar input[data-layer="${layer}"]`);
  }
  await page.uncheck('#semantic-toolbar input[data-layer="rooms"]');
  await frame(page);
  const roomWithout = await pixelAt(screen);
  expect(roomWithout.join() !== roomWith.join(), `unchecking rooms leaves the fill ${roomWith}`);
  await page.check('#semantic-toolbar input[data-layer="rooms"]');
  await frame(page);

  // 5. The missions list offers both files as downloads, and they are the API's.
  for (const [name, body] of [['walls.geojson', walls], ['topology.json', topology]]) {
    const link = page.locator(`#missions-list a[data-download="${name}"]`).first();
    await link.waitFor({ state: 'attached', timeout: 20000 });
    const href = await link.getAttribute('href');
    const got = await page.evaluate(async (u) => (await fetch(u)).json(), href);
    expect(JSON.stringify(got) === JSON.stringify(body), `the ${name} download differs from the API's`);
  }

  // 6. A click inside the room opens its panel with the station's figures.
  const box = await page.locator('#map-canvas').boundingBox();
  await page.mouse.click(box.x + screen[0], box.y + screen[1]);
  await page.waitForSelector('#room-panel:not([hidden])', { timeout: 10000 });
  const text = await page.textContent('#room-panel');
  const doors = topology.doors.filter((d) => d.spaces.includes(room.s.id)).length;
  log(`room panel: ${text}`);
  expect(text.includes(room.s.label), `panel lacks the label "${room.s.label}": ${text}`);
  expect(text.includes(`area ${room.s.area_m2.toFixed(1)} m²`), `panel lacks the area ${room.s.area_m2}: ${text}`);
  expect(text.includes(`${doors} door${doors === 1 ? '' : 's'}`), `panel lacks "${doors} door(s)": ${text}`);
  await page.screenshot({ path: path.join(out, 'room_panel.png') });
  expect(errors.length === 0, `page errors: ${errors.join(' | ')}`);
  await context.close();
  log(`${passed} passed, 0 failed`);
} catch (e) {
  failed = true;
  console.error(`FAIL: ${e.stack ?? e}`);
  console.log(`${passed} passed, 1 failed`);
} finally {
  if (browser) await browser.close();
  if (station) {
    station.child.kill('SIGTERM');
    const stopped = await Promise.race([station.exit, sleep(20000).then(() => null)]);
    if (!stopped) station.child.kill('SIGKILL');
  }
}
process.exit(failed ? 1 : 0);
