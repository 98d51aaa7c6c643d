// Browser test of the dashboard's objects (issue 16 §4, web/src/objects.ts) in
// a real headless Chromium (Debian's /usr/bin/chromium driven by
// playwright-core), without a mission: a small Node server serves the built
// dashboard (web/dist) and answers its API with a fixed running mission whose
// objects.json (docs/api.md) holds three objects and a crop. The test checks
// that the objects render: their footprints' class colours on the map canvas
// at their positions, one list row per object with class and confidence, the
// poll's "unchanged" answers keeping them, and a click on a row selecting the
// object and showing its crop (a loaded PNG). Screenshots are kept in --out.
//
//   node tests/e2e/objects_panel_e2e.mjs --out DIR
//
// Exit 0 = pass, 1 = fail, 77 = skipped (no chromium or no built dashboard).
import http from 'node:http';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import zlib from 'node:zlib';
import { dist, launchChromium, loadChromium, makeLog, parseArgs } from './e2e_util.mjs';

const args = parseArgs();
const out = path.resolve(args.out ?? path.join(os.tmpdir(), 'objects_panel_e2e'));
const chromium = loadChromium();
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });
const log = makeLog();

// ---- the fixed mission and its objects ----
const mission = {
  id: 7, state: 'running', robots: [0, 1, 2], time_limit_s: 600, strategy: 'minpos',
  created_wall_ms: Date.now(), started_t: 0, ended_t: null, elapsed_s: 42, end_reason: null,
  explored_m2: 12, coverage: null,
};
const probs = (best, p) => Object.fromEntries(
  ['chair', 'table', 'box', 'ball', 'bin', 'cabinet'].map((k) => [k, k === best ? p : (1 - p) / 5]));
const object = (id, cls, p, x, y, hx, hy, yaw, crop) => ({
  id, class: cls, confidence: p, class_probabilities: probs(cls, p), position: [x, y],
  position_sigma_m: 0.02, footprint: { centre: [x, y], half: [hx, hy], yaw }, height_m: 0.5,
  views: 5 + id, robots: [...new Set([0, id % 3])], first_seen: 3 * id, last_seen: 10 + 3 * id,
  crop: crop ? `objects/${id}.png` : null,
});
// Near the view's centre (the map has no tiles, so the view stays at (0, 0), 20 px/m).
const objects = [
  object(1, 'table', 0.93, -4.0, 2.0, 0.6, 0.4, 0.3, true),
  object(2, 'bin', 0.81, 3.0, -2.0, 0.2, 0.2, 0.0, false),
  object(3, 'cabinet', 0.77, 4.0, 3.0, 0.5, 0.25, -0.5, true),
];
const version = 17;
const colours = { table: [0x3f, 0xb9, 0x50], bin: [0x58, 0xa6, 0xff], cabinet: [0xbc, 0x8c, 0xff] };

// A 24 x 24 RGB PNG: a gradient, the table's crop.
function png(w, h) {
  const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  const crc = (buf) => {
    let c = 0xffffffff;
    for (const b of buf) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  };
  const chunk = (type, data) => {
    const len = Buffer.alloc(4);
    len.writeUInt32BE(data.length);
    const td = Buffer.concat([Buffer.from(type), data]);
    const c = Buffer.alloc(4);
    c.writeUInt32BE(crc(td));
    return Buffer.concat([len, td, c]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(w, 0);
  ihdr.writeUInt32BE(h, 4);
  ihdr[8] = 8;
  ihdr[9] = 2;
  const rows = [];
  for (let y = 0; y < h; ++y) {
    rows.push(0);
    for (let x = 0; x < w; ++x) rows.push(10 * x, 10 * y, 128);
  }
  return Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr),
    chunk('IDAT', zlib.deflateSync(Buffer.from(rows))), chunk('IEND', Buffer.alloc(0))]);
}
const cropPng = png(24, 24);

let objectPolls = 0;
let unchangedAnswers = 0;
let cropRequests = 0;
const types = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.svg': 'image/svg+xml' };
const server = http.createServer((req, res) => {
  const url = new URL(req.url, 'http://x');
  const json = (body, status = 200) => {
    res.writeHead(status, { 'Content-Type': 'application/json' });
    res.end(JSON.stringify(body));
  };
  const p = url.pathname;
  if (p === '/api/v1/session') return json({ authenticated: true, who: 'test' });
  if (p === '/api/v1/fleet') return json({ t: 42, wall_ms: Date.now(), mission, robots: [] });
  if (p === '/api/v1/missions') return json({ missions: [mission] });
  if (p === `/api/v1/missions/${mission.id}`) return json(mission);
  if (p === `/api/v1/missions/${mission.id}/trajectories.json`) return json({ robots: {} });
  if (p === `/api/v1/missions/${mission.id}/coverage.json`) return json({ samples: [] });
  if (p === `/api/v1/missions/${mission.id}/events.json`) return json({ events: [] });
  if (p === `/api/v1/missions/${mission.id}/objects`) {
    ++objectPolls;
    if (url.searchParams.get('since') === String(version)) {
      ++unchangedAnswers;
      return json({ version, unchanged: true });
    }
    return json({ frame: 'mission', version, objects, stats: {} });
  }
  const crop = p.match(new RegExp(`^/api/v1/missions/${mission.id}/objects/(\\d+)\\.png$`));
  if (crop) {
    ++cropRequests;
    if (!objects.some((o) => o.id === Number(crop[1]) && o.crop)) return json({ error: { code: 'NOT_FOUND', message: 'no crop' } }, 404);
    res.writeHead(200, { 'Content-Type': 'image/png' });
    return res.end(cropPng);
  }
  if (p.startsWith('/api/')) return json({ error: { code: 'NOT_FOUND', message: 'stub' } }, 404);
  const file = path.join(dist, p === '/' ? 'index.html' : path.normalize(p).replace(/^(\.\.[/\\])+/, ''));
  if (!file.startsWith(dist) || !fs.existsSync(file) || fs.statSync(file).isDirectory()) {
    res.writeHead(404);
    return res.end();
  }
  res.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
});
// The live socket is refused: the dashboard shows it reconnecting, the objects come by REST.
server.on('upgrade', (req, socket) => socket.destroy());

