// End-to-end test of the operator's dashboard in a real headless Chromium
// (Debian's /usr/bin/chromium driven by playwright-core): `cartomatic mission
// --operator` starts gcs-server, the simulator and 3 minirex-node processes on
// DDS; the test logs in with the printed token, starts the mission from the
// UI, sees the robots move and the map grow on the canvas, aborts, downloads
// map.pgm and checks that it parses. Screenshots are kept in --out.
// With --rgbd the simulator renders RGB-D frames (the scenario's `rgbd` key,
// docs/simulator.md) and the robots send keyframes; with --view3d the test also
// opens the dashboard's 3D view during the mission and checks that it renders the
// station's map3d.ply (points reported by the view, canvas pixels they change)
// and that it grows, and that map3d.ply is offered and parses after the mission.
// Without --rgbd the test checks after the mission that the missions list shows
// "3D PLY (no RGB-D)" disabled, with the reason and no link, and that the 3D view
// says the mission has no 3D map (issue 14 §4).
//
//   node tests/e2e/dashboard_e2e.mjs --bin BUILD/bin --out DIR [--domain 67]
//        [--rgbd on|JSON] [--view3d 1]
//
// Exit 0 = pass, 1 = fail, 77 = skipped (no chromium or no built dashboard).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { WEBGL_FLAGS, launchChromium, loadChromium, parseArgs, root, sleep, spawnMission, until } from './e2e_util.mjs';
import { mapPointsShare as pointsShare } from './view3d_pixels.mjs';

const args = parseArgs();
const bin = args.bin ?? path.join(root, 'build', 'bin');
// Each run keeps its own log and artifacts: --out DIR is the case's folder, the
// run writes DIR/<run-stamp>/ (UTC time and pid) and DIR/latest points at it, so
// a flaky run's evidence survives the reruns that follow it.
const caseDir = path.resolve(args.out ?? path.join(os.tmpdir(), 'dashboard_e2e'));
const runStamp = `${new Date().toISOString().replace(/[-:]/g, '').replace(/\.\d+Z$/, 'Z')}-${process.pid}`;
const out = path.join(caseDir, runStamp);
const domain = args.domain ?? '67';
const robots = args.robots ?? '3';
// The world: a small generated building by default; --map runs a floor plan
// (e.g. hospital_section for the README's screenshot, with --hold-until-m2 300).
let world = args.map ? ['--map', args.map] : ['--generate-building', '5', '--seed', '3'];
const view3d = Boolean(args.view3d && args.view3d !== '0');
const rgbd = args.rgbd === undefined || args.rgbd === 'off' ? null
  : args.rgbd === 'on' ? { rate_hz: 2, width: 160, height: 120 } : JSON.parse(args.rgbd);
if (view3d && !rgbd) {
  console.error('--view3d needs --rgbd (the 3D map is built from the robots\' RGB-D keyframes)');
  process.exit(2);
}
// The 3D view's checks: points shown, and the share of the canvas they change.
const MIN_POINTS_3D = 2000;
const MIN_SHARE_3D = 0.02;
const holdUntilM2 = Number(args['hold-until-m2'] ?? 0);

const chromium = loadChromium();

fs.mkdirSync(out, { recursive: true });
try {
  fs.rmSync(path.join(caseDir, 'latest'), { force: true });
  fs.symlinkSync(runStamp, path.join(caseDir, 'latest'));
} catch {
  // Only a convenience: the stamped folder is the record.
}
// The test's own log goes to the console and to OUT/test.log, with the time
// since the test started: a failure's timeline is in the run's folder.
const testLog = fs.createWriteStream(path.join(out, 'test.log'));
const t0Test = Date.now();
const stamp = () => `[${new Date().toISOString().slice(11, 19)} +${((Date.now() - t0Test) / 1000).toFixed(1)}s]`;
const log = (...m) => {
  console.log(stamp(), ...m);
  testLog.write(`${stamp()} ${m.join(' ')}\n`);
};
const logError = (m) => {
  console.error(m);
  testLog.write(`${m}\n`);
};
log(`run ${runStamp}: artifacts in ${out}`);

// --- the mission, with the ground station, waiting for the operator ---
const missionOut = path.join(out, 'mission');
if (rgbd) {
  // RGB-D is a scenario key: the same world as without it, written as a scenario file.
  const scenario = args.map ? { map: path.resolve(args.map) } : { building: { rooms: 5, seed: 3 }, seed: 3 };
  scenario.robots = Number(robots);
  scenario.rgbd = rgbd;
  const scenarioPath = path.join(out, 'scenario_rgbd.json');
  fs.writeFileSync(scenarioPath, JSON.stringify(scenario, null, 2));
  world = ['--scenario', scenarioPath];
}
const mission = spawnMission(bin, [
  ...world, '--robots', robots, '--time-limit', '1800',
  '--operator', '--gcs-port', '0', '--domain', domain, '--out', missionOut,
]);

