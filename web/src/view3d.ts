// The map pane's 3D view: the 2D/3D switch, the view's toolbar and status, and the polling
// of the mission's coloured 3D map (`map3d.ply`, docs/api.md) while the view is open. The
// three.js scene (scene3d.ts) is imported on first open, so the dashboard's first bundle does
// not carry three.js. Fetches never overlap: the next one is scheduled when the last ends,
// every REFRESH_MS while the mission runs, once more when it ends. A 404 is "no 3D data yet",
// shown as text; any other failure is shown as an error.
import { api, describeError } from './api';
import { el, setText } from './dom';
import type { MissionState } from './types';
import type { Layer3d, Pose3dMarker, Scene3d } from './scene3d';
import type { TrailStore } from './trails';

const REFRESH_MS = 3000;
const TRAILS_MS = 1000; // trails are rebuilt at most this often while the view is open
const ROBOTS_MS = 250; // robot arrows move at most this often (fleet frames come at up to 50 Hz)

/** `data-state` of #map3d-pane. */
export type View3dState = 'closed' | 'loading' | 'empty' | 'ready' | 'error';

export class View3d {
  private readonly pane_: HTMLElement;
  private readonly canvas_: HTMLCanvasElement;
  private readonly status_: HTMLElement;
  private readonly info_: HTMLElement;
  private readonly tab2d_: HTMLButtonElement;
  private readonly tab3d_: HTMLButtonElement;
  private scene_: Scene3d | null = null;
  private scenePromise_: Promise<Scene3d> | null = null;
  private visible_ = false;
  private mission_: number | null = null;
  private missionState_: MissionState | null = null;
  private fetching_ = false;
  private again_ = false; // asked for a fetch while one was under way
  private timer_ = 0;
  private loadedMission_: number | null = null; // the mission the shown points belong to
  private lastPly_: Uint8Array | null = null;
  private etag_: string | null = null; // of the shown map3d.ply, when the server sends one
  private state_: View3dState = 'closed';
  private loads_ = 0;
  private points_ = 0;
  private robots_: readonly Pose3dMarker[] = [];
  private trails_: TrailStore | null = null;
  private trailsRevision_ = -1;
  private trailsMs_ = 0;
  private robotsMs_ = 0;

  constructor(container: HTMLElement) {
    const tab = (id: string, label: string, title: string) =>
      el('button', { id, type: 'button', class: 'tool', title }, label);
    this.tab2d_ = tab('view-2d', '2D', 'The occupancy map');
    this.tab3d_ = tab('view-3d', '3D', 'The coloured 3D map, trails and robots');
    this.tab2d_.classList.add('active');
    this.tab2d_.addEventListener('click', () => this.show(false));
    this.tab3d_.addEventListener('click', () => this.show(true));
    container.append(el('div', { class: 'view-tabs', role: 'tablist' }, this.tab2d_, this.tab3d_));

    this.canvas_ = el('canvas', { id: 'map3d-canvas' });
    this.status_ = el('div', { id: 'map3d-status', class: 'map3d-status', role: 'status' });
    this.info_ = el('div', { id: 'map3d-info', class: 'map-coords' });
    const btn = (id: string, label: string, title: string, onClick: () => void) => {
      const b = el('button', { id, type: 'button', class: 'tool', title }, label);
      b.addEventListener('click', onClick);
      return b;
    };
    const toggle = (layer: Layer3d, label: string) => {
      const input = el('input', { type: 'checkbox', 'data-layer3d': layer, checked: true });
      input.addEventListener('change', () => this.scene_?.setLayer(layer, input.checked));
      return el('label', { class: 'tool-check' }, input, label);
    };
    this.pane_ = el(
      'div',
      { id: 'map3d-pane', class: 'map3d-pane', hidden: true, 'data-state': 'closed' },
      this.canvas_,
      el(
        'div',
        { class: 'map-toolbar' },
        btn('map3d-reset', 'Reset view', 'Look at the whole map from the south', () =>
          this.scene_?.frame(true),
        ),
        btn('map3d-reload', 'Reload', 'Fetch the 3D map now', () => this.kick_()),
        el('span', { class: 'tool-sep' }),
        toggle('map', 'Map'),
        toggle('trails', 'Trails'),
        toggle('robots', 'Robots'),
        toggle('grid', 'Grid'),
      ),
      this.status_,
      this.info_,
    );
    container.append(this.pane_);
    new ResizeObserver(() => this.resize_()).observe(this.pane_);
    document.addEventListener('visibilitychange', () => this.kick_());
  }

