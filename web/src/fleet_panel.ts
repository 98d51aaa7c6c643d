// The fleet table (#fleet-panel): one row per robot with mode, a localisation badge ("LOST"
// red, "DEGRADED" amber, with the quality; nothing while ok), battery, speed, distance and
// last-seen age; a click selects the robot, the row's Stop button stops it after a confirm.
import { api, describeError } from './api';
import { modeClass, robotColor } from './colors';
import { confirmAction } from './confirm';
import { el, setText } from './dom';
import type { RobotState } from './types';

export interface FleetPanelOptions {
  onSelect(id: number | null): void;
  notify(severity: 'info' | 'error', message: string): void;
}

interface Row {
  tr: HTMLTableRowElement;
  mode: HTMLElement;
  loc: HTMLElement;
  calib: HTMLElement;
  batteryBar: HTMLElement;
  batteryText: HTMLElement;
  speed: HTMLElement;
  distance: HTMLElement;
  seen: HTMLElement;
  stop: HTMLButtonElement;
}

export class FleetPanel {
  private readonly rows_ = new Map<number, Row>();
  private readonly body_: HTMLTableSectionElement;
  private readonly summary_: HTMLElement;
  private readonly empty_: HTMLElement;
  private selected_: number | null = null;
  private missionRunning_ = false;
  private robots_: RobotState[] = [];

  constructor(
    root: HTMLElement,
    summary: HTMLElement,
    private readonly options: FleetPanelOptions,
  ) {
    this.summary_ = summary;
    this.body_ = el('tbody');
    this.empty_ = el('div', { class: 'empty' }, 'No robot has reported yet.');
    root.append(
      el(
        'table',
        { class: 'fleet-table' },
        el(
          'thead',
          {},
          el(
            'tr',
            {},
            el('th', { class: 'c-id' }, 'Robot'),
            el('th', { class: 'c-mode' }, 'Mode'),
            el('th', { class: 'c-batt' }, 'Battery'),
            el('th', { class: 'num', title: 'linear speed' }, 'm/s'),
            el('th', { class: 'num', title: 'distance travelled' }, 'Dist'),
            el('th', { class: 'num', title: 'time since the last message' }, 'Seen'),
            el('th', { class: 'c-act' }, ''),
          ),
        ),
        this.body_,
      ),
      this.empty_,
    );
  }

  get robots(): readonly RobotState[] {
    return this.robots_;
  }

  get liveCount(): number {
    return this.robots_.filter((r) => r.alive).length;
  }

  setMissionRunning(running: boolean): void {
    this.missionRunning_ = running;
    for (const row of this.rows_.values()) this.updateStop_(row);
  }

  select(id: number | null): void {
    this.selected_ = id;
    for (const [rid, row] of this.rows_) row.tr.classList.toggle('selected', rid === id);
  }

  update(robots: readonly RobotState[]): void {
    this.robots_ = [...robots].sort((a, b) => a.id - b.id);
    const seen = new Set<number>();
    let alive = 0;
    for (const r of this.robots_) {
      seen.add(r.id);
      if (r.alive) ++alive;
      const row = this.rows_.get(r.id) ?? this.addRow_(r.id);
      this.fill_(row, r);
    }
    for (const [id, row] of this.rows_) {
      if (!seen.has(id)) {
        row.tr.remove();
        this.rows_.delete(id);
      }
    }
    this.empty_.hidden = this.robots_.length > 0;
    setText(this.summary_, this.robots_.length ? `${alive}/${this.robots_.length} alive` : '');
  }

