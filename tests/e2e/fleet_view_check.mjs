// Checks a running mission's dashboard in a real headless Chromium (issue 17
// §4: `deploy/demo.sh --robots 20` shows every robot): logs in with the
// operator token, waits until the fleet panel lists N robots, checks that each
// has a colour of its own, that the station lists them all and that the start
// form offers the whole fleet, and keeps a screenshot. It drives no mission itself: point it at one that runs, e.g.
//
//   deploy/demo.sh --robots 20 --headless --port 8432 --domain 132 &
//   node tests/e2e/fleet_view_check.mjs --url http://127.0.0.1:8432/ \
//        --token-file out/demo/gcs/token --robots 20 --out /tmp/fleet20
//
// Exit 0 = every check held, 1 = one failed (named), 77 = skipped (no Chromium
// or no built dashboard).
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium, loadChromium, parseArgs, until } from './e2e_util.mjs';

const args = parseArgs();
const robots = Number(args.robots ?? 0);
if (!args.url || !(robots >= 1) || !(args.token || args['token-file'])) {
  console.error('usage: fleet_view_check.mjs --url URL (--token T | --token-file F) --robots N [--out DIR] [--timeout-s S]');
  process.exit(2);
}
const token = args.token ?? fs.readFileSync(args['token-file'], 'utf8').trim();
const out = path.resolve(args.out ?? 'fleet_view_check_out');
const timeoutMs = 1000 * Number(args['timeout-s'] ?? 120);
fs.mkdirSync(out, { recursive: true });
const log = (...m) => console.log(`[fleet_view_check +${((Date.now() - t0) / 1000).toFixed(1)}s]`, ...m);
const t0 = Date.now();

const chromium = loadChromium({ needDashboard: false });
const browser = await launchChromium(chromium);
let failure = null;
try {
  const page = await (await browser.newContext({ viewport: { width: 1440, height: 1000 } })).newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(args.url);
  await page.fill('#login-token', token);
  await page.click('#login-submit');
  await until('the map after the login', () => page.locator('#map-canvas').isVisible(), 30000);
  const rows = page.locator('#fleet-panel [data-robot-id]');
  await until(`${robots} robots in the fleet panel`, async () => (await rows.count()) === robots, timeoutMs);
  const ids = await rows.evaluateAll((els) => els.map((e) => Number(e.getAttribute('data-robot-id'))));
  const colours = await page.locator('#fleet-panel [data-robot-id] .swatch')
    .evaluateAll((els) => els.map((e) => getComputedStyle(e).backgroundColor));
  const modes = await page.locator('#fleet-panel [data-robot-id] [data-field="mode"]').allTextContents();
  log(`fleet panel: ${ids.length} robots (${ids.join(' ')}), modes: ${modes.join(' ')}`);
  const distinct = new Set(colours).size;
  log(`${distinct} distinct colours among ${colours.length} swatches`);
  const expected = [...Array(robots).keys()].join(' ');
  if ([...ids].sort((a, b) => a - b).join(' ') !== expected) {
    failure = `the fleet panel lists robots ${ids.join(' ')}, not 0..${robots - 1}`;
  } else if (distinct !== robots) {
    failure = `${distinct} distinct robot colours for ${robots} robots`;
  }
  // The start form offers the whole fleet (it was capped at 16 robots).
  const offered = Number(await page.locator('#start-robots').getAttribute('max'));
  const suggested = Number(await page.locator('#start-robots').inputValue());
  log(`start form: robots max ${offered}, suggested ${suggested}`);
  if (!failure && (offered < robots || suggested !== robots)) {
    failure = `the start form offers ${offered} robots (suggests ${suggested}) for a fleet of ${robots}`;
  }
  // The live map draws tiles: the station's tile frames reached the page.
  const fleet = await page.evaluate(async () => (await fetch('/api/v1/fleet')).json());
  const explored = fleet.mission?.explored_m2 ?? 0;
  log(`station: mission ${fleet.mission?.id ?? '-'}, ${explored.toFixed?.(1) ?? explored} m² explored, ${fleet.robots?.length ?? 0} robots`);
  if (!failure && (fleet.robots?.length ?? 0) !== robots) {
    failure = `/api/v1/fleet lists ${fleet.robots?.length ?? 0} robots, not ${robots}`;
  }
  await page.screenshot({ path: path.join(out, `dashboard_${robots}_robots.png`) });
  log(`screenshot ${path.join(out, `dashboard_${robots}_robots.png`)}`);
  if (!failure && errors.length > 0) failure = `page errors: ${errors.join('; ')}`;
} catch (e) {
  failure = e.message;
} finally {
  await browser.close();
}
if (failure) {
  console.error(`FAIL: ${failure}`);
  process.exit(1);
}
log('PASS');
