// End-to-end test of the ground station's Foxglove WebSocket endpoint (issue
// 19 §1) with the npm package @foxglove/ws-protocol as a real client:
// `cartomatic mission --operator` runs gcs-server, the simulator and the
// robots on DDS; the test starts the mission through the REST API, connects
// to /foxglove with the token in the URL (what Foxglove's "Open connection"
// sends), subscribes to every channel, and checks the decoded messages
// against the fleet's state as GET /api/v1/fleet and the tiles route give it:
// poses, modes, planned paths, scans, map tiles. It also checks the
// refusals (no token, a foreign Origin, no subprotocol) and unsubscribe, the
// Origin passed with `cartomatic mission --allow-origin`, the scene channels
// (walls and rooms as foxglove.SceneUpdate, objects, the 3D map), and the
// mission.mcap export (every channel, counts, time ranges, events and
// commands against events.json). Time is budgeted in mission (simulated) seconds from the /fleet channel.
//
//   node tests/e2e/foxglove_e2e.mjs --bin BUILD/bin --out DIR [--domain 79]
//
// Exit 0 = pass, 1 = fail, 77 = skipped (client packages not installed).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { loadMcapLibraries, readMcap } from './mcap_readback.mjs';
import { api, connectFoxglove, loadClientLibraries, root, sleep, startMission, until, upgradeStatus } from './foxglove_client.mjs';

const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []));
const bin = args.bin ?? path.join(root, 'build', 'bin');
const out = path.resolve(args.out ?? path.join(os.tmpdir(), 'foxglove_e2e'));
const domain = args.domain ?? '79';
const ROBOTS = 2;
const MISSION_S = Number(args['mission-s'] ?? 60);  // Simulated seconds of mission watched.
const WALL_CAP_MS = 400000;                          // Only a guard against a hung mission.

try {
  loadClientLibraries();
} catch (e) {
  console.log(`SKIP: @foxglove/ws-protocol or ws not installed in web/node_modules (npm ci in web/): ${e.message}`);
  process.exit(77);
}
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });
const log = (s) => console.log(`[foxglove_e2e] ${s}`);
const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); };

// The Foxglove web app's origin, passed by cartomatic mission to gcs-server.
const ALLOWED_ORIGIN = 'https://app.foxglove.dev';
const mission = await startMission({ bin, domain, robots: ROBOTS, out: path.join(out, 'mission'),
  world: ['--generate-building', '5', '--seed', '3'], extra: ['--allow-origin', ALLOWED_ORIGIN] });