  private addRow_(id: number): Row {
    const colour = robotColor(id);
    const mode = el('span', { class: 'mode', 'data-field': 'mode' }, '');
    const loc = el('span', { class: 'loc loc-ok', 'data-field': 'localisation', 'data-state': 'ok' }, '');
    // Issue 14 §3: the Kinect's calibration; a refused one is a fault, shown.
    const calib = el('span', { class: 'calib calib-none', 'data-field': 'calibration', 'data-state': 'none' }, '');
    const batteryBar = el('span', { class: 'batt-fill' });
    const batteryText = el('span', { class: 'batt-text', 'data-field': 'battery' }, '');
    const stop = el(
      'button',
      { type: 'button', class: 'small danger-outline', 'data-action': 'stop', title: `Stop robot ${id}` },
      'Stop',
    );
    const tr = el(
      'tr',
      { 'data-robot-id': id, tabindex: 0 },
      el(
        'td',
        { class: 'c-id' },
        el('span', { class: 'swatch', style: `background:${colour}` }),
        el('span', { class: 'rid' }, `R${id}`),
      ),
      el('td', { class: 'c-mode' }, mode, loc, calib),
      el('td', { class: 'c-batt' }, el('span', { class: 'batt' }, batteryBar), batteryText),
      el('td', { class: 'num', 'data-field': 'speed' }),
      el('td', { class: 'num', 'data-field': 'distance' }),
      el('td', { class: 'num', 'data-field': 'last-seen' }),
      el('td', { class: 'c-act' }, stop),
    );
    const cells = tr.querySelectorAll<HTMLElement>('td.num');
    const row: Row = {
      tr,
      mode,
      loc,
      calib,
      batteryBar,
      batteryText,
      speed: cells[0]!,
      distance: cells[1]!,
      seen: cells[2]!,
      stop,
    };
    const choose = () => this.options.onSelect(this.selected_ === id ? null : id);
    tr.addEventListener('click', choose);
    tr.addEventListener('keydown', (e) => {
      if (e.key === 'Enter' || e.key === ' ') {
        e.preventDefault();
        choose();
      }
    });
    stop.addEventListener('click', (e) => {
      e.stopPropagation();
      void this.stopRobot_(id);
    });
    // Keep rows ordered by id.
    const next = [...this.rows_.keys()].filter((k) => k > id).sort((a, b) => a - b)[0];
    const before = next !== undefined ? this.rows_.get(next)!.tr : null;
    this.body_.insertBefore(tr, before);
    this.rows_.set(id, row);
    tr.classList.toggle('selected', this.selected_ === id);
    this.updateStop_(row);
    return row;
  }

  private fill_(row: Row, r: RobotState): void {
    setText(row.mode, r.mode);
    row.mode.className = `mode ${modeClass(r.mode)}`;
    row.mode.title = r.detail || r.mode;
    const loc = r.localisation ?? 'ok';
    const quality = Math.round(Math.max(0, Math.min(1, r.localisation_quality ?? 1)) * 100);
    row.loc.dataset['state'] = loc;
    row.loc.className = `loc loc-${loc}`;
    setText(row.loc, loc === 'ok' ? '' : `${loc.toUpperCase()} ${quality}%`);
    row.loc.title =
      loc === 'ok'
        ? `localised (quality ${quality}%)`
        : loc === 'lost'
          ? `does not know where it is (quality ${quality}%): stands still and searches its map`
          : `localisation degraded (quality ${quality}%)`;
    this.fillCalibration_(row.calib, r);
    const pct = Math.round(Math.max(0, Math.min(1, r.battery)) * 100);
    row.batteryBar.style.width = `${pct}%`;
    row.batteryBar.className = `batt-fill${pct < 20 ? ' low' : pct < 40 ? ' mid' : ''}`;
    setText(row.batteryText, `${pct}%`);
    setText(row.speed, r.v.toFixed(2));
    setText(row.distance, `${r.distance.toFixed(1)}`);
    setText(row.seen, r.last_seen_s < 10 ? `${r.last_seen_s.toFixed(1)}s` : `${Math.round(r.last_seen_s)}s`);
    row.seen.classList.toggle('stale', r.last_seen_s >= 3);
    row.tr.classList.toggle('dead', !r.alive);
    row.tr.title = r.detail ? `R${r.id}: ${r.detail}` : '';
  }

  /** Nothing while uncalibrated (RGB-D off); "CALIB…" while it runs; "CALIB FAILED" as a fault. */
  private fillCalibration_(badge: HTMLElement, r: RobotState): void {
    const state = r.calibration ?? 'none';
    const mm = ((r.calibration_residual ?? 0) * 1000).toFixed(1);
    badge.dataset['state'] = state;
    badge.className = `calib calib-${state}`;
    setText(badge, state === 'refused' ? 'CALIB FAILED' : state === 'running' ? 'CALIB…' : state === 'ok' ? 'CAL' : '');
    badge.title =
      state === 'ok'
        ? `Kinect calibrated against the LIDAR (residual ${mm} mm)`
        : state === 'refused'
          ? 'Kinect calibration refused: the views could not determine the mount; the nominal mount is used and the 3D map may be off'
          : state === 'running'
            ? 'calibrating the Kinect (turning in place)'
            : 'Kinect not calibrated (RGB-D off, or not started)';
  }

  private updateStop_(row: Row): void {
    row.stop.disabled = !this.missionRunning_;
  }

  private async stopRobot_(id: number): Promise<void> {
    const ok = await confirmAction({
      title: `Stop robot ${id}?`,
      message: `Robot ${id} is sent a stop command and leaves the mission. The other robots carry on.`,
      okLabel: `Stop robot ${id}`,
      danger: true,
    });
    if (!ok) return;
    try {
      await api.stopRobot(id);
      this.options.notify('info', `Stop sent to robot ${id}`);
    } catch (e) {
      this.options.notify('error', `Stop robot ${id}: ${describeError(e)}`);
    }
  }
}
