// Issue 17 §6: the start dialog. The operator types a start pose or clicks a point on the floor
// plan (and drags for the heading); "Place robots" sends it to the station (POST
// /api/v1/placement), which has the launcher restart the simulator and the robots there. The
// outcome arrives in the fleet state's `placement` (placing → placed | refused) and shows here;
// the mission controls keep Start disabled while the robots are being placed.
import { api, describeError } from './api';
import { byId, setText } from './dom';
import type { Placement, PlacementStatus, RobotState } from './types';

type FloorPlan = NonNullable<PlacementStatus['floor_plan']>;

export interface StartDialogOptions {
  notify(severity: 'info' | 'error', message: string): void;
  /** A placement the station accepted (before the fleet state shows it). */
  onPlacement(placement: Placement): void;
}

/** A drag shorter than this (canvas pixels) is a click: no heading. */
const DRAG_PX = 6;

export class StartDialog {
  private readonly dialog_ = byId<HTMLDialogElement>('place-dialog');
  private readonly canvas_ = byId<HTMLCanvasElement>('place-canvas');
  private readonly x_ = byId<HTMLInputElement>('place-x');
  private readonly y_ = byId<HTMLInputElement>('place-y');
  private readonly heading_ = byId<HTMLInputElement>('place-heading');
  private readonly status_ = byId('place-status');
  private readonly submit_ = byId<HTMLButtonElement>('place-submit');
  private readonly open_ = byId<HTMLButtonElement>('place-start');
  private plan_: FloorPlan | null = null;
  private image_: HTMLImageElement | null = null;
  private placement_: Placement | null = null;
  private robots_: RobotState[] = [];
  private running_ = false;
  private busy_ = false;
  private press_: { x: number; y: number } | null = null;

  constructor(private readonly options: StartDialogOptions) {
    this.open_.addEventListener('click', () => void this.open());
    byId('place-close').addEventListener('click', () => this.dialog_.close());
    this.submit_.addEventListener('click', () => void this.place());
    for (const input of [this.x_, this.y_, this.heading_]) {
      input.addEventListener('input', () => this.draw_());
    }
    this.canvas_.addEventListener('pointerdown', (e) => this.onDown_(e));
    this.canvas_.addEventListener('pointermove', (e) => this.onMove_(e));
    this.canvas_.addEventListener('pointerup', (e) => this.onUp_(e));
    this.render_();
  }

  /** The fleet state's placement and robots (every fleet message). */
  update(placement: Placement | null, robots: RobotState[], missionRunning: boolean): void {
    const changed =
      placement?.id !== this.placement_?.id || placement?.state !== this.placement_?.state;
    this.placement_ = placement;
    this.robots_ = robots;
    this.running_ = missionRunning;
    if (changed && placement && placement.state !== 'placing' && this.dialog_.open) {
      this.options.notify(
        placement.state === 'placed' ? 'info' : 'error',
        `Start area ${placement.state}: ${placement.message}`,
      );
    }
    this.render_();
    if (this.dialog_.open) this.draw_();
  }

  async open(): Promise<void> {
    this.dialog_.showModal();
    this.render_();
    try {
      const status = await api.placement();
      this.plan_ = status.floor_plan;
      if (status.placement) this.placement_ = status.placement;
      if (this.plan_ && !this.image_) this.image_ = await loadImage(await api.floorPlan());
    } catch (e) {
      this.options.notify('error', `Floor plan: ${describeError(e)}`);
    }
    this.render_();
    this.draw_();
  }

  private readPose_(): { x: number; y: number; theta: number | null } | string {
    const x = Number(this.x_.value);
    const y = Number(this.y_.value);
    if (this.x_.value.trim() === '' || !Number.isFinite(x)) return 'x: a number of metres';
    if (this.y_.value.trim() === '' || !Number.isFinite(y)) return 'y: a number of metres';
    const h = this.heading_.value.trim();
    if (h === '') return { x, y, theta: null };
    const deg = Number(h);
    if (!Number.isFinite(deg) || Math.abs(deg) > 360) return 'Heading: degrees, -360..360, or empty';
    return { x, y, theta: (deg * Math.PI) / 180 };
  }

  async place(): Promise<void> {
    if (this.busy_ || this.running_ || this.placement_?.state === 'placing') return;
    const pose = this.readPose_();
    if (typeof pose === 'string') {
      this.showStatus_(pose, 'error');
      return;
    }
    this.busy_ = true;
    this.render_();
    try {
      this.placement_ = await api.place(pose);
      this.options.onPlacement(this.placement_);
      this.showStatus_(`Placing the robots near (${pose.x.toFixed(2)}, ${pose.y.toFixed(2)})…`, 'placing');
    } catch (e) {
      this.showStatus_(describeError(e), 'error');
    } finally {
      this.busy_ = false;
      this.render_();
    }
  }

  private render_(): void {
    const p = this.placement_;
    const placing = p?.state === 'placing';
    this.open_.disabled = this.running_;
    this.open_.title = this.running_ ? 'The start area can only be moved before a start' : '';
    this.submit_.disabled = this.busy_ || this.running_ || placing;
    if (this.busy_) return;
    if (!p) {
      this.showStatus_(
        this.plan_ ? 'Click the floor plan (drag for the heading) or type a pose.' : 'Type a pose.',
        '',
      );
    } else if (placing) {
      this.showStatus_(`Placement ${p.id}: placing the robots…`, 'placing');
    } else {
      this.showStatus_(`Placement ${p.id} ${p.state}: ${p.message}`, p.state === 'placed' ? 'placed' : 'error');
    }
  }