const failures = [];
const check = (ok, what) => {
  log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
};

await new Promise((r) => server.listen(0, '127.0.0.1', r));
const base = `http://127.0.0.1:${server.address().port}`;
const browser = await launchChromium(chromium);
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.on('pageerror', (e) => failures.push(`page error: ${e.message}`));
  await page.goto(base + '/');
  await page.waitForFunction(() => window.__cartomatic?.objectsShown === 3, null, { timeout: 30000 });
  check(true, 'three objects from objects.json');
  const rows = await page.$$eval('#objects-list .object-row', (rs) => rs.map((r) => r.textContent));
  check(rows.length === 3, `one list row per object (${rows.length})`);
  check(rows[0]?.includes('#1 table') && rows[0]?.includes('93%'), `row 1 names the class and confidence ("${rows[0]}")`);
  check((await page.textContent('#objects-summary')) === '3 objects', 'the panel counts them');
  // The map: each object's class colour at its footprint's centre.
  const canvasBox = await page.$eval('#map-canvas', (c) => {
    const r = c.getBoundingClientRect();
    return { w: r.width, h: r.height };
  });
  const pixelAt = (x, y) => page.evaluate(([sx, sy]) => {
    const c = document.getElementById('map-canvas');
    const ctx = c.getContext('2d');
    const dpr = c.width / c.getBoundingClientRect().width;
    return Array.from(ctx.getImageData(Math.round(sx * dpr), Math.round(sy * dpr), 1, 1).data);
  }, [x, y]);
  await page.waitForTimeout(300);
  for (const o of objects) {
    const sx = canvasBox.w / 2 + o.position[0] * 20;
    const sy = canvasBox.h / 2 - o.position[1] * 20;
    const px = await pixelAt(sx, sy);
    const c = colours[o.class];
    // The footprint is filled at 30 % over the background: its hue shows.
    const dominant = c.indexOf(Math.max(...c));
    const ok = px[dominant] === Math.max(px[0], px[1], px[2]) && px[dominant] > 0x40;
    check(ok, `object ${o.id} (${o.class}) drawn at its position (pixel ${px.slice(0, 3)})`);
  }
  await page.screenshot({ path: path.join(out, 'objects_map.png') });
  // The poll goes on and "unchanged" keeps the objects.
  await page.waitForFunction(() => window.__cartomatic.objectsPolls >= 3, null, { timeout: 15000 });
  check(unchangedAnswers >= 1 && (await page.evaluate(() => window.__cartomatic.objectsShown)) === 3,
    `the poll answers "unchanged" (${unchangedAnswers} of ${objectPolls}) and the objects stay`);
  // Click through: the table's row selects it and shows its crop.
  await page.click('#objects-list .object-row[data-object-id="1"]');
  await page.waitForFunction(() => window.__cartomatic.objectCropsLoaded >= 1, null, { timeout: 10000 });
  const crop = await page.$eval('[data-testid="object-crop"]', (img) => ({ w: img.naturalWidth, src: img.getAttribute('src') }));
  check(crop.w === 24 && crop.src === '/api/v1/missions/7/objects/1.png', `the crop is shown (${crop.src}, ${crop.w} px)`);
  check((await page.evaluate(() => window.__cartomatic.objectSelected)) === 1, 'object 1 selected');
  const detail = await page.textContent('#object-detail');
  check(detail.includes('table 93%') && detail.includes('views'), `the detail names class, probabilities, views ("${detail.slice(0, 80)}")`);
  await page.screenshot({ path: path.join(out, 'objects_selected.png') });
  // An object without a crop says so.
  await page.click('#objects-list .object-row[data-object-id="2"]');
  check((await page.textContent('#object-detail')).includes('no crop'), 'an object without a crop says so');
} catch (e) {
  failures.push(String(e));
} finally {
  await browser.close();
  server.close();
}
if (failures.length > 0) {
  console.log(`FAILED: ${failures.join('; ')}`);
  process.exit(1);
}
console.log('PASSED');