let browser;
let browserPage = null;
const consoleErrors = [];
let failed = false;
try {
  const { url, token } = await mission.dashboard();
  log(`dashboard at ${url}`);

  // WebGL (the 3D view) without a GPU: ANGLE on SwiftShader (docs/operations.md).
  browser = await launchChromium(chromium, { extraArgs: WEBGL_FLAGS });
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 }, acceptDownloads: true });
  const page = await context.newPage();
  browserPage = page;
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  // What a browser-side failure leaves: in the run's test.log.
  page.on('crash', () => log('the page crashed'));
  browser.on('disconnected', () => log('the browser disconnected'));

  // Login.
  await page.goto(url);
  // A wrong token: wait for the station's answer (the form's message leaves
  // "Checking…"), not for a fixed time, then check that it was refused.
  await page.fill('#login-token', 'not-the-token');
  await page.click('#login-submit');
  const refusal = await until('the answer to a wrong token', async () => {
    const text = (await page.textContent('#login-message'))?.trim() ?? '';
    const enabled = await page.locator('#login-submit').isEnabled();
    return enabled && text !== '' && !text.startsWith('Checking') && text;
  }, 60000);
  if (await page.locator('#map-canvas').isVisible()) throw new Error('a wrong token was accepted');
  log(`wrong token refused: "${refusal}"`);
  await page.fill('#login-token', token);
  await page.click('#login-submit');
  await page.waitForSelector('#map-canvas', { state: 'visible', timeout: 15000 });
  await until(`${robots} robots in the fleet panel`, async () => (await page.locator('#fleet-panel [data-robot-id]').count()) === Number(robots), 60000);
  await until('the live connection', async () => (await page.textContent('#connection-state'))?.includes('connected'), 20000);
  await page.screenshot({ path: path.join(out, '1_ready.png') });
  if (view3d) {
    // Before any mission the 3D view says so as text; it is not an error. The
    // outcome is awaited: a passing error (the view retries, e.g. a WebGL
    // context that SwiftShader could not create on a starved machine) is
    // logged; one that stays is a failure.
    await page.click('#view-3d');
    const errorsSeen = [];
    const state = await until('the 3D view to settle (empty or ready)', async () => {
      const s = await page.evaluate(() => window.__cartomatic.map3dState);
      if (s === 'error') {
        const text = await page.textContent('#map3d-status');
        if (errorsSeen.at(-1) !== text) errorsSeen.push(text);
      }
      return (s === 'empty' || s === 'ready') && s;
    }, 60000).catch(async (e) => {
      throw new Error(`3D view before the mission: ${e.message}; status "${await page.textContent('#map3d-status')}"`);
    });
    if (errorsSeen.length) log(`3D view before the mission: passing errors ${JSON.stringify(errorsSeen)}`);
    log(`3D view before the mission: ${state} ("${await page.textContent('#map3d-status')}")`);
    await page.click('#view-2d');
  }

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
  if (view3d) await check3dView(page);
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
  if (view3d) await checkMap3dDownload(page, missionId);
  else if (!rgbd) await checkNoRgbd(page, missionId);
  await page.screenshot({ path: path.join(out, '3_after.png') });
  if (consoleErrors.length) log(`browser console errors (not fatal): ${consoleErrors.slice(0, 5).join(' | ')}`);
  log('PASS');
} catch (e) {
  failed = true;
  logError(`${stamp()} FAIL: ${e.stack ?? e}`);
  logError(`--- cartomatic mission output (tail) ---\n${mission.tail()}`);
  if (consoleErrors.length) logError(`browser console errors: ${consoleErrors.slice(0, 10).join(' | ')}`);
  if (browserPage) await browserPage.screenshot({ path: path.join(out, 'fail.png') }).catch(() => {});
} finally {
  if (browser) await browser.close().catch(() => {});
  const exit = await mission.stop();
  log(`cartomatic mission exited: ${JSON.stringify(exit)}`);
  fs.writeFileSync(path.join(out, 'mission.log'), mission.log());
  await new Promise((r) => testLog.end(r));
}
process.exit(failed ? 1 : 0);

