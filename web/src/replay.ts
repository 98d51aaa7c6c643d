// Replay of an ended mission: a time slider; the map at time T comes from
// GET tiles?until=T (debounced, newest request wins), the robots from trajectories.json.
import { api, describeError } from './api';
import { byId, setText } from './dom';
import { formatClock } from './format';
import { emptyScene, type MapScene, type RobotMarker } from './map_view';
import { TileStore } from './tile_store';
import { decodeTileFrame } from './tiles';
import { TrailStore, poseAt } from './trails';
import type { Mission, Trajectories } from './types';

export interface ReplayOptions {
  /** The replay scene to show, or null to return to the live map. */
  onScene(scene: MapScene | null): void;
  /** Replay time in seconds since the mission start, or null when replay ends. */
  onTime(elapsed: number | null): void;
  notify(severity: 'info' | 'error', message: string): void;
}

const DEBOUNCE_MS = 180;
const FRAME_MS = 100;

export class Replay {
  private readonly bar_ = byId('replay-bar');
  private readonly title_ = byId('replay-title');
  private readonly slider_ = byId<HTMLInputElement>('replay-slider');
  private readonly time_ = byId('replay-time');
  private readonly play_ = byId<HTMLButtonElement>('replay-play');
  private readonly speed_ = byId<HTMLSelectElement>('replay-speed');
  private readonly status_ = byId('replay-status');
  private mission_: Mission | null = null;
  private traj_: Trajectories | null = null;
  private start_ = 0; // mission t of elapsed 0
  private duration_ = 0;
  private scene_: MapScene | null = null;
  private debounce_: number | undefined;
  private playTimer_: number | undefined;
  private requestSeq_ = 0;
  private inFlight_ = false;
  private pendingFetch_ = false;

  constructor(private readonly options: ReplayOptions) {
    this.slider_.addEventListener('input', () => this.seek_(Number(this.slider_.value), false));
    this.play_.addEventListener('click', () => this.togglePlay_());
    byId('replay-exit').addEventListener('click', () => this.stop());
    this.bar_.hidden = true;
  }

  get mission(): Mission | null {
    return this.mission_;
  }

  async begin(mission: Mission): Promise<void> {
    this.stop();
    this.mission_ = mission;
    this.bar_.hidden = false;
    setText(this.title_, `Replay · mission ${mission.id}`);
    setText(this.status_, 'loading…');
    const seq = ++this.requestSeq_;
    let traj: Trajectories;
    try {
      traj = await api.trajectories(mission.id);
    } catch (e) {
      this.options.notify('error', `Replay mission ${mission.id}: ${describeError(e)}`);
      this.stop();
      return;
    }
    if (seq !== this.requestSeq_ || this.mission_ !== mission) return;
    this.traj_ = traj;
    let first = Infinity;
    let last = -Infinity;
    for (const samples of Object.values(traj.robots)) {
      if (samples.length === 0) continue;
      first = Math.min(first, samples[0]![0]);
      last = Math.max(last, samples[samples.length - 1]![0]);
    }
    this.start_ = mission.started_t ?? (Number.isFinite(first) ? first : 0);
    const end = mission.ended_t ?? (Number.isFinite(last) ? last : this.start_ + mission.elapsed_s);
    this.duration_ = Math.max(1, end - this.start_, mission.elapsed_s);

    const trails = new TrailStore();
    trails.fill(traj);
    this.scene_ = { ...emptyScene(new TileStore()), trails };
    this.slider_.max = String(Math.ceil(this.duration_));
    this.slider_.value = String(Math.ceil(this.duration_));
    this.options.onScene(this.scene_);
    this.seek_(this.duration_, true);
  }

  stop(): void {
    const wasActive = this.mission_ !== null;
    this.pause_();
    window.clearTimeout(this.debounce_);
    ++this.requestSeq_;
    this.mission_ = null;
    this.traj_ = null;
    this.scene_ = null;
    this.bar_.hidden = true;
    if (wasActive) {
      this.options.onScene(null);
      this.options.onTime(null);
    }
  }

  private seek_(elapsed: number, immediate: boolean): void {
    if (!this.scene_ || !this.traj_) return;
    const e = Math.max(0, Math.min(this.duration_, elapsed));
    const t = this.start_ + e;
    setText(this.time_, `${formatClock(e)} / ${formatClock(this.duration_)}`);
    const robots: RobotMarker[] = [];
    for (const [key, samples] of Object.entries(this.traj_.robots)) {
      const p = poseAt(samples, t);
      if (p) robots.push({ id: Number(key), ...p, alive: true, mode: 'replay' });
    }
    this.scene_ = { ...this.scene_, robots, trailsUntil: t };
    this.options.onScene(this.scene_);
    this.options.onTime(e);
    window.clearTimeout(this.debounce_);
    if (immediate) void this.fetchTiles_();
    else this.debounce_ = window.setTimeout(() => void this.fetchTiles_(), DEBOUNCE_MS);
  }

  private async fetchTiles_(): Promise<void> {
    const mission = this.mission_;
    if (!mission || !this.scene_) return;
    if (this.inFlight_) {
      this.pendingFetch_ = true; // one more fetch for the newest slider value when this ends
      return;
    }
    this.inFlight_ = true;
    const seq = this.requestSeq_;
    const t = this.start_ + Number(this.slider_.value);
    setText(this.status_, 'loading map…');
    try {
      const frame = decodeTileFrame(await api.tiles(mission.id, t));
      if (seq === this.requestSeq_ && this.scene_) {
        this.scene_.tiles.replace(frame);
        this.options.onScene(this.scene_);
        setText(this.status_, `${frame.tiles.length} tiles at t = ${t.toFixed(0)} s`);
      }
    } catch (e) {
      setText(this.status_, 'map unavailable');
      this.options.notify('error', `Replay map: ${describeError(e)}`);
    } finally {
      this.inFlight_ = false;
    }
    if (this.pendingFetch_ && seq === this.requestSeq_) {
      this.pendingFetch_ = false;
      void this.fetchTiles_();
    }
  }

  private togglePlay_(): void {
    if (this.playTimer_ !== undefined) {
      this.pause_();
      return;
    }
    if (Number(this.slider_.value) >= this.duration_) this.slider_.value = '0';
    setText(this.play_, 'Pause');
    this.playTimer_ = window.setInterval(() => {
      const speed = Number(this.speed_.value) || 30;
      const next = Number(this.slider_.value) + (speed * FRAME_MS) / 1000;
      this.slider_.value = String(Math.min(next, this.duration_));
      this.seek_(next, true); // fetches coalesce while one is in flight
      if (next >= this.duration_) this.pause_();
    }, FRAME_MS);
  }

  private pause_(): void {
    window.clearInterval(this.playTimer_);
    this.playTimer_ = undefined;
    setText(this.play_, 'Play');
  }
}
