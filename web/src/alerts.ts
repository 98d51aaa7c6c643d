// The events list (#alerts) with severity colours, and toasts for new warnings/errors.
import { severityClass, robotColor } from './colors';
import { el } from './dom';
import { formatClock, formatWallTime } from './format';
import type { MissionEvent, Severity } from './types';

const MAX_EVENTS = 500;

export class Toasts {
  constructor(private readonly root: HTMLElement) {}

  show(severity: Severity, message: string, timeoutMs?: number): void {
    const close = el('button', { type: 'button', class: 'toast-close', title: 'Dismiss' }, '×');
    const toast = el(
      'div',
      { class: `toast ${severityClass(severity)}`, role: severity === 'error' ? 'alert' : 'status' },
      el('span', { class: 'toast-sev' }, severity),
      el('span', { class: 'toast-msg' }, message),
      close,
    );
    const remove = () => toast.remove();
    close.addEventListener('click', remove);
    this.root.prepend(toast);
    while (this.root.children.length > 5) this.root.lastElementChild?.remove();
    window.setTimeout(remove, timeoutMs ?? (severity === 'error' ? 12000 : severity === 'warning' ? 8000 : 4000));
  }
}

export class AlertsPanel {
  private readonly ids_ = new Set<number>();
  private events_: MissionEvent[] = [];
  private readonly list_: HTMLElement;
  private alertsOnly_ = false;
  private startedT_: number | null = null;

  constructor(
    root: HTMLElement,
    private readonly counter: HTMLElement,
    filter: HTMLInputElement,
    private readonly toasts: Toasts,
  ) {
    this.list_ = el('ol', { class: 'event-list' });
    root.append(this.list_);
    filter.addEventListener('change', () => {
      this.alertsOnly_ = filter.checked;
      this.render_();
    });
    this.render_();
  }

  /** Forgets the events of the previous mission. */
  reset(startedT: number | null): void {
    this.ids_.clear();
    this.events_ = [];
    this.startedT_ = startedT;
    this.render_();
  }

  setMissionStart(startedT: number | null): void {
    this.startedT_ = startedT;
  }

  /** History (events.json): merged without toasts. */
  addHistory(events: readonly MissionEvent[]): void {
    let added = false;
    for (const e of events) added = this.insert_(e) || added;
    if (added) this.render_();
  }

  /** A live event: listed, and toasted when it is a warning or an error. */
  add(event: MissionEvent): void {
    if (!this.insert_(event)) return;
    this.render_();
    if (event.severity === 'warning' || event.severity === 'error') {
      const who = event.robot !== null && event.robot !== undefined ? `R${event.robot}: ` : '';
      this.toasts.show(event.severity, `${who}${event.message}`);
    }
  }

  private insert_(e: MissionEvent): boolean {
    if (this.ids_.has(e.id)) return false;
    this.ids_.add(e.id);
    this.events_.push(e);
    return true;
  }

  private render_(): void {
    this.events_.sort((a, b) => b.id - a.id); // newest first
    if (this.events_.length > MAX_EVENTS) {
      for (const e of this.events_.splice(MAX_EVENTS)) this.ids_.delete(e.id);
    }
    const shown = this.alertsOnly_
      ? this.events_.filter((e) => e.kind === 'alert' || e.severity !== 'info')
      : this.events_;
    const items = shown.map((e) => this.item_(e));
    if (items.length === 0) items.push(el('li', { class: 'empty' }, 'No events.'));
    this.list_.replaceChildren(...items);
    const warnings = this.events_.filter((e) => e.severity === 'warning').length;
    const errors = this.events_.filter((e) => e.severity === 'error').length;
    this.counter.replaceChildren(
      ...(errors ? [el('span', { class: 'count sev-error' }, `${errors} error${errors > 1 ? 's' : ''}`)] : []),
      ...(warnings ? [el('span', { class: 'count sev-warning' }, `${warnings} warning${warnings > 1 ? 's' : ''}`)] : []),
    );
  }

  private item_(e: MissionEvent): HTMLElement {
    const missionTime = this.startedT_ !== null ? formatClock(e.t - this.startedT_) : null;
    return el(
      'li',
      {
        class: `event ${severityClass(e.severity)} kind-${e.kind}`,
        'data-event-id': e.id,
        'data-severity': e.severity,
        title: `${formatWallTime(e.wall_ms)} · ${e.kind} · ${e.who}`,
      },
      el('span', { class: 'ev-time' }, missionTime ?? formatWallTime(e.wall_ms)),
      el('span', { class: 'ev-sev' }),
      el('span', { class: 'ev-kind' }, e.kind),
      e.robot !== null && e.robot !== undefined
        ? el('span', { class: 'ev-robot', style: `color:${robotColor(e.robot)}` }, `R${e.robot}`)
        : el('span', { class: 'ev-robot' }, ''),
      el('span', { class: 'ev-msg' }, e.message),
    );
  }
}