  private showStatus_(text: string, kind: string): void {
    setText(this.status_, text);
    this.status_.dataset['state'] = kind;
  }

  // --- the floor plan: world <-> canvas ---

  private scale_(): { s: number; ox: number; oy: number } | null {
    const plan = this.plan_;
    if (!plan) return null;
    const s = Math.min(this.canvas_.width / plan.width, this.canvas_.height / plan.height);
    return { s, ox: (this.canvas_.width - plan.width * s) / 2, oy: (this.canvas_.height - plan.height * s) / 2 };
  }

  private toCanvas_(x: number, y: number): [number, number] | null {
    const plan = this.plan_;
    const k = this.scale_();
    if (!plan || !k) return null;
    const col = (x - plan.origin[0]) / plan.resolution;
    const row = plan.height - (y - plan.origin[1]) / plan.resolution;
    return [k.ox + col * k.s, k.oy + row * k.s];
  }

  private toWorld_(cx: number, cy: number): [number, number] | null {
    const plan = this.plan_;
    const k = this.scale_();
    if (!plan || !k) return null;
    const col = (cx - k.ox) / k.s;
    const row = (cy - k.oy) / k.s;
    return [plan.origin[0] + col * plan.resolution, plan.origin[1] + (plan.height - row) * plan.resolution];
  }

  private eventPoint_(e: PointerEvent): { x: number; y: number } {
    const r = this.canvas_.getBoundingClientRect();
    return {
      x: ((e.clientX - r.left) * this.canvas_.width) / r.width,
      y: ((e.clientY - r.top) * this.canvas_.height) / r.height,
    };
  }

  private onDown_(e: PointerEvent): void {
    if (!this.plan_) return;
    this.press_ = this.eventPoint_(e);
    this.canvas_.setPointerCapture(e.pointerId);
    const w = this.toWorld_(this.press_.x, this.press_.y);
    if (w) {
      this.x_.value = w[0].toFixed(2);
      this.y_.value = w[1].toFixed(2);
      this.heading_.value = '';
    }
    this.draw_();
  }

  private onMove_(e: PointerEvent): void {
    if (!this.press_) return;
    const p = this.eventPoint_(e);
    const dx = p.x - this.press_.x;
    const dy = p.y - this.press_.y;
    if (Math.hypot(dx, dy) < DRAG_PX) return;
    // Canvas y points down, the mission frame's y up.
    this.heading_.value = ((Math.atan2(-dy, dx) * 180) / Math.PI).toFixed(0);
    this.draw_();
  }

  private onUp_(e: PointerEvent): void {
    this.onMove_(e);
    this.press_ = null;
  }

  private draw_(): void {
    const ctx = this.canvas_.getContext('2d');
    if (!ctx) return;
    ctx.fillStyle = '#0d1117';
    ctx.fillRect(0, 0, this.canvas_.width, this.canvas_.height);
    const plan = this.plan_;
    const k = this.scale_();
    if (!plan || !k) {
      ctx.fillStyle = '#8b949e';
      ctx.font = '13px sans-serif';
      ctx.fillText('No floor plan from the station: type a pose.', 16, 28);
      return;
    }
    if (this.image_) {
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(this.image_, k.ox, k.oy, plan.width * k.s, plan.height * k.s);
    }
    // The robots where they are now.
    for (const r of this.robots_) {
      const c = this.toCanvas_(r.x, r.y);
      if (c) drawPose(ctx, c, r.theta, r.alive ? '#58a6ff' : '#6e7681', 5);
    }
    // The placed starts.
    const p = this.placement_;
    if (p?.state === 'placed') {
      for (const s of p.starts) {
        const c = this.toCanvas_(s[0], s[1]);
        if (c) drawPose(ctx, c, s[2], '#3fb950', 4);
      }
    }
    // The operator's pick.
    const pose = this.readPose_();
    if (typeof pose !== 'string') {
      const c = this.toCanvas_(pose.x, pose.y);
      if (c) {
        ctx.strokeStyle = '#f0883e';
        ctx.lineWidth = 2;
        ctx.beginPath();
        ctx.arc(c[0], c[1], 9, 0, 2 * Math.PI);
        ctx.stroke();
        if (pose.theta !== null) drawPose(ctx, c, pose.theta, '#f0883e', 0, 22);
      }
    }
  }
}

function drawPose(
  ctx: CanvasRenderingContext2D,
  c: [number, number],
  theta: number,
  colour: string,
  radius: number,
  arrow = 10,
): void {
  ctx.fillStyle = colour;
  ctx.strokeStyle = colour;
  ctx.lineWidth = 2;
  if (radius > 0) {
    ctx.beginPath();
    ctx.arc(c[0], c[1], radius, 0, 2 * Math.PI);
    ctx.fill();
  }
  ctx.beginPath();
  ctx.moveTo(c[0], c[1]);
  ctx.lineTo(c[0] + arrow * Math.cos(theta), c[1] - arrow * Math.sin(theta));
  ctx.stroke();
}

function loadImage(blob: Blob): Promise<HTMLImageElement> {
  return new Promise((resolve, reject) => {
    const img = new Image();
    const url = URL.createObjectURL(blob);
    img.onload = () => {
      URL.revokeObjectURL(url);
      resolve(img);
    };
    img.onerror = () => {
      URL.revokeObjectURL(url);
      reject(new Error('the floor plan image did not decode'));
    };
    img.src = url;
  });
}
