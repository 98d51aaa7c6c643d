// Wires the dashboard: session → live connection → stores → panels and map.
import './style.css';
import { AlertsPanel, Toasts } from './alerts';
import { api, describeError } from './api';
import { initConfirm } from './confirm';
import { ConnectionIndicator, LiveConnection } from './connection';
import { CoveragePlot } from './coverage_plot';
import { byId } from './dom';
import { FleetPanel } from './fleet_panel';
import { ensureSession, logout } from './login';
import { MapView, type MapScene, type RobotMarker } from './map_view';
import { SemanticLayers } from './semantic_layers'; // Issue 15 §4.
import { MissionControls } from './mission_controls';
import { MissionsList } from './missions';
import { ObjectsPanel } from './objects';
import { Replay } from './replay';
import { TileStore } from './tile_store';
import { TrailStore } from './trails';
import type { Fleet, Mission, Point, ServerMessage, TileFrame } from './types';
import { View3d, type View3dState } from './view3d';
import { StoreBanner } from './store_banner'; // Issue 18 §7.
import { StartDialog } from './start_dialog'; // Issue 17 §6.

/** Read-only counters for the end-to-end test (tests/), updated live. */
interface DebugHook {
  readonly tilesReceived: number;
  readonly maxTileVersion: number;
  readonly fleetFrames: number;
  readonly knownCells: number;
  /** The 3D view (view3d.ts): its state, points shown, loads of map3d.ply, frames drawn. */
  readonly map3dState: View3dState;
  readonly map3dPoints: number;
  readonly map3dLoads: number;
  readonly map3dRenders: number;
  /** Draws the 3D scene now and returns the draw's wall time in ms (null before it exists). */
  map3dRenderNow(): number | null;
  /** The objects (objects.ts, issue 16): shown, polls answered, crops loaded, the selection. */
  readonly objectsShown: number;
  readonly objectsPolls: number;
  readonly objectCropsLoaded: number;
  readonly objectSelected: number | null;
  /** The semantic layers (semantic_layers.ts, issue 15 §4): what is loaded, where a point is drawn. */
  readonly semanticSpaces: number;
  readonly semanticWalls: number;
  semanticToScreen(x: number, y: number): [number, number] | null;
}
declare global {
  interface Window {
    __cartomatic: DebugHook;
  }
}