  get visible(): boolean {
    return this.visible_;
  }
  get state(): View3dState {
    return this.state_;
  }
  /** Points of the shown 3D map. */
  get points(): number {
    return this.points_;
  }
  /** Successful loads of map3d.ply (with or without points). */
  get loads(): number {
    return this.loads_;
  }
  get renders(): number {
    return this.scene_?.renders ?? 0;
  }
  /** Draws the scene now; the draw's wall time in ms (null before the scene exists). */
  renderNow(): number | null {
    return this.scene_ ? this.scene_.renderNow() : null;
  }

  show(visible: boolean): void {
    if (visible === this.visible_) return;
    this.visible_ = visible;
    this.pane_.hidden = !visible;
    this.tab2d_.classList.toggle('active', !visible);
    this.tab3d_.classList.toggle('active', visible);
    if (!visible) {
      this.stopTimer_();
      return;
    }
    if (this.state_ === 'closed') this.setState_('loading', 'Loading the 3D view…');
    this.resize_();
    this.syncOverlays_(true);
    this.kick_();
  }

  /** The mission the view follows; its state decides whether the view keeps polling. */
  setMission(id: number | null, state: MissionState | null): void {
    const changed = id !== this.mission_;
    const ended = this.missionState_ === 'running' && state !== 'running';
    this.mission_ = id;
    this.missionState_ = state;
    if (changed) {
      this.lastPly_ = null;
      this.etag_ = null;
      this.trailsRevision_ = -1;
    }
    if (changed || ended) this.kick_(); // a new mission's map, or the final one
  }

  /** Live robots and trails; cheap to call at the fleet rate (used only while visible). */
  setLive(robots: readonly Pose3dMarker[], trails: TrailStore): void {
    this.robots_ = robots;
    this.trails_ = trails;
    if (this.visible_) this.syncOverlays_(false);
  }

  private syncOverlays_(force: boolean): void {
    const scene = this.scene_;
    if (!scene) return;
    const now = performance.now();
    if (force || now - this.robotsMs_ > ROBOTS_MS) {
      this.robotsMs_ = now;
      scene.setRobots(this.robots_);
    }
    const trails = this.trails_;
    const due = force || now - this.trailsMs_ > TRAILS_MS;
    if (trails && trails.revision !== this.trailsRevision_ && due) {
      this.trailsRevision_ = trails.revision;
      this.trailsMs_ = now;
      scene.setTrails(trails.entries());
    }
  }

  /** Fetches now, or right after the fetch under way (its answer may predate the reason). */
  private kick_(): void {
    this.stopTimer_();
    if (this.fetching_) this.again_ = true;
    else void this.fetch_();
  }

  private stopTimer_(): void {
    if (this.timer_) clearTimeout(this.timer_);
    this.timer_ = 0;
  }

  private wanted_(): boolean {
    return this.visible_ && document.visibilityState !== 'hidden';
  }

