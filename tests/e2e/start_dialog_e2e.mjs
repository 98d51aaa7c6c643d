// Issue 17 §6: the dashboard's start dialog in a real headless Chromium (Debian's
// /usr/bin/chromium driven by playwright-core) against the real processes. `cartomatic mission
// --operator` starts gcs-server, the simulator and 3 minirex-node processes on DDS; the test logs
// in, opens the start dialog, sees the floor plan drawn, clicks a free point far from the robots
// and drags for a heading of 90°, places the robots, waits for "placed" (Start disabled while
// placing), then starts the mission from the UI. The mission (aborted after 15 s) must begin at the
// placed starts: each robot's true trajectory (the simulator's) starts there. Screenshots in --out.
//
//   node tests/e2e/start_dialog_e2e.mjs --bin BUILD/bin --out DIR [--domain 109]
//
// Exit 0 = pass, 1 = fail, 77 = skipped (no chromium or no built dashboard).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { launchChromium, loadChromium, makeLog, parseArgs, root, spawnMission, until } from './e2e_util.mjs';

const args = parseArgs();
const bin = args.bin ?? path.join(root, 'build', 'bin');
const out = path.resolve(args.out ?? path.join(os.tmpdir(), 'start_dialog_e2e'));
const domain = args.domain ?? '109';
const HEADING = Math.PI / 2; // The drag: straight up on the plan.
const chromium = loadChromium();

fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });
const log = makeLog();
const missionOut = path.join(out, 'mission');
const mission = spawnMission(bin, [
  '--generate-building', '5', '--seed', '3', '--robots', '3', '--time-limit', '600',
  '--abort-after', '15',
  '--operator', '--gcs-port', '0', '--domain', domain, '--out', missionOut,
]);

