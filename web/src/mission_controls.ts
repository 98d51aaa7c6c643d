// Mission start/abort controls and the mission status (state, mm:ss timer against the time
// limit, explored area, coverage, when the station last optimised the map).
import { api, describeError } from './api';
import { missionStateClass } from './colors';
import { confirmAction } from './confirm';
import { byId, setText } from './dom';
import { formatArea, formatClock, formatPercent } from './format';
import type { Mission, Placement, Strategy } from './types';

export interface MissionControlsOptions {
  notify(severity: 'info' | 'error', message: string): void;
  /** Called with the mission the server returned for a start/abort. */
  onMission(mission: Mission): void;
}

// The largest fleet the start form offers: a scenario's limit (kMaxScenarioRobots,
// `deploy/demo.sh --robots` 1..32); the station's API takes up to 64.
const MAX_ROBOTS = 32;

const STRATEGY_LABEL: Record<Strategy, string> = {
  minpos: 'MinPos',
  nearest: 'Nearest frontier',
  greedy: 'Greedy',
};

/** Reads and writes the elements of index.html by id. */
export class MissionControls {
  private readonly robots_ = byId<HTMLInputElement>('start-robots');
  private readonly limit_ = byId<HTMLInputElement>('start-time-limit');
  private readonly strategy_ = byId<HTMLSelectElement>('start-strategy');
  private readonly start_ = byId<HTMLButtonElement>('start-mission');
  private readonly abort_ = byId<HTMLButtonElement>('abort-mission');
  private readonly message_ = byId('start-message');
  private readonly state_ = byId('mission-state');
  private readonly name_ = byId('mission-name');
  private readonly timer_ = byId('mission-timer');
  private readonly timerBar_ = byId('mission-timer-bar');
  private readonly explored_ = byId('explored-area');
  private readonly coverage_ = byId('coverage-value');
  private readonly optimized_ = byId('map-optimized');
  private mission_: Mission | null = null;
  private liveRobots_ = 0;
  private robotsEdited_ = false;
  private busy_ = false;
  private placement_: Placement | null = null; // Issue 17 §6.

  constructor(private readonly options: MissionControlsOptions) {
    this.robots_.addEventListener('input', () => (this.robotsEdited_ = true));
    this.start_.addEventListener('click', () => void this.start());
    this.abort_.addEventListener('click', () => void this.abort());
    byId('start-form').addEventListener('submit', (e) => {
      e.preventDefault();
      void this.start();
    });
    this.render_();
  }

  get mission(): Mission | null {
    return this.mission_;
  }

  /** The robot count input follows the live robots until the operator edits it. */
  setLiveRobots(n: number): void {
    this.liveRobots_ = n;
    if (!this.robotsEdited_ || this.robots_.value === '') {
      this.robots_.value = String(Math.max(1, Math.min(MAX_ROBOTS, n || 1)));
    }
    this.robots_.max = String(Math.max(1, Math.min(MAX_ROBOTS, n || MAX_ROBOTS)));
    this.renderButtons_();
  }

  /** Issue 17 §6: no start while the robots are being placed (the station refuses it too). */
  setPlacement(placement: Placement | null): void {
    this.placement_ = placement;
    this.renderButtons_();
  }

  setMission(mission: Mission | null): void {
    this.mission_ = mission;
    this.render_();
  }

  /** Live figures between mission messages (coverage samples). */
  setExplored(m2: number, fraction: number | null): void {
    if (!this.mission_) return;
    this.mission_ = { ...this.mission_, explored_m2: m2, coverage: fraction };
    this.renderFigures_();
  }

  private running_(): boolean {
    return this.mission_?.state === 'running';
  }

  private render_(): void {
    const m = this.mission_;
    const state = m ? m.state : 'none';
    setText(this.state_, m ? m.state : 'no mission');
    this.state_.className = `badge ${missionStateClass(state)}`;
    this.state_.title = m?.end_reason ? `ended: ${m.end_reason}` : '';
    const adopted = m?.adopted_t ?? null;
    setText(this.name_, m ? `Mission ${m.id}${adopted !== null ? ' (adopted late)' : ''}` : 'Mission');
    this.name_.title =
      adopted !== null ? `this station started late and adopted the mission at t = ${adopted.toFixed(0)} s` : '';
    this.renderFigures_();
    this.renderButtons_();
  }