async function main(): Promise<void> {
  initConfirm();
  const toasts = new Toasts(byId('toasts'));
  const notify = (severity: 'info' | 'warning' | 'error', message: string) =>
    toasts.show(severity, message);

  await ensureSession();
  byId('app').hidden = false;
  byId('logout').addEventListener('click', () => void logout());

  // ---- live state ----
  const tiles = new TileStore();
  const trails = new TrailStore();
  const paths = new Map<number, Point[]>();
  const targets = new Map<number, Point>();
  const live: MapScene = { tiles, robots: [], trails, paths, targets, frontiers: [] };
  let missionId: number | null = null;
  let missionState: Mission['state'] | null = null;
  let selected: number | null = null;
  let replaying = false;
  let tilesReceived = 0;
  let fleetFrames = 0;
  let hellos = 0;
  let listUpdatedMs = 0;

  window.__cartomatic = Object.freeze({
    get tilesReceived() {
      return tilesReceived;
    },
    get maxTileVersion() {
      return tiles.maxVersion;
    },
    get fleetFrames() {
      return fleetFrames;
    },
    get knownCells() {
      return tiles.knownCells;
    },
    get map3dState() {
      return view3d.state;
    },
    get map3dPoints() {
      return view3d.points;
    },
    get map3dLoads() {
      return view3d.loads;
    },
    get map3dRenders() {
      return view3d.renders;
    },
    map3dRenderNow: () => view3d.renderNow(),
    get objectsShown() {
      return objects.objects.length;
    },
    get objectsPolls() {
      return objects.polls;
    },
    get objectCropsLoaded() {
      return objects.cropsLoaded;
    },
    get objectSelected() {
      return objects.selected;
    },
    get semanticSpaces() {
      return semantic.topology?.spaces.length ?? 0;
    },
    get semanticWalls() {
      return semantic.walls?.features.length ?? 0;
    },
    semanticToScreen: (x: number, y: number) => semantic.toScreen(x, y),
  });

  // ---- views ----
  const select = (id: number | null) => {
    selected = id;
    fleet.select(id);
    map.select(id);
    const r = map.scene.robots.find((m) => m.id === id);
    if (r) map.centreOn(r.x, r.y);
  };
  const map = new MapView(byId<HTMLCanvasElement>('map-canvas'), byId('map-pane'), live, {
    onRobotClick: (id) => select(id === selected ? null : id),
  });
  // Issue 15 §4: walls, rooms, doors and the graph over the map.
  const semantic = new SemanticLayers(byId('map-pane'), () => map.invalidate());
  map.addOverlay(semantic);
  const view3d = new View3d(byId('map-pane'));
  // Issue 16 §4: the objects on the map and in their panel.
  const objects = new ObjectsPanel(
    byId('objects-list'),
    byId('objects-summary'),
    byId('object-detail'),
    { centreOn: (x, y) => map.centreOn(x, y), invalidate: () => map.invalidate() },
  );
  map.addOverlay(objects);
  const fleet = new FleetPanel(byId('fleet-panel'), byId('fleet-summary'), {
    onSelect: select,
    notify,
  });
  const plot = new CoveragePlot(
    byId<HTMLCanvasElement>('coverage-plot'),
    byId('coverage-title'),
    byId('coverage-latest'),
  );
  const alerts = new AlertsPanel(
    byId('alerts'),
    byId('alert-counts'),
    byId<HTMLInputElement>('alerts-only'),
    toasts,
  );
  const controls = new MissionControls({
    notify,
    onMission: (m) => onMission(m, false),
  });
  const startDialog = new StartDialog({ notify, onPlacement: (p) => controls.setPlacement(p) }); // Issue 17 §6.
  const replay = new Replay({
    onScene: (scene) => {
      replaying = scene !== null;
      map.setScene(scene ?? live);
      if (!scene) missions.setReplaying(null);
    },
    onTime: (elapsed) => plot.setCursor(replay.mission?.id === missionId ? elapsed : null),
    notify,
  });
  const missions = new MissionsList(byId('missions-list'), {
    onReplay: (m) => {
      missions.setReplaying(m.id);
      void replay.begin(m);
    },
    notify,
  });
  byId('missions-refresh').addEventListener('click', () => void missions.refresh());
  const indicator = new ConnectionIndicator(byId('connection-state'));

  const redrawLive = () => {
    if (!replaying) map.invalidate();
  };

  // ---- history of the current mission (page load, reconnect) ----
  let historySeq = 0;
  async function loadHistory(m: Mission): Promise<void> {
    const seq = ++historySeq;
    const [traj, cov, ev] = await Promise.allSettled([
      api.trajectories(m.id),
      api.coverage(m.id),
      api.events(m.id),
    ]);
    if (seq !== historySeq || missionId !== m.id) return;
    if (traj.status === 'fulfilled') {
      trails.fill(traj.value);
      view3d.setLive(live.robots, trails);
    }
    if (cov.status === 'fulfilled') {
      const t0 = m.started_t ?? 0;
      for (const [t, m2, fraction] of cov.value.samples) plot.add({ elapsed: t - t0, m2, fraction });
    }
    if (ev.status === 'fulfilled') alerts.addHistory(ev.value.events);
    for (const r of [traj, cov, ev]) {
      if (r.status === 'rejected') console.warn('history:', describeError(r.reason));
    }
    redrawLive();
  }

  // ---- mission changes ----
  function onMission(m: Mission | null, fromHello: boolean): void {
    if (!m) return;
    if (missionId !== null && m.id < missionId) return; // stale
    const isNew = m.id !== missionId;
    if (isNew) {
      missionId = m.id;
      trails.clear();
      paths.clear();
      targets.clear();
      live.frontiers = [];
      plot.reset(m.time_limit_s);
      alerts.reset(m.started_t);
      if (tiles.mission !== m.id) {
        tiles.reset(m.id);
        // A hello already answers this subscription; otherwise follow the new mission.
        if (!fromHello) connection.resubscribe();
      }
      void loadHistory(m);
    } else if (fromHello && hellos > 1) {
      void loadHistory(m); // reconnected: fill what was missed
    }
    plot.setTimeLimit(m.time_limit_s);
    alerts.setMissionStart(m.started_t);
    controls.setMission(m);
    fleet.setMissionRunning(m.state === 'running');
    const now = performance.now();
    if (isNew || m.state !== missionState || now - listUpdatedMs > 2000) {
      // The list's figures follow the live mission every 2 s, state changes at once.
      listUpdatedMs = now;
      missions.upsert(m);
      if (missionState === 'running' && m.state !== 'running') void missions.refresh();
    }
    missionState = m.state;
    view3d.setMission(m.id, m.state);
    semantic.setMission(m.id, m.state); // Issue 15 §4.
    objects.setMission(m.id, m.state);
    redrawLive();
  }

  const storeBanner = new StoreBanner(byId('store-state')); // Issue 18 §7.
  function onFleet(f: Fleet): void {
    ++fleetFrames;
    storeBanner.update(f.store);
    if (f.mission) onMission(f.mission, false);
    fleet.update(f.robots);
    controls.setLiveRobots(fleet.liveCount);
    controls.setPlacement(f.placement ?? null);
    startDialog.update(f.placement ?? null, f.robots, f.mission?.state === 'running');
    const robots: RobotMarker[] = [];
    paths.clear();
    targets.clear();
    for (const r of f.robots) {
      robots.push({ id: r.id, x: r.x, y: r.y, theta: r.theta, alive: r.alive, mode: r.mode });
      if (r.path.length > 0) paths.set(r.id, r.path);
      if (r.target) targets.set(r.id, r.target);
    }
    live.robots = robots;
    if (f.mission?.state === 'running') trails.addFleet(f.t, f.robots);
    view3d.setLive(robots, trails);
    redrawLive();
  }

  function onMessage(msg: ServerMessage): void {
    switch (msg.type) {
      case 'hello':
        ++hellos;
        onMission(msg.mission, true);
        break;
      case 'fleet':
        onFleet(msg);
        break;
      case 'frontiers':
        live.frontiers = msg.points;
        redrawLive();
        break;
      case 'coverage':
        plot.add({ elapsed: msg.elapsed_s, m2: msg.explored_m2, fraction: msg.fraction });
        controls.setExplored(msg.explored_m2, msg.fraction);
        break;
      case 'event':
        alerts.add(msg.event);
        break;
      case 'mission':
        onMission(msg.mission, false);
        break;
      case 'pong':
        break;
      case 'error':
        console.warn('live: server error:', msg.message);
        break;
    }
  }

  function onTiles(frame: TileFrame): void {
    tilesReceived += frame.tiles.length;
    if (missionId !== null && frame.mission !== missionId) return; // a superseded subscription
    if (tiles.apply(frame) > 0) redrawLive();
  }

  const connection = new LiveConnection(
    {
      message: onMessage,
      tiles: onTiles,
      state: (state, detail) => {
        indicator.show(state, detail);
        if (state === 'unauthenticated') {
          notify('warning', 'Session expired: log in again.');
          void ensureSession().then(() => connection.start());
        }
      },
    },
    {
      subscription: () =>
        tiles.mission !== null
          ? { mission: tiles.mission, tilesSince: tiles.maxVersion }
          : missionId !== null
            ? { mission: missionId, tilesSince: 0 }
            : { tilesSince: 0 },
    },
  );

  // A first picture before the socket is up; the socket then takes over.
  try {
    const f = await api.fleet();
    onFleet(f);
    fleetFrames = 0;
  } catch (e) {
    console.warn('fleet:', describeError(e));
  }
  connection.start();
  void missions.refresh();
}

main().catch((e) => {
  console.error(e);
  document.body.textContent = `Dashboard failed to start: ${String(e)}`;
});
