// The mission's objects (issue 16 §4, docs/api.md "objects.json"): polled from
// GET /api/v1/missions/{id}/objects?since=<version> every 2 s while the mission
// runs (the server answers {"unchanged": true} until the fused objects change),
// drawn on the map as their footprints labelled with class and confidence,
// listed in a panel to click through (the map centres on the object and the
// panel shows its best view's crop, objects/<id>.png).
import { el, setText } from './dom';
import type { MapOverlay, MapProjection } from './map_view';

export interface MapObject {
  id: number;
  class: string;
  confidence: number;
  class_probabilities: Record<string, number>;
  position: [number, number];
  position_sigma_m?: number;
  footprint: { centre: [number, number]; half: [number, number]; yaw: number };
  height_m: number;
  views: number;
  robots: number[];
  first_seen: number;
  last_seen: number;
  crop: string | null;
  // False while tentative: not yet seen from two places, or its class near
  // chance (docs/objects.md "Confirmation"); absent in older files = confirmed.
  confirmed?: boolean;
  baseline_m?: number;
}

function isTentative(o: MapObject): boolean {
  return o.confirmed === false;
}

interface ObjectsFile {
  frame: string;
  version: number;
  objects?: MapObject[];
  unchanged?: boolean;
}

// One colour per class of shared/core/objects.h; others grey.
const CLASS_COLOURS: Record<string, string> = {
  chair: '#f5a524',
  table: '#3fb950',
  box: '#d29922',
  ball: '#f778ba',
  bin: '#58a6ff',
  cabinet: '#bc8cff',
};
const POLL_MS = 2000;

export function classColour(name: string): string {
  return CLASS_COLOURS[name] ?? '#9aa4b2';
}

export interface ObjectsPanelOptions {
  /** Centre the map on a point (the clicked object). */
  centreOn(x: number, y: number): void;
  /** Redraw the map (the objects or the selection changed). */
  invalidate(): void;
}

export class ObjectsPanel implements MapOverlay {
  private mission_: number | null = null;
  private running_ = false;
  private version_: number | null = null;
  private objects_: MapObject[] = [];
  private selected_: number | null = null;
  private timer_: ReturnType<typeof setTimeout> | null = null;
  private inFlight_ = false;
  /** For the end-to-end test: polls answered, crops loaded. */
  polls = 0;
  cropsLoaded = 0;

  constructor(
    private readonly list: HTMLElement,
    private readonly summary: HTMLElement,
    private readonly detail: HTMLElement,
    private readonly options: ObjectsPanelOptions,
  ) {
    this.render_();
  }

  get objects(): readonly MapObject[] {
    return this.objects_;
  }
  get selected(): number | null {
    return this.selected_;
  }

  /** The mission shown (the live or last one) and whether it runs. */
  setMission(id: number, state: string): void {
    const isNew = id !== this.mission_;
    const wasRunning = this.running_;
    this.running_ = state === 'running';
    if (isNew) {
      this.mission_ = id;
      this.version_ = null;
      this.objects_ = [];
      this.selected_ = null;
      this.render_();
      this.options.invalidate();
    }
    // Poll while it runs; once more when it ends (the final fusion).
    if (isNew || this.running_ || wasRunning) this.schedule_(0);
  }

  select(id: number | null): void {
    this.selected_ = id;
    const o = this.objects_.find((x) => x.id === id);
    if (o) this.options.centreOn(o.position[0], o.position[1]);
    this.render_();
    this.options.invalidate();
  }

  draw(ctx: CanvasRenderingContext2D, view: MapProjection): void {
    ctx.save();
    ctx.font = '11px system-ui, sans-serif';
    ctx.textBaseline = 'bottom';
    for (const o of this.objects_) {
      const colour = classColour(o.class);
      const [cx, cy] = o.footprint.centre;
      const [hx, hy] = o.footprint.half;
      const c = Math.cos(o.footprint.yaw);
      const s = Math.sin(o.footprint.yaw);
      const corners: [number, number][] = [
        [-hx, -hy],
        [hx, -hy],
        [hx, hy],
        [-hx, hy],
      ];
      ctx.beginPath();
      corners.forEach(([u, v], k) => {
        const sx = view.toScreenX(cx + c * u - s * v);
        const sy = view.toScreenY(cy + s * u + c * v);
        if (k === 0) ctx.moveTo(sx, sy);
        else ctx.lineTo(sx, sy);
      });
      ctx.closePath();
      const selected = o.id === this.selected_;
      ctx.globalAlpha = selected ? 0.55 : 0.3;
      ctx.fillStyle = colour;
      ctx.fill();
      ctx.globalAlpha = 1;
      ctx.lineWidth = selected ? 3 : 1.5;
      ctx.strokeStyle = selected ? '#ffffff' : colour;
      ctx.setLineDash(isTentative(o) ? [4, 3] : []);
      ctx.stroke();
      ctx.setLineDash([]);
      if (view.scale >= 8 || selected) {
        const label =
          `${o.class} ${Math.round(o.confidence * 100)}%` + (isTentative(o) ? ' ?' : '');
        const lx = view.toScreenX(cx) + 4;
        const ly = view.toScreenY(cy) - Math.max(hx, hy) * view.scale - 2;
        ctx.fillStyle = 'rgba(13, 17, 23, 0.75)';
        ctx.fillRect(lx - 2, ly - 13, ctx.measureText(label).width + 4, 14);
        ctx.fillStyle = colour;
        ctx.fillText(label, lx, ly);
      }
    }
    ctx.restore();
  }