  private renderFigures_(): void {
    const m = this.mission_;
    const limit = m?.time_limit_s ?? 0;
    const elapsed = m?.elapsed_s ?? 0;
    setText(this.timer_, m ? `${formatClock(elapsed)} / ${formatClock(limit)}` : '--:-- / --:--');
    const frac = m && limit > 0 ? Math.min(1, elapsed / limit) : 0;
    this.timerBar_.style.width = `${(frac * 100).toFixed(1)}%`;
    this.timerBar_.classList.toggle('warn', frac >= 0.8 && frac < 0.95);
    this.timerBar_.classList.toggle('crit', frac >= 0.95);
    setText(this.explored_, m ? formatArea(m.explored_m2) : '—');
    const cov = m?.coverage ?? null;
    setText(this.coverage_, cov === null ? '—' : formatPercent(cov, 1));
    this.coverage_.parentElement?.classList.toggle('muted', cov === null);
    const o = m?.map_optimization ?? null;
    if (!o || o.last_t === null) {
      setText(this.optimized_, '—');
      this.optimized_.title = o ? 'the station has not optimised the map yet' : '';
    } else {
      const since = m?.started_t ?? 0;
      setText(
        this.optimized_,
        `${formatClock(Math.max(0, o.last_t - since))}${o.final ? ' final' : ''} · ${o.closures} closures`,
      );
      this.optimized_.title =
        `${o.optimizations} optimisations of ${o.keyframes} keyframes; ` +
        `${o.inter_robot_closures} closures between robots; ` +
        `last solve ${o.last_solve_ms.toFixed(0)} ms, rebuild ${o.last_rebuild_ms.toFixed(0)} ms`;
    }
    this.optimized_.parentElement?.classList.toggle('muted', !o || o.last_t === null);
  }

  private renderButtons_(): void {
    const running = this.running_();
    const placing = this.placement_?.state === 'placing';
    this.start_.disabled = this.busy_ || running || placing;
    this.abort_.disabled = this.busy_ || !running;
    this.start_.title = running
      ? 'A mission is running'
      : placing
        ? 'The robots are being placed: start once they are placed'
        : '';
  }

  private readForm_(): { robots: number; timeLimitS: number; strategy: Strategy } | string {
    const robots = Number(this.robots_.value);
    if (!Number.isInteger(robots) || robots < 1 || robots > MAX_ROBOTS) {
      return `Robots: a whole number 1..${MAX_ROBOTS}`;
    }
    const minutes = Number(this.limit_.value);
    if (!Number.isFinite(minutes) || minutes <= 0 || minutes > 24 * 60) {
      return 'Time limit: minutes, more than 0';
    }
    return {
      robots,
      timeLimitS: Math.round(minutes * 60),
      strategy: this.strategy_.value as Strategy,
    };
  }

  async start(): Promise<void> {
    if (this.busy_ || this.running_() || this.placement_?.state === 'placing') return;
    const form = this.readForm_();
    if (typeof form === 'string') {
      this.showMessage_(form, true);
      return;
    }
    this.showMessage_('', false);
    const alive = this.liveRobots_;
    const warn = form.robots > alive ? ` Only ${alive} robot${alive === 1 ? ' is' : 's are'} live now.` : '';
    const ok = await confirmAction({
      title: 'Start mission?',
      message:
        `${form.robots} robot${form.robots === 1 ? '' : 's'}, time limit ${formatClock(form.timeLimitS)}, ` +
        `strategy ${STRATEGY_LABEL[form.strategy] ?? form.strategy}. The robots start moving at once.${warn}`,
      okLabel: 'Start mission',
    });
    if (!ok) return;
    this.busy_ = true;
    this.renderButtons_();
    try {
      const mission = await api.startMission({
        robots: form.robots,
        time_limit_s: form.timeLimitS,
        strategy: form.strategy,
      });
      this.options.onMission(mission);
      this.options.notify('info', `Mission ${mission.id} started with ${mission.robots.length} robots`);
    } catch (e) {
      const text = describeError(e);
      this.showMessage_(text, true);
      this.options.notify('error', `Start mission: ${text}`);
    } finally {
      this.busy_ = false;
      this.renderButtons_();
    }
  }

  async abort(): Promise<void> {
    const m = this.mission_;
    if (this.busy_ || !m || m.state !== 'running') return;
    const ok = await confirmAction({
      title: `Abort mission ${m.id}?`,
      message: `Every robot of mission ${m.id} is told to stop. The map so far is kept and can be downloaded.`,
      okLabel: 'Abort all',
      danger: true,
    });
    if (!ok) return;
    this.busy_ = true;
    this.renderButtons_();
    try {
      const mission = await api.abortMission(m.id);
      this.options.onMission(mission);
      this.options.notify('info', `Mission ${m.id} aborted`);
    } catch (e) {
      this.options.notify('error', `Abort mission ${m.id}: ${describeError(e)}`);
    } finally {
      this.busy_ = false;
      this.renderButtons_();
    }
  }

  private showMessage_(text: string, error: boolean): void {
    setText(this.message_, text);
    this.message_.classList.toggle('error', error);
  }
}
