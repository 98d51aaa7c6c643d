// End-to-end test of the operator's dashboard in a real headless Chromium
// (Debian's /usr/bin/chromium driven by playwright-core): `cartomatic mission
// --operator` starts gcs-server, the simulator and 3 minirex-node processes on
// DDS; the test logs in with the printed token, starts the mission from the
// UI, sees the robots move and the map grow on the canvas, aborts, downloads
// map.pgm and checks that it parses. Screenshots are kept in --out.
//
//   node tests/e2e/dashboard_e2e.mjs --bin BUILD/bin --out DIR [--domain 67]
//
// Exit 0 = pass, 1 = fail, 77 = skipped (no chromium or no built dashboard).
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');
const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []));
const bin = args.bin ?? path.join(root, 'build', 'bin');
const out = path.resolve(args.out ?? path.join(os.tmpdir(), 'dashboard_e2e'));
const domain = args.domain ?? '67';
const robots = args.robots ?? '3';
// The world: a small generated building by default; --map runs a floor plan
// (e.g. hospital_section for the README's screenshot, with --hold-until-m2 300).
const world = args.map ? ['--map', args.map] : ['--generate-building', '5', '--seed', '3'];
const holdUntilM2 = Number(args['hold-until-m2'] ?? 0);
const chromiumPath = process.env.CHROMIUM ?? '/usr/bin/chromium';

function skip(why) {
  console.log(`SKIP: ${why}`);
  process.exit(77);
}
if (!fs.existsSync(chromiumPath)) skip(`no Chromium at ${chromiumPath} (apt-get install chromium)`);
if (!fs.existsSync(path.join(root, 'web', 'dist', 'index.html'))) skip('web/dist is not built (deploy/lib.sh carto_build_web)');
const require = createRequire(path.join(root, 'web', 'package.json'));
let chromium;
try {
  ({ chromium } = require('playwright-core'));
} catch {
  skip('playwright-core is not installed in web/node_modules (npm ci in web/)');
}

fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });
const log = (...m) => console.log(`[${new Date().toISOString().slice(11, 19)}]`, ...m);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(what, fn, timeoutMs) {
  const deadline = Date.now() + timeoutMs;
  let last;
  while (Date.now() < deadline) {
    try {
      last = await fn();
      if (last) return last;
    } catch (e) {
      last = e;
    }
    await sleep(250);
  }
  throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what} (last: ${last})`);
}

// --- the mission, with the ground station, waiting for the operator ---
const missionOut = path.join(out, 'mission');
const mission = spawn(path.join(bin, 'cartomatic'), [
  'mission', ...world, '--robots', robots, '--time-limit', '1800',
  '--operator', '--gcs-port', '0', '--domain', domain, '--out', missionOut,
], { stdio: ['ignore', 'pipe', 'pipe'] });
let missionLog = '';
mission.stdout.on('data', (d) => { missionLog += d; });
mission.stderr.on('data', (d) => { missionLog += d; });
const missionExit = new Promise((resolve) => mission.on('exit', (code, signal) => resolve({ code, signal })));

let browser;
let failed = false;
try {
  const url = await until('the dashboard URL', () => missionLog.match(/Dashboard: (http:\/\/[^\s]+)/)?.[1], 180000);
  const token = missionLog.match(/Operator token: ([0-9a-f]+)/)[1];
  log(`dashboard at ${url}`);

  browser = await chromium.launch({
    executablePath: chromiumPath,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 }, acceptDownloads: true });
  const page = await context.newPage();
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));

  // Login.
  await page.goto(url);
  await page.fill('#login-token', 'not-the-token');
  await page.click('#login-submit');
  await sleep(500);
  if (await page.locator('#map-canvas').isVisible()) throw new Error('a wrong token was accepted');
  await page.fill('#login-token', token);
  await page.click('#login-submit');
  await page.waitForSelector('#map-canvas', { state: 'visible', timeout: 15000 });
  await until(`${robots} robots in the fleet panel`, async () => (await page.locator('#fleet-panel [data-robot-id]').count()) === Number(robots), 60000);
  await until('the live connection', async () => (await page.textContent('#connection-state'))?.includes('connected'), 20000);
  await page.screenshot({ path: path.join(out, '1_ready.png') });

  // Start a 3-robot mission from the UI, confirming the dialog.
  await page.fill('#start-robots', robots);
  await page.click('#start-mission');
  await page.waitForSelector('#confirm-dialog', { state: 'visible', timeout: 5000 });
  await page.click('#confirm-ok');
  await until('the mission to run', async () => /running/i.test(await page.textContent('#mission-state')), 20000);
  log('mission running');

  const fleet = () => page.evaluate(async () => (await fetch('/api/v1/fleet')).json());
  const start = await fleet();
  const cellsAtStart = await page.evaluate(() => window.__cartomatic.knownCells);
  const canvasAtStart = await page.evaluate(() => document.querySelector('#map-canvas').toDataURL());
  // The robots move and the map grows: outcomes, with wall time only as a hang guard.
  await until('a robot to move 1 m', async () => {
    const now = await fleet();
    return now.robots.some((r) => {
      const s = start.robots.find((q) => q.id === r.id);
      return s && Math.hypot(r.x - s.x, r.y - s.y) > 1.0;
    });
  }, 240000);
  await until('the map to grow (known cells x1.5)', async () =>
    (await page.evaluate(() => window.__cartomatic.knownCells)) > Math.max(1000, 1.5 * cellsAtStart), 240000);
  const modes = await page.locator('#fleet-panel [data-robot-id] [data-field="mode"]').allTextContents();
  if (!modes.some((m) => /exploring|returning/i.test(m))) throw new Error(`no robot exploring: ${modes}`);
  // Every robot has a localisation badge; the running robots of a normal run know where they are.
  const locStates = await page.locator('#fleet-panel [data-robot-id] [data-field="localisation"]')
    .evaluateAll((els) => els.map((e) => e.getAttribute('data-state')));
  if (locStates.length !== Number(robots) || !locStates.every((s) => s === 'ok' || s === 'degraded')) {
    throw new Error(`localisation badges: ${JSON.stringify(locStates)} (want ${robots}, none lost)`);
  }
  const canvasLater = await page.evaluate(() => document.querySelector('#map-canvas').toDataURL());
  if (canvasLater === canvasAtStart) throw new Error('the map canvas did not change');
  const debug = await page.evaluate(() => ({ ...window.__cartomatic }));
  log(`map: ${debug.tilesReceived} tiles, ${debug.knownCells} known cells (from ${cellsAtStart}), ${debug.fleetFrames} fleet frames`);
  if (holdUntilM2 > 0) {
    await until(`${holdUntilM2} m² explored`, async () => ((await fleet()).mission?.explored_m2 ?? 0) >= holdUntilM2, 600000);
    await sleep(1500);  // Let the map and the plot catch up.
  }
  await page.screenshot({ path: path.join(out, '2_running.png') });

  // Abort all, confirming.
  await page.click('#abort-mission');
  await page.waitForSelector('#confirm-dialog', { state: 'visible', timeout: 5000 });
  await page.click('#confirm-ok');
  await until('the mission to be aborted', async () => /aborted/i.test(await page.textContent('#mission-state')), 30000);
  log('mission aborted');

  // Download map.pgm from the missions list and check that it parses.
  const missionId = (await fleet()).mission?.id ?? (await page.evaluate(async () => (await (await fetch('/api/v1/missions')).json()).missions[0].id));
  const link = page.locator(`#missions-list [data-mission-id="${missionId}"] a[data-download="map.pgm"]`);
  await until('the download link', async () => (await link.count()) > 0, 15000);
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 30000 }), link.first().click()]);
  const pgmPath = path.join(out, 'map.pgm');
  await download.saveAs(pgmPath);
  const pgm = fs.readFileSync(pgmPath);
  // Time of the whole archive through the API, for docs/benchmarks.md.
  const t0 = Date.now();
  const bundleBytes = await page.evaluate(async (id) => (await (await fetch(`/api/v1/missions/${id}/bundle.zip`)).arrayBuffer()).byteLength, missionId);
  log(`bundle.zip: ${bundleBytes} bytes in ${Date.now() - t0} ms`);
  const header = pgm.subarray(0, 200).toString('latin1');
  const m = header.match(/^P5\s+(?:#[^\n]*\n\s*)*(\d+)\s+(\d+)\s+255\s/);
  if (!m) throw new Error(`map.pgm does not start with a P5 header: ${JSON.stringify(header.slice(0, 40))}`);
  const [w, h] = [Number(m[1]), Number(m[2])];
  const pixels = pgm.subarray(m[0].length);
  if (pixels.length !== w * h) throw new Error(`map.pgm: ${pixels.length} pixel bytes for ${w}x${h}`);
  let occupied = 0, free = 0;
  for (const p of pixels) { if (p === 0) occupied++; else if (p === 254) free++; }
  if (occupied < 100 || free < 1000) throw new Error(`map.pgm is nearly empty: ${occupied} occupied, ${free} free pixels`);
  log(`map.pgm ${w}x${h}: ${occupied} occupied, ${free} free pixels`);
  await page.screenshot({ path: path.join(out, '3_after.png') });
  if (consoleErrors.length) log(`browser console errors (not fatal): ${consoleErrors.slice(0, 5).join(' | ')}`);
  log('PASS');
} catch (e) {
  failed = true;
  console.error(`FAIL: ${e.stack ?? e}`);
  console.error(`--- cartomatic mission output (tail) ---\n${missionLog.split('\n').slice(-30).join('\n')}`);
} finally {
  if (browser) await browser.close().catch(() => {});
  mission.kill('SIGINT');
  const killer = setTimeout(() => mission.kill('SIGKILL'), 60000);
  const exit = await missionExit;
  clearTimeout(killer);
  log(`cartomatic mission exited: ${JSON.stringify(exit)}`);
  fs.writeFileSync(path.join(out, 'mission.log'), missionLog);
}
process.exit(failed ? 1 : 0);