let exitCode = 1;
let fox;
try {
  const base = mission.url;
  const wsBase = base.replace(/^http/, 'ws') + '/foxglove';
  const { FoxgloveClient } = loadClientLibraries();
  const proto = [FoxgloveClient.SUPPORTED_SUBPROTOCOL];

  // --- refusals: the dashboard's authentication and Origin rule ---
  check(await upgradeStatus(wsBase, { protocols: proto }) === 401, 'no token: 401');
  check(await upgradeStatus(`${wsBase}?token=${'0'.repeat(32)}`, { protocols: proto }) === 401, 'wrong token: 401');
  check(await upgradeStatus(`${wsBase}?token=${mission.token}`, { protocols: proto, headers: { Origin: 'http://evil.example' } }) === 403,
    'foreign Origin: 403');
  check(await upgradeStatus(`${wsBase}?token=${mission.token}`, { protocols: proto, headers: { Origin: ALLOWED_ORIGIN } }) === 101,
    `cartomatic mission --allow-origin ${ALLOWED_ORIGIN}: that Origin is accepted`);
  check(await upgradeStatus(`${wsBase}?token=${mission.token}`, { protocols: ['chat'] }) === 400, 'no foxglove subprotocol: 400');
  check(await upgradeStatus(wsBase, { protocols: proto, headers: { Authorization: `Bearer ${mission.token}` } }) === 101,
    'bearer token header: accepted');

  // --- the mission ---
  const started = await api(base, mission.token, 'POST', '/api/v1/missions', { robots: ROBOTS });
  const missionId = started.id;
  log(`mission ${missionId} started`);

  const byTopic = new Map();  // topic -> [{value, bytes, at}]
  fox = await connectFoxglove(`${wsBase}?token=${mission.token}`, {
    onMessage: (topic, value, event) => {
      if (!byTopic.has(topic)) byTopic.set(topic, []);
      byTopic.get(topic).push({ value, bytes: event.data.byteLength, at: Date.now() });
    },
  });
  check(fox.ws.protocol === 'foxglove.websocket.v1', `subprotocol negotiated (${fox.ws.protocol})`);
  check(fox.serverInfo?.name === 'cartomatic-gcs', 'serverInfo names the station');
  const latest = (topic) => byTopic.get(topic)?.at(-1)?.value;
  const missionT = () => latest('/fleet')?.t ?? 0;
  const wallStart = Date.now();
  await until(`${MISSION_S} s of mission`, () => missionT() >= MISSION_S || Date.now() - wallStart > WALL_CAP_MS, WALL_CAP_MS + 5000);
  check(missionT() >= MISSION_S, `mission ran ${missionT().toFixed(1)} s (simulated) while watched`);

  // --- channels and schemas ---
  const topics = [...fox.channels.values()].map((c) => c.topic);
  const schemaOf = new Map([...fox.channels.values()].map((c) => [c.topic, c.schemaName]));
  for (let r = 0; r < ROBOTS; ++r) {
    for (const [leaf, schema] of [['pose', 'foxglove.PoseInFrame'], ['path', 'foxglove.PosesInFrame'], ['state', 'cartomatic.RobotState'], ['scan', 'foxglove.LaserScan']]) {
      const topic = `/robot${r}/${leaf}`;
      check(schemaOf.get(topic) === schema && (byTopic.get(topic)?.length ?? 0) > 0,
        `${topic} advertised as ${schema} and received (${byTopic.get(topic)?.length ?? 0} messages)`);
    }
  }
  const tileTopics = topics.filter((t) => t.startsWith('/map/tile/'));
  check(tileTopics.length >= 4 && tileTopics.every((t) => schemaOf.get(t) === 'foxglove.Grid'), `${tileTopics.length} map tiles as foxglove.Grid channels`);
  check(fox.statuses.filter((s) => s.level === 2).length === 0, 'no error status from the server');

  // --- the 3D products (foxglove_scene.h): advertised from the start, sent when subscribed ---
  for (const [topic, schema] of [['/scene/walls', 'foxglove.SceneUpdate'], ['/scene/rooms', 'foxglove.SceneUpdate'],
    ['/scene/objects', 'foxglove.SceneUpdate'], ['/map3d', 'foxglove.PointCloud']]) {
    check(schemaOf.get(topic) === schema, `${topic} advertised as ${schema}`);
  }
  // Walls and rooms come from the 2D map (no RGB-D in this mission): wait for a
  // scene with entities, budgeted in mission time (the station computes them
  // at most every few seconds).
  const sceneWith = (topic) => (byTopic.get(topic) ?? []).map((m) => m.value).filter((v) => v.entities?.length > 0).at(-1);
  const sceneStart = missionT();
  await until('walls and rooms on the scene channels', () => (sceneWith('/scene/walls') && sceneWith('/scene/rooms')) ||
    missionT() - sceneStart > 60 || Date.now() - wallStart > WALL_CAP_MS, WALL_CAP_MS);
  const walls = sceneWith('/scene/walls');
  const wallTypes = new Set(['plaster', 'brick', 'glass', 'unknown']);
  check(walls && walls.deletions?.[0]?.type === 1 && walls.entities.every((e) => e.frame_id === 'map' && e.cubes.length === 1 &&
    e.cubes[0].size.x > 0 && e.cubes[0].size.z > 0 && wallTypes.has(e.metadata.find((m) => m.key === 'type')?.value)),
  `/scene/walls: ${walls?.entities.length ?? 0} walls as cubes in frame map, each with its type`);
  const rooms = sceneWith('/scene/rooms');
  check(rooms && rooms.entities.every((e) => e.lines[0]?.type === 1 && e.lines[0].points.length >= 3 && e.texts[0]?.text?.length > 0),
    `/scene/rooms: ${rooms?.entities.length ?? 0} spaces as outlines with labels`);
  if (rooms) {
    const topology = await api(base, mission.token, 'GET', `/api/v1/missions/${missionId}/topology.json`).catch(() => null);
    const labels = new Set((topology?.spaces ?? []).map((sp) => sp.label));
    const overlap = rooms.entities.filter((e) => labels.has(e.texts[0].text)).length;
    check(topology && overlap >= Math.min(labels.size, rooms.entities.length) / 2,
      `/scene/rooms labels match topology.json's spaces (${overlap} of ${rooms.entities.length} shown; ${labels.size} now)`);
  }

  // --- poses and modes against GET /api/v1/fleet ---
  let fleet = await api(base, mission.token, 'GET', '/api/v1/fleet');
  const poseMatches = (robot) => (byTopic.get(`/robot${robot.id}/pose`) ?? []).some(({ value: p }) => {
    const yaw = 2 * Math.atan2(p.pose.orientation.z, p.pose.orientation.w);
    const dTheta = Math.abs(Math.atan2(Math.sin(yaw - robot.theta), Math.cos(yaw - robot.theta)));
    return p.frame_id === 'map' && Math.hypot(p.pose.position.x - robot.x, p.pose.position.y - robot.y) < 0.002 && dTheta < 0.002;
  });
  const stateMatches = (robot) => (byTopic.get(`/robot${robot.id}/state`) ?? []).some(({ value: s }) => s.mode === robot.mode && s.id === robot.id);
  // Whatever the REST answer saw reaches the socket soon after; how soon depends on the
  // machine's load, so wait for it (capped) instead of for a fixed time. The REST fleet is
  // read again on each try: it answers the latest RobotState, and a fleet state (what the
  // Foxglove channels carry, at most --fleet-hz) can carry a newer one instead when a core
  // is late, so one REST sample may never be on the socket (seen at load 5, 2026-12-21).
  await until('the Foxglove poses and states of the REST fleet', async () => {
    if (fleet.robots.every((r) => poseMatches(r) && stateMatches(r))) return true;
    fleet = await api(base, mission.token, 'GET', '/api/v1/fleet');
    return fleet.robots.every((r) => poseMatches(r) && stateMatches(r));
  }, 30000).catch(() => {});
  for (const robot of fleet.robots) {
    check(poseMatches(robot), `robot ${robot.id}: a Foxglove pose equals the REST fleet's (${robot.x}, ${robot.y}, ${robot.theta})`);
    check(stateMatches(robot), `robot ${robot.id}: state channel reports mode ${robot.mode}`);
    const paths = (byTopic.get(`/robot${robot.id}/path`) ?? []).map((s) => s.value);
    check(paths.some((p) => p.poses.length >= 2), `robot ${robot.id}: a planned path of >= 2 poses`);
    // Every scan sits at the robot (its LIDAR mount is on the robot) and has returns.
    const scans = (byTopic.get(`/robot${robot.id}/scan`) ?? []).map((s) => s.value);
    const goodScans = scans.filter((s) => s.ranges.length > 100 && s.ranges.some((r) => r !== null && r > 0) && s.end_angle > s.start_angle);
    check(scans.length > 0 && goodScans.length === scans.length, `robot ${robot.id}: ${scans.length} laser scans with returns`);
  }

  // --- unsubscribe: no more /fleet messages ---
  const fleetSub = fox.subOfTopic.get('/fleet');
  fox.client.unsubscribe(fleetSub);
  // Frames already queued before the unsubscribe may still arrive: wait for 1 s of quiet
  // (capped), then require that nothing more comes.
  let quietCount = byTopic.get('/fleet').length, quietSince = Date.now();
  await until('/fleet to go quiet after the unsubscribe', () => {
    const n = byTopic.get('/fleet').length;
    if (n !== quietCount) { quietCount = n; quietSince = Date.now(); }
    return Date.now() - quietSince >= 1000;
  }, 30000).catch(() => {});
  const fleetCount = byTopic.get('/fleet').length;
  await sleep(1500);
  check(byTopic.get('/fleet').length === fleetCount, 'unsubscribe stops /fleet');

  // --- tiles against the tiles route, once the map stops changing ---
  // After the abort the station may still integrate keyframes that were in
  // flight (a loaded machine delays them by seconds), and each integration is
  // published to the socket after it reaches the store. So compare until the
  // two agree, or until the cap: the property is that the socket converges on
  // the store, not that it does so within a fixed wall-clock time.
  await api(base, mission.token, 'POST', `/api/v1/missions/${missionId}/abort`, {});
  const compareTiles = async () => {
    const frame = await api(base, mission.token, 'GET', `/api/v1/missions/${missionId}/tiles`);
    const view = new DataView(frame.buffer, frame.byteOffset, frame.byteLength);
    const count = view.getUint32(8, true);
    const result = { n: count, same: 0, present: 0, differing: [] };
    for (let k = 0; k < count; ++k) {
      const o = 16 + k * 4128;
      const tx = view.getInt32(o, true);
      const ty = view.getInt32(o + 4, true);
      const res = view.getFloat32(o + 16, true);
      const grid = latest(`/map/tile/${tx}_${ty}`);
      if (!grid) continue;
      ++result.present;
      const cells = Buffer.from(grid.data, 'base64');
      const placed = Math.abs(grid.pose.position.x - tx * 64 * res) < 1e-6 && Math.abs(grid.pose.position.y - ty * 64 * res) < 1e-6;
      if (placed && cells.length === 4096 && cells.equals(frame.subarray(o + 32, o + 32 + 4096))) ++result.same;
      else result.differing.push(`${tx}_${ty}`);
    }
    return result;
  };
  const SETTLE_CAP_MS = 60000;
  const settleStart = Date.now();
  let tiles = await compareTiles();
  while ((tiles.n === 0 || tiles.same < tiles.n) && Date.now() - settleStart < SETTLE_CAP_MS) {
    await sleep(1000);
    tiles = await compareTiles();
  }
  log(`tiles compared ${((Date.now() - settleStart) / 1000).toFixed(1)} s after the abort` +
      (tiles.differing.length ? `; still differing: ${tiles.differing.join(' ')} (socket readyState ${fox.ws.readyState})` : ''));
  const { n, same, present } = tiles;
  check(n > 0 && present === n, `every one of the ${n} REST tiles has a Foxglove tile channel with data (${present})`);
  check(n > 0 && same === n, `${same}/${n} Foxglove tiles equal the REST tiles cell for cell`);
  const tileMessages = tileTopics.flatMap((t) => byTopic.get(t) ?? []);
  const meanBytes = tileMessages.reduce((a, m) => a + m.bytes, 0) / Math.max(1, tileMessages.length);
  log(`map updates: ${tileMessages.length} tile messages, mean ${meanBytes.toFixed(0)} bytes each (the whole map would be ${n} tiles)`);
  check(meanBytes < 6500, 'a tile update is one tile (< 6.5 kB), not the whole map');

  // --- mission.mcap (issue 19 §2), read back with @mcap/core ---
  let mcapLibs = true;
  try { loadMcapLibraries(); } catch { mcapLibs = false; log('SKIP mission.mcap checks: @mcap/core or fzstd missing'); }
  if (mcapLibs) {
    const t0 = performance.now();
    const mcap = await api(base, mission.token, 'GET', `/api/v1/missions/${missionId}/mission.mcap`);
    const exportMs = performance.now() - t0;
    fs.writeFileSync(path.join(out, 'mission.mcap'), mcap);
    const bundle = await api(base, mission.token, 'GET', `/api/v1/missions/${missionId}/bundle.zip`);
    log(`mission.mcap: ${mcap.length} bytes in ${exportMs.toFixed(0)} ms (bundle.zip ${bundle.length} bytes)`);
    check(bundle.includes(Buffer.from(`mission-${missionId}/mission.mcap`)), 'bundle.zip holds mission.mcap');
    const read = await readMcap(new Uint8Array(mcap));
    check(read.problems.length === 0, `mission.mcap reads back consistently (${read.problems.join('; ') || 'indexes, statistics, CRCs'})`);
    const trajectories = await api(base, mission.token, 'GET', `/api/v1/missions/${missionId}/trajectories.json`);
    const events = await api(base, mission.token, 'GET', `/api/v1/missions/${missionId}/events.json`);
    for (let r = 0; r < ROBOTS; ++r) {
      const rows = trajectories.robots[String(r)] ?? [];
      const pose = read.channels.get(`/robot${r}/pose`);
      check(pose?.schema === 'foxglove.PoseInFrame' && pose.count === rows.length && rows.length > 10,
        `mission.mcap /robot${r}/pose: ${pose?.count} messages = ${rows.length} trajectory samples`);
      check(pose && Math.abs(Number(pose.start) / 1e9 - rows[0][0]) < 1e-6 && Math.abs(Number(pose.end) / 1e9 - rows.at(-1)[0]) < 1e-6,
        `mission.mcap /robot${r}/pose spans the trajectory's time range`);
      check((read.channels.get(`/robot${r}/scan`)?.count ?? 0) > 0, `mission.mcap /robot${r}/scan has scans`);
      check(read.channels.get(`/robot${r}/state`)?.count === rows.length, `mission.mcap /robot${r}/state: one per pose`);
    }
    const logged = (read.channels.get('/events')?.count ?? 0) + (read.channels.get('/commands')?.count ?? 0);
    check(logged === events.events.length && (read.channels.get('/commands')?.count ?? 0) > 0,
      `mission.mcap events + commands = ${logged}, events.json ${events.events.length}`);
    // Each log channel's count and time range against events.json's rows of its kind.
    for (const [topic, isCommand] of [['/commands', true], ['/events', false]]) {
      const rows = events.events.filter((e) => (e.kind === 'command') === isCommand).map((e) => e.t);
      const c = read.channels.get(topic);
      const spans = c && rows.length > 0 && Math.abs(Number(c.start) / 1e9 - Math.min(...rows)) < 1e-6 &&
        Math.abs(Number(c.end) / 1e9 - Math.max(...rows)) < 1e-6;
      check(c?.schema === 'foxglove.Log' && c.count === rows.length && spans,
        `mission.mcap ${topic}: ${c?.count} messages = ${rows.length} rows of events.json, same time range`);
    }
    // Every channel: messages, a time range inside the recording's.
    const [first, last] = [...read.channels.values()].reduce(([a, b], c) => [c.start < a ? c.start : a, c.end > b ? c.end : b],
      [BigInt(Number.MAX_SAFE_INTEGER) * 1000n, 0n]);
    const empty = [...read.channels].filter(([, c]) => !(c.count > 0 && c.start <= c.end)).map(([t]) => t);
    check(empty.length === 0 && first <= last, `mission.mcap: every one of ${read.channels.size} channels has messages ` +
      `and a time range (${Number(first) / 1e9}..${Number(last) / 1e9} s)${empty.length ? `; empty: ${empty.join(' ')}` : ''}`);
    const mcapTiles = [...read.channels.keys()].filter((t) => t.startsWith('/map/tile/'));
    check(mcapTiles.length === n, `mission.mcap has a channel per map tile (${mcapTiles.length} of ${n})`);
    check(read.channels.get('/mission')?.count === 1, 'mission.mcap /mission: the mission as it ended');
  }
  exitCode = failures.length === 0 ? 0 : 1;
} catch (e) {
  log(`FAIL ${e.stack ?? e}`);
  fs.writeFileSync(path.join(out, 'mission.log'), mission.log());
  exitCode = 1;
} finally {
  fox?.client.close();
  await mission.stop();
}
if (failures.length) log(`${failures.length} check(s) failed: ${failures.join('; ')}`);
log(exitCode === 0 ? 'PASS' : 'FAIL');
process.exit(exitCode);