  /**
   * The scene, created once. A failure (the chunk did not load, or the WebGL
   * context could not be created: SwiftShader on a starved machine) is not
   * kept: the view shows the error and the next refresh tries again.
   */
  private async loadScene_(): Promise<Scene3d> {
    this.scenePromise_ ??= import('./scene3d')
      .then(({ Scene3d }) => {
        const scene = new Scene3d(this.canvas_);
        this.scene_ = scene;
        this.resize_();
        this.syncOverlays_(true);
        return scene;
      })
      .catch((e: unknown) => {
        this.scenePromise_ = null;
        throw e;
      });
    return this.scenePromise_;
  }

  private async fetch_(): Promise<void> {
    if (this.fetching_ || !this.wanted_()) return;
    this.fetching_ = true;
    this.again_ = false;
    const mission = this.mission_;
    try {
      const scene = await this.loadScene_();
      if (mission === null) {
        this.setState_('empty', 'No mission yet: the 3D map appears while one runs.');
        return;
      }
      const answer = await api.map3dPly(mission, this.loadedMission_ === mission ? this.etag_ : null);
      if (mission !== this.mission_) return; // superseded; the next fetch follows
      const result = answer.ply;
      if (answer.unchanged) {
        this.showPoints_(scene, this.lastPly_, mission);
      } else if (result === null || result.byteLength === 0) {
        this.etag_ = null;
        this.showPoints_(scene, null, mission);
        this.setState_(
          'empty',
          this.missionState_ === 'running'
            ? 'No 3D data yet: the map appears when the robots send RGB-D keyframes.'
            : 'This mission has no 3D map: no RGB-D keyframe reached the station (RGB-D off?).',
        );
      } else {
        this.etag_ = answer.etag;
        this.showPoints_(scene, new Uint8Array(result), mission);
      }
      ++this.loads_;
      this.pane_.dataset['loads'] = String(this.loads_);
    } catch (e) {
      this.setState_('error', `3D view: ${describeError(e)}`);
    } finally {
      this.fetching_ = false;
      this.stopTimer_();
      const again = this.again_ || mission !== this.mission_;
      // A failed fetch is retried too, mission running or not.
      const retry = this.missionState_ === 'running' || this.state_ === 'error';
      if (this.wanted_() && (again || retry)) {
        this.timer_ = window.setTimeout(() => void this.fetch_(), again ? 0 : REFRESH_MS);
      }
    }
  }

  private showPoints_(scene: Scene3d, ply: Uint8Array | null, mission: number): void {
    const same =
      ply !== null &&
      this.loadedMission_ === mission &&
      this.lastPly_ !== null &&
      sameBytes(ply, this.lastPly_);
    if (!same) {
      if (ply) {
        const stats = scene.setPly(ply.buffer as ArrayBuffer);
        this.points_ = stats.points;
        this.pane_.dataset['parseMs'] = stats.parseMs.toFixed(1);
      } else {
        scene.clearPoints();
        this.points_ = 0;
      }
      this.lastPly_ = ply;
      this.loadedMission_ = mission;
      this.pane_.dataset['points'] = String(this.points_);
    }
    if (ply !== null) {
      const when = new Date().toLocaleTimeString([], { hour12: false });
      if (this.points_ > 0) this.setState_('ready', '');
      else this.setState_('empty', 'The 3D map has no points yet.');
      setText(this.info_, `${this.points_.toLocaleString('en-US')} points · ${when}`);
    } else {
      setText(this.info_, '');
    }
  }

  private setState_(state: View3dState, message: string): void {
    this.state_ = state;
    this.pane_.dataset['state'] = state;
    this.status_.classList.toggle('error', state === 'error');
    setText(this.status_, message);
  }

  private resize_(): void {
    if (!this.scene_ || !this.visible_) return;
    const r = this.pane_.getBoundingClientRect();
    if (r.width > 0 && r.height > 0) this.scene_.resize(r.width, r.height);
  }
}

function sameBytes(a: Uint8Array, b: Uint8Array): boolean {
  if (a.byteLength !== b.byteLength) return false;
  for (let i = 0; i < a.byteLength; ++i) if (a[i] !== b[i]) return false;
  return true;
}