let browser;
let page = null;
let failed = false;
let exited = null;
try {
  const { url, token } = await mission.dashboard();
  log(`dashboard at ${url}`);
  browser = await launchChromium(chromium);
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  page = await context.newPage();
  await page.goto(url);
  await page.fill('#login-token', token);
  await page.click('#login-submit');
  await page.waitForSelector('#map-canvas', { state: 'visible', timeout: 15000 });
  await until('3 robots in the fleet panel', async () => (await page.locator('#fleet-panel [data-robot-id]').count()) === 3, 60000);
  const fleet = () => page.evaluate(async () => (await fetch('/api/v1/fleet')).json());
  const before = (await fleet()).robots.map((r) => [r.x, r.y]);

  // The dialog shows the floor plan.
  await page.click('#place-start');
  await page.waitForSelector('#place-dialog', { state: 'visible', timeout: 5000 });
  const status = await page.evaluate(async () => (await fetch('/api/v1/placement')).json());
  const plan = status.floor_plan;
  if (!plan) throw new Error(`the station has no floor plan: ${JSON.stringify(status)}`);
  await until('the floor plan on the dialog canvas', () => page.evaluate(() => {
    const c = document.querySelector('#place-canvas');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let light = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 200 && d[i + 1] > 200 && d[i + 2] > 200) ++light;
    return light > 0.05 * c.width * c.height; // Free space is drawn white.
  }), 30000);

  // A free point far from the robots with room around it, found on the plan's own PNG.
  const target = await page.evaluate(async ({ plan, before }) => {
    const img = await createImageBitmap(await (await fetch('/api/v1/floor_plan.png')).blob());
    const c = new OffscreenCanvas(img.width, img.height);
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const px = ctx.getImageData(0, 0, img.width, img.height).data;
    const free = (i, j) => i >= 0 && j >= 0 && i < img.width && j < img.height && px[4 * (j * img.width + i)] === 254;
    // The first point (scan order) 5 m from every robot whose surroundings up to 0.7 m are
    // free, sampled on rings (cheap enough for a loaded machine).
    const rMax = Math.ceil(0.7 / plan.resolution);
    const rings = [0.25, 0.5, 0.75, 1].map((f) => Math.max(1, Math.round(f * rMax)));
    for (let j = 0; j < img.height; j += 5) {
      for (let i = 0; i < img.width; i += 5) {
        if (!free(i, j)) continue;
        const x = plan.origin[0] + (i + 0.5) * plan.resolution;
        const y = plan.origin[1] + (img.height - j - 0.5) * plan.resolution;
        if (before.some(([bx, by]) => Math.hypot(x - bx, y - by) < 5)) continue;
        const clear = rings.every((r) => [...Array(16).keys()].every((k) => {
          const a = (k / 16) * 2 * Math.PI;
          return free(Math.round(i + r * Math.cos(a)), Math.round(j + r * Math.sin(a)));
        }));
        if (clear) return { r: rMax, i, j, x, y };
      }
    }
    return null;
  }, { plan, before });
  if (!target || target.r * plan.resolution < 0.6) throw new Error(`no open point away from the robots: ${JSON.stringify(target)}`);
  log(`target (${target.x.toFixed(2)}, ${target.y.toFixed(2)}), ${(target.r * plan.resolution).toFixed(2)} m clear`);

  // Click it on the dialog's canvas and drag up for the heading.
  const box = await page.locator('#place-canvas').boundingBox();
  const cw = 560, ch = 360;
  const s = Math.min(cw / plan.width, ch / plan.height);
  const ox = (cw - plan.width * s) / 2, oy = (ch - plan.height * s) / 2;
  const cx = box.x + ((ox + (target.i + 0.5) * s) * box.width) / cw;
  const cy = box.y + ((oy + (target.j + 0.5) * s) * box.height) / ch;
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx, cy - 20, { steps: 4 });
  await page.mouse.move(cx, cy - 40, { steps: 4 });
  await page.mouse.up();
  const picked = { x: Number(await page.inputValue('#place-x')), y: Number(await page.inputValue('#place-y')), heading: Number(await page.inputValue('#place-heading')) };
  log(`picked ${JSON.stringify(picked)}`);
  if (Math.hypot(picked.x - target.x, picked.y - target.y) > 3 * plan.resolution / s + 0.1) {
    throw new Error(`the click picked (${picked.x}, ${picked.y}), not the target`);
  }
  if (Math.abs(picked.heading - 90) > 2) throw new Error(`the drag gave a heading of ${picked.heading}°, not 90°`);
  await page.screenshot({ path: path.join(out, '1_picked.png') });

  await page.click('#place-submit');
  await until('placing', async () => (await page.getAttribute('#place-status', 'data-state')) === 'placing', 15000);
  // Start stays disabled until the robots are placed (the station refuses it meanwhile too).
  const startDisabled = await until('Start disabled while placing', async () =>
    (await page.locator('#start-mission').isDisabled()) &&
    (await page.getAttribute('#place-status', 'data-state')) === 'placing', 10000).catch(() => false);
  log(`placing; Start disabled: ${startDisabled}`);
  const final = await until('placed (or refused)', async () => {
    const st = await page.getAttribute('#place-status', 'data-state');
    return (st === 'placed' || st === 'error') && st;
  }, 240000, 500);
  const text = await page.textContent('#place-status');
  log(`outcome: ${final}: ${text}`);
  await page.screenshot({ path: path.join(out, '2_placed.png') });
  if (final !== 'placed') throw new Error(`not placed: ${text}`);
  const placement = (await fleet()).placement;
  if (placement?.state !== 'placed' || placement.starts.length !== 3) throw new Error(`placement: ${JSON.stringify(placement)}`);
  for (const [x, y, th] of placement.starts) {
    if (Math.hypot(x - picked.x, y - picked.y) > 1.5) throw new Error(`a start at (${x}, ${y}) is far from the pick`);
    if (Math.abs(th - HEADING) > 0.02) throw new Error(`a start faces ${th} rad, not ${HEADING}`);
  }
  if (!startDisabled) throw new Error('Start was enabled while the robots were being placed');

  // Start from the UI.
  await page.click('#place-close');
  await until('Start enabled', async () => page.locator('#start-mission').isEnabled(), 30000);
  await page.fill('#start-robots', '3');
  await page.click('#start-mission');
  await page.waitForSelector('#confirm-dialog', { state: 'visible', timeout: 5000 });
  await page.click('#confirm-ok');
  await until('the mission to run', async () => /running|finished/i.test(await page.textContent('#mission-state')), 30000);
  log('mission running');
  await page.screenshot({ path: path.join(out, '3_running.png') });
  // --operator keeps the dashboard up after the mission: Ctrl-C then.
  await until('the mission to end', () => /The dashboard stays up/.test(mission.log()), 300000, 500);
  mission.interrupt();
  exited = await Promise.race([mission.exited, new Promise((r) => setTimeout(() => r(null), 120000))]);
  if (!exited) throw new Error('cartomatic mission did not stop within 120 s of Ctrl-C');
  log(`cartomatic mission exited: ${JSON.stringify(exited)}`);
  const summary = JSON.parse(fs.readFileSync(path.join(missionOut, 'summary.json'), 'utf8'));
  if (summary.outcome !== 'aborted') throw new Error(`outcome ${summary.outcome} (--abort-after 15)`);
  // The simulator ran the placed starts: each robot's first true pose.
  placement.starts.forEach(([x, y], r) => {
    const first = fs.readFileSync(path.join(missionOut, 'trajectories', `robot_${r}_truth.txt`), 'utf8')
      .split('\n').find((l) => l.trim() !== '' && !l.startsWith('#'));
    const [t, tx, ty] = first.trim().split(/\s+/).map(Number);
    if (t > 0.5 || Math.hypot(tx - x, ty - y) > 0.05) {
      throw new Error(`robot ${r} started at (${tx}, ${ty}) at t = ${t}, not at its placed start (${x}, ${y})`);
    }
  });
  log('PASS');
} catch (e) {
  failed = true;
  console.error(`FAIL: ${e.stack ?? e}`);
  console.error(`--- cartomatic mission output (tail) ---\n${mission.tail()}`);
  if (page) await page.screenshot({ path: path.join(out, 'fail.png') }).catch(() => {});
} finally {
  if (browser) await browser.close().catch(() => {});
  if (!exited) await mission.stop();
  fs.writeFileSync(path.join(out, 'mission.log'), mission.log());
}
process.exit(failed ? 1 : 0);