/** Opens the 3D view during the mission: it shows the station's points, draws them, and refreshes. */
async function check3dView(page) {
  const t0 = Date.now();
  await page.click('#view-3d');
  const hook = () => page.evaluate(() => ({
    state: window.__cartomatic.map3dState, points: window.__cartomatic.map3dPoints,
    loads: window.__cartomatic.map3dLoads, renders: window.__cartomatic.map3dRenders,
  }));
  const first = await until(`the 3D view to show >= ${MIN_POINTS_3D} points`, async () => {
    const h = await hook();
    if (h.state === 'error') throw new Error(`3D view: ${await page.textContent('#map3d-status')}`);
    return h.state === 'ready' && h.points >= MIN_POINTS_3D && h;
  }, 300000).catch(async (e) => {
    throw new Error(`${e.message}; status "${await page.textContent('#map3d-status')}"`);
  });
  log(`3D view: ${first.points} points after ${((Date.now() - t0) / 1000).toFixed(1)} s (load ${first.loads})`);
  const attr = Number(await page.getAttribute('#map3d-pane', 'data-points'));
  if (attr !== first.points) throw new Error(`#map3d-pane data-points ${attr} != the hook's ${first.points}`);
  // It refreshes while the mission runs: more loads, and the map grows.
  const later = await until('the 3D map to grow on a later refresh', async () => {
    const h = await hook();
    return h.loads >= first.loads + 2 && h.points > first.points && h;
  }, 240000);
  log(`3D view: ${later.points} points at load ${later.loads}, ${later.renders} frames drawn`);
  const share = await pointsShare(page);
  log(`3D view: the points change ${(100 * share).toFixed(1)} % of the canvas`);
  if (share < MIN_SHARE_3D) throw new Error(`the 3D map's points change ${(100 * share).toFixed(1)} % of the canvas (< ${100 * MIN_SHARE_3D} %)`);
  await page.screenshot({ path: path.join(out, '2b_view3d.png') });
  // The click waits for the page's main thread, which a software-rendered (SwiftShader) draw
  // of ~50k points can hold for seconds on a loaded machine: a cap of 120 s, not a timing
  // assertion (30 s ran out once at load 23, 2026-12-21).
  await page.click('#view-2d', { timeout: 120000 });
}


/**
 * Issue 14 §4, a mission without RGB-D: the missions list shows "3D PLY" disabled with the
 * reason (no link to a 404), and the 3D view says the mission has no 3D map.
 */
async function checkNoRgbd(page, missionId) {
  const item = `#missions-list [data-mission-id="${missionId}"]`;
  const disabled = page.locator(`${item} span.dl.disabled[data-download="map3d.ply"]`);
  await until('the disabled 3D PLY entry', async () => (await disabled.count()) > 0, 30000);
  if ((await page.locator(`${item} a[data-download="map3d.ply"]`).count()) !== 0) {
    throw new Error('a mission without RGB-D still offers a map3d.ply link');
  }
  const title = await disabled.first().getAttribute('title');
  if (!/RGB-D/.test(title ?? '')) throw new Error(`the disabled 3D PLY entry gives no reason: ${JSON.stringify(title)}`);
  log(`3D PLY disabled: "${await disabled.first().textContent()}" — ${title}`);
  await page.click('#view-3d');
  let status = '';
  await until('the 3D view to say there is no RGB-D', async () => {
    status = (await page.textContent('#map3d-status')) ?? '';
    return (await page.evaluate(() => window.__cartomatic.map3dState)) === 'empty' && /RGB-D/.test(status);
  }, 60000);
  log(`3D view without RGB-D: "${status}"`);
  await page.screenshot({ path: path.join(out, '3a_no_rgbd.png') });
  await page.click('#view-2d');
}

/** After the mission: the missions list offers map3d.ply, and it is a binary PLY of coloured points. */
async function checkMap3dDownload(page, missionId) {
  const link = page.locator(`#missions-list [data-mission-id="${missionId}"] a[data-download="map3d.ply"]`);
  await until('the map3d.ply link', async () => (await link.count()) > 0, 15000);
  const href = await link.first().getAttribute('href');
  const bytes = Buffer.from(await page.evaluate(async (url) => {
    const r = await fetch(url);
    if (!r.ok) throw new Error(`GET ${url}: ${r.status}`);
    return Array.from(new Uint8Array(await r.arrayBuffer()));
  }, href));
  const end = bytes.indexOf('end_header\n');
  if (end < 0) throw new Error('map3d.ply has no end_header');
  const header = bytes.subarray(0, end).toString('latin1');
  const vertices = Number(header.match(/element vertex (\d+)/)?.[1] ?? -1);
  for (const want of ['format binary_little_endian 1.0', 'property float x', 'property float y', 'property float z',
    'property uchar red', 'property uchar green', 'property uchar blue']) {
    if (!header.includes(want)) throw new Error(`map3d.ply header lacks "${want}": ${JSON.stringify(header)}`);
  }
  if (vertices < MIN_POINTS_3D) throw new Error(`map3d.ply has ${vertices} vertices (< ${MIN_POINTS_3D})`);
  log(`map3d.ply: ${vertices} points, ${bytes.length} bytes`);
}
