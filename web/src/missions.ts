// Past missions (#missions-list) from GET /api/v1/missions: state, figures, downloads, and
// a Replay button for every mission that is not running.
import { DOWNLOADS, api, describeError, downloadUrl, type DownloadName } from './api';
import { missionStateClass } from './colors';
import { el } from './dom';
import { formatArea, formatClock, formatPercent, formatWallDate } from './format';
import type { Mission } from './types';

const LABEL: Record<DownloadName, string> = {
  'map.pgm': 'PGM',
  'map.yaml': 'YAML',
  'map.png': 'PNG',
  'map3d.ply': '3D PLY',
  'topology.json': 'Rooms', // Issue 15 §3–4.
  'walls.geojson': 'Walls', // Issue 15 §2 (walls5).
  'bundle.zip': 'Bundle',
};

/** Why a mission has no map3d.ply (its `rgbd_keyframes` is 0). */
function noRgbdReason(m: Mission): string {
  return m.state === 'running'
    ? 'No 3D map yet: no RGB-D keyframe has reached the station (RGB-D off in the scenario?)'
    : 'No 3D map: no RGB-D keyframe of this mission reached the station (RGB-D off in the scenario?)';
}

export interface MissionsListOptions {
  onReplay(mission: Mission): void;
  notify(severity: 'info' | 'error', message: string): void;
}

export class MissionsList {
  private missions_: Mission[] = [];
  private replaying_: number | null = null;
  private loading_ = false;
  private again_ = false;

  constructor(
    private readonly root: HTMLElement,
    private readonly options: MissionsListOptions,
  ) {
    this.render_();
  }

  get missions(): readonly Mission[] {
    return this.missions_;
  }

  setReplaying(id: number | null): void {
    this.replaying_ = id;
    this.render_();
  }

  /** Reloads the list; concurrent calls coalesce into one more load. */
  async refresh(): Promise<void> {
    if (this.loading_) {
      this.again_ = true;
      return;
    }
    this.loading_ = true;
    try {
      do {
        this.again_ = false;
        const list = await api.missions();
        this.missions_ = list.missions;
        this.render_();
      } while (this.again_);
    } catch (e) {
      this.options.notify('error', `Missions: ${describeError(e)}`);
    } finally {
      this.loading_ = false;
    }
  }

  /** Updates one mission in place from a live message (no reload). */
  upsert(mission: Mission): void {
    const i = this.missions_.findIndex((m) => m.id === mission.id);
    if (i >= 0) this.missions_[i] = mission;
    else this.missions_.unshift(mission);
    this.missions_.sort((a, b) => b.id - a.id);
    this.render_();
  }

  private render_(): void {
    if (this.missions_.length === 0) {
      this.root.replaceChildren(el('div', { class: 'empty' }, 'No missions yet.'));
      return;
    }
    this.root.replaceChildren(...this.missions_.map((m) => this.item_(m)));
  }

  private item_(m: Mission): HTMLElement {
    const links = DOWNLOADS.map((name) =>
      name === 'map3d.ply' && m.rgbd_keyframes === 0
        ? // Issue 14 §4: no RGB-D keyframe, no 3D map: shown disabled with the reason.
          el(
            'span',
            {
              class: 'dl disabled',
              'data-download': name,
              'aria-disabled': 'true',
              title: noRgbdReason(m),
            },
            `${LABEL[name]} (no RGB-D)`,
          )
        : el(
        'a',
        {
          href: downloadUrl(m.id, name),
          download: `mission-${m.id}-${name}`,
          'data-download': name,
          class: 'dl',
          title: `Download ${name}${m.state === 'running' ? ' (the map as it is now)' : ''}`,
        },
        LABEL[name],
      ),
    );
    const replay = el(
      'button',
      {
        type: 'button',
        class: `small${this.replaying_ === m.id ? ' active' : ''}`,
        'data-action': 'replay',
        disabled: m.state === 'running',
        title: m.state === 'running' ? 'Replay is available once the mission has ended' : 'Replay this mission',
      },
      this.replaying_ === m.id ? 'Replaying' : 'Replay',
    );
    replay.addEventListener('click', () => this.options.onReplay(m));
    const figures = [
      `${m.robots.length} robot${m.robots.length === 1 ? '' : 's'}`,
      m.strategy,
      formatClock(m.elapsed_s),
      formatArea(m.explored_m2),
      ...(m.coverage !== null ? [formatPercent(m.coverage, 1)] : []),
    ].join(' · ');
    return el(
      'div',
      { class: `mission-item${this.replaying_ === m.id ? ' replaying' : ''}`, 'data-mission-id': m.id },
      el(
        'div',
        { class: 'mi-head' },
        el('span', { class: 'mi-id' }, `#${m.id}`),
        el('span', { class: `badge ${missionStateClass(m.state)}`, title: m.end_reason ?? '' }, m.state),
        el('span', { class: 'mi-date' }, formatWallDate(m.created_wall_ms)),
        replay,
      ),
      el(
        'div',
        { class: 'mi-figures' },
        figures,
        m.end_reason ? ` · ${m.end_reason.replace('_', ' ')}` : '',
        m.adopted_t != null ? ` · adopted late at t = ${m.adopted_t.toFixed(0)} s` : '',
      ),
      el('div', { class: 'mi-links' }, ...links),
    );
  }
}