  private schedule_(delay: number): void {
    if (this.timer_ !== null) clearTimeout(this.timer_);
    this.timer_ = setTimeout(() => void this.poll_(), delay);
  }

  private async poll_(): Promise<void> {
    this.timer_ = null;
    const mission = this.mission_;
    if (mission === null || this.inFlight_) return;
    this.inFlight_ = true;
    try {
      const since = this.version_ === null ? '' : `?since=${this.version_}`;
      const response = await fetch(`/api/v1/missions/${mission}/objects${since}`, {
        credentials: 'same-origin',
      });
      if (mission !== this.mission_) return;
      if (response.status === 404) {
        // No detections yet (or RGB-D off): nothing to show.
        this.objects_ = [];
        this.version_ = null;
        this.render_();
      } else if (response.ok) {
        const body = (await response.json()) as ObjectsFile;
        ++this.polls;
        if (!body.unchanged && body.objects) {
          this.objects_ = body.objects;
          this.version_ = body.version;
          if (this.selected_ !== null && !this.objects_.some((o) => o.id === this.selected_)) {
            this.selected_ = null;
          }
          this.render_();
          this.options.invalidate();
        }
      }
    } catch (e) {
      console.warn('objects:', String(e));
    } finally {
      this.inFlight_ = false;
      if (this.running_ && mission === this.mission_) this.schedule_(POLL_MS);
    }
  }

  private render_(): void {
    const n = this.objects_.length;
    setText(this.summary, n === 0 ? '' : `${n} object${n === 1 ? '' : 's'}`);
    this.list.replaceChildren();
    if (n === 0) {
      this.list.append(el('div', { class: 'empty' }, 'No objects yet'));
    }
    for (const o of this.objects_) {
      const row = el(
        'button',
        {
          type: 'button',
          class: o.id === this.selected_ ? 'object-row selected' : 'object-row',
          'data-object-id': o.id,
        },
        el('span', { class: 'object-swatch', style: `background:${classColour(o.class)}` }),
        el('span', { class: 'object-class' }, `#${o.id} ${o.class}`),
        el('span', { class: 'object-conf mono' }, `${Math.round(o.confidence * 100)}%`),
        el(
          'span',
          { class: 'object-meta' },
          `${o.views} views · robot ${o.robots.join(', ')}` + (isTentative(o) ? ' · tentative' : ''),
        ),
      );
      row.addEventListener('click', () => this.select(o.id === this.selected_ ? null : o.id));
      this.list.append(row);
    }
    this.renderDetail_();
  }

  private renderDetail_(): void {
    const o = this.objects_.find((x) => x.id === this.selected_);
    this.detail.replaceChildren();
    this.detail.hidden = !o;
    if (!o || this.mission_ === null) return;
    const probs = Object.entries(o.class_probabilities)
      .sort((a, b) => b[1] - a[1])
      .slice(0, 3)
      .map(([k, p]) => `${k} ${Math.round(p * 100)}%`)
      .join(' · ');
    const facts = el(
      'div',
      { class: 'object-facts' },
      el('div', { class: 'object-title' }, `#${o.id} ${o.class}`),
      el('div', {}, probs),
      el(
        'div',
        { class: 'mono' },
        `(${o.position[0].toFixed(2)}, ${o.position[1].toFixed(2)}) m · ` +
          `${(2 * o.footprint.half[0]).toFixed(2)} × ${(2 * o.footprint.half[1]).toFixed(2)} × ` +
          `${o.height_m.toFixed(2)} m`,
      ),
      el(
        'div',
        {},
        `${o.views} views by robot ${o.robots.join(', ')}, ` +
          `seen ${o.first_seen.toFixed(0)}–${o.last_seen.toFixed(0)} s`,
      ),
    );
    if (o.crop) {
      const img = el('img', {
        class: 'object-crop',
        alt: `best view of object ${o.id}`,
        'data-testid': 'object-crop',
        src: `/api/v1/missions/${this.mission_}/${o.crop}`,
      });
      img.addEventListener('load', () => ++this.cropsLoaded);
      this.detail.append(img, facts);
    } else {
      this.detail.append(el('div', { class: 'object-crop none' }, 'no crop'), facts);
    }
  }
}
