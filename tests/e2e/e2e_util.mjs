// What the browser tests and benchmarks share (tests/e2e/*.mjs,
// tests/bench/view3d_bench.mjs): their command line, the skip rule (exit 77
// when Chromium, playwright-core or the built dashboard is missing), one way
// to start Debian's Chromium headless with a fresh profile, polling for a
// state with a cap, a log with the time since the start, and the mission
// with its ground station (`cartomatic mission --operator`) that they drive.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
export const dist = path.join(root, 'web', 'dist');
export const chromiumPath = process.env.CHROMIUM ?? '/usr/bin/chromium';

// The flags every test starts Chromium with (docs/operations.md "Browser
// tests"); playwright's launch() gives each browser a fresh temporary profile.
export const CHROMIUM_FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
// WebGL (the 3D view) without a GPU: ANGLE on SwiftShader.
export const WEBGL_FLAGS = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'];

// `--name value` pairs of the command line as { name: value }.
export function parseArgs(argv = process.argv.slice(2)) {
  const args = {};
  for (let i = 0; i < argv.length; ++i) {
    if (argv[i].startsWith('--')) args[argv[i].slice(2)] = argv[i + 1];
  }
  return args;
}

// Ends the process as skipped (CTest's SKIP_RETURN_CODE 77) with the reason.
export function skip(why) {
  console.log(`SKIP: ${why}`);
  process.exit(77);
}

// playwright-core's chromium (from web/node_modules), or a skip naming what is
// missing. `needDashboard`: the test serves web/dist, so it must be built.
export function loadChromium({ needDashboard = true } = {}) {
  if (!fs.existsSync(chromiumPath)) skip(`no Chromium at ${chromiumPath} (apt-get install chromium)`);
  if (needDashboard && !fs.existsSync(path.join(dist, 'index.html'))) {
    skip('web/dist is not built (deploy/lib.sh carto_build_web)');
  }
  try {
    return createRequire(path.join(root, 'web', 'package.json'))('playwright-core').chromium;
  } catch {
    return skip('playwright-core is not installed in web/node_modules (npm ci in web/)');
  }
}

// Starts Chromium headless with CHROMIUM_FLAGS and `extraArgs`.
export function launchChromium(chromium, { extraArgs = [] } = {}) {
  return chromium.launch({ executablePath: chromiumPath, args: [...CHROMIUM_FLAGS, ...extraArgs] });
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Polls `fn` every `pollMs` until it returns something truthy (returned) or
// `timeoutMs` passes (an error naming what was awaited and the last value or
// exception). A cap, not a timing assertion: callers wait for a state.
export async function until(what, fn, timeoutMs, pollMs = 250) {
  const deadline = Date.now() + timeoutMs;
  let last;
  while (Date.now() < deadline) {
    try {
      last = await fn();
      if (last) return last;
    } catch (e) {
      last = e;
    }
    await sleep(pollMs);
  }
  throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what} (last: ${last})`);
}

// console.log with the wall time and the seconds since `t0`.
export function makeLog(t0 = Date.now()) {
  const stamp = () => `[${new Date().toISOString().slice(11, 19)} +${((Date.now() - t0) / 1000).toFixed(1)}s]`;
  const log = (...m) => console.log(stamp(), ...m);
  log.stamp = stamp;
  return log;
}

// Starts `cartomatic mission` with `args` (the caller's flags; `--operator
// --gcs-port 0` for a dashboard) and collects its output. `dashboard()` waits
// for the printed URL and operator token (180 s cap; the output is in the
// error); `interrupt()` sends SIGINT (Ctrl-C) and returns; `stop()` sends
// SIGINT, SIGKILL after 60 s, and resolves the exit ({code, signal});
// `exited` resolves when the process ends.
export function spawnMission(bin, args) {
  const child = spawn(path.join(bin, 'cartomatic'), ['mission', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  let text = '';
  child.stdout.on('data', (d) => { text += d; });
  child.stderr.on('data', (d) => { text += d; });
  let exit = null;
  const exited = new Promise((resolve) => child.on('exit', (code, signal) => {
    exit = { code, signal };
    resolve(exit);
  }));
  const log = () => text;
  const stop = async () => {
    if (exit) return exit;
    child.kill('SIGINT');
    const killer = setTimeout(() => child.kill('SIGKILL'), 60000);
    const result = await exited;
    clearTimeout(killer);
    return result;
  };
  const dashboard = async () => {
    try {
      const url = await until('the dashboard URL', () => text.match(/Dashboard: (http:\/\/[^\s]+)/)?.[1], 180000);
      const token = text.match(/Operator token: ([0-9a-f]+)/)[1];
      return { url, token };
    } catch (e) {
      throw new Error(`${e.message}\n--- cartomatic mission output ---\n${text}`);
    }
  };
  const tail = (lines = 30) => text.split('\n').slice(-lines).join('\n');
  const interrupt = () => child.kill('SIGINT');
  return { pid: child.pid, log, tail, exited, interrupt, stop, dashboard };
}
