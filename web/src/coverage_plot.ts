// Explored area (or coverage % when the server has a reference map) over mission time.
import { setText } from './dom';
import { formatArea, formatPercent } from './format';

export interface CoverageSample {
  /** seconds since the mission started */
  elapsed: number;
  m2: number;
  fraction: number | null;
}

export class CoveragePlot {
  private samples_: CoverageSample[] = [];
  private timeLimit_ = 1800;
  private cursor_: number | null = null;
  private readonly ctx_: CanvasRenderingContext2D;
  private w_ = 1;
  private h_ = 1;
  private dpr_ = 1;
  private frame_ = 0;

  /** `title` names what is plotted, `latest` shows the newest value. */
  constructor(
    private readonly canvas: HTMLCanvasElement,
    private readonly title: HTMLElement,
    private readonly latest: HTMLElement,
  ) {
    const ctx = canvas.getContext('2d');
    if (!ctx) throw new Error('coverage plot: no 2D canvas context');
    this.ctx_ = ctx;
    new ResizeObserver(() => this.resize_()).observe(canvas);
    this.resize_();
  }

  get samples(): readonly CoverageSample[] {
    return this.samples_;
  }

  reset(timeLimitS: number): void {
    this.samples_ = [];
    this.timeLimit_ = timeLimitS > 0 ? timeLimitS : 1800;
    this.cursor_ = null;
    this.invalidate();
  }

  setTimeLimit(s: number): void {
    if (s > 0 && s !== this.timeLimit_) {
      this.timeLimit_ = s;
      this.invalidate();
    }
  }

  /** Adds a sample, keeping the series sorted and free of duplicate times. */
  add(sample: CoverageSample): void {
    const n = this.samples_.length;
    if (n === 0 || sample.elapsed > this.samples_[n - 1]!.elapsed) this.samples_.push(sample);
    else {
      const i = this.samples_.findIndex((s) => s.elapsed >= sample.elapsed);
      if (this.samples_[i]!.elapsed === sample.elapsed) this.samples_[i] = sample;
      else this.samples_.splice(i, 0, sample);
    }
    this.invalidate();
  }

  /** A vertical marker (replay time), or null. */
  setCursor(elapsed: number | null): void {
    this.cursor_ = elapsed;
    this.invalidate();
  }

  invalidate(): void {
    if (this.frame_) return;
    this.frame_ = requestAnimationFrame(() => {
      this.frame_ = 0;
      this.draw_();
    });
  }

  private resize_(): void {
    const r = this.canvas.getBoundingClientRect();
    this.w_ = Math.max(1, r.width);
    this.h_ = Math.max(1, r.height);
    this.dpr_ = window.devicePixelRatio || 1;
    this.canvas.width = Math.round(this.w_ * this.dpr_);
    this.canvas.height = Math.round(this.h_ * this.dpr_);
    this.invalidate();
  }

  private draw_(): void {
    const ctx = this.ctx_;
    ctx.setTransform(this.dpr_, 0, 0, this.dpr_, 0, 0);
    ctx.clearRect(0, 0, this.w_, this.h_);
    const useFraction = this.samples_.some((s) => s.fraction !== null);
    const value = (s: CoverageSample) => (useFraction ? (s.fraction ?? 0) * 100 : s.m2);
    const last = this.samples_[this.samples_.length - 1];
    const tMax = Math.max(this.timeLimit_, last?.elapsed ?? 0);
    const vMaxRaw = useFraction ? 100 : Math.max(10, ...this.samples_.map(value));
    const vMax = useFraction ? 100 : niceCeil(vMaxRaw * 1.1);
    setText(this.title, useFraction ? 'Coverage' : 'Explored area');
    setText(
      this.latest,
      last
        ? useFraction
          ? `${formatPercent(last.fraction, 1)} · ${formatArea(last.m2)}`
          : formatArea(last.m2)
        : '',
    );

    const left = 44;
    const right = 10;
    const top = 10;
    const bottom = 20;
    const pw = Math.max(1, this.w_ - left - right);
    const ph = Math.max(1, this.h_ - top - bottom);
    const X = (t: number) => left + (t / tMax) * pw;
    const Y = (v: number) => top + ph - (v / vMax) * ph;

    // Grid and axes.
    ctx.font = '10px system-ui, sans-serif';
    ctx.fillStyle = '#8b9199';
    ctx.strokeStyle = 'rgba(255,255,255,0.07)';
    ctx.lineWidth = 1;
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    for (let k = 0; k <= 4; ++k) {
      const v = (vMax * k) / 4;
      const y = Math.round(Y(v)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(left, y);
      ctx.lineTo(left + pw, y);
      ctx.stroke();
      ctx.fillText(useFraction ? `${Math.round(v)}%` : axisArea(v), left - 6, y);
    }
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    const stepMin = tMax <= 600 ? 2 : tMax <= 2400 ? 5 : 10;
    for (let m = 0; m * 60 <= tMax + 1e-6; m += stepMin) {
      const x = Math.round(X(m * 60)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + ph);
      ctx.stroke();
      ctx.fillText(`${m}′`, x, top + ph + 5);
    }
    // Time limit line.
    ctx.strokeStyle = 'rgba(229,72,77,0.6)';
    ctx.setLineDash([4, 3]);
    ctx.beginPath();
    ctx.moveTo(Math.round(X(this.timeLimit_)) + 0.5, top);
    ctx.lineTo(Math.round(X(this.timeLimit_)) + 0.5, top + ph);
    ctx.stroke();
    ctx.setLineDash([]);

    if (this.samples_.length === 0) {
      ctx.fillStyle = '#6b7178';
      ctx.textAlign = 'center';
      ctx.textBaseline = 'middle';
      ctx.fillText('no coverage samples yet', left + pw / 2, top + ph / 2);
    } else {
      // Area under the curve, then the line.
      ctx.beginPath();
      ctx.moveTo(X(this.samples_[0]!.elapsed), Y(0));
      for (const s of this.samples_) ctx.lineTo(X(s.elapsed), Y(value(s)));
      ctx.lineTo(X(last!.elapsed), Y(0));
      ctx.closePath();
      ctx.fillStyle = 'rgba(59,156,255,0.16)';
      ctx.fill();
      ctx.beginPath();
      this.samples_.forEach((s, i) => {
        if (i === 0) ctx.moveTo(X(s.elapsed), Y(value(s)));
        else ctx.lineTo(X(s.elapsed), Y(value(s)));
      });
      ctx.strokeStyle = '#3b9cff';
      ctx.lineWidth = 1.75;
      ctx.stroke();
      ctx.fillStyle = '#3b9cff';
      ctx.beginPath();
      ctx.arc(X(last!.elapsed), Y(value(last!)), 3, 0, 2 * Math.PI);
      ctx.fill();
    }
    if (this.cursor_ !== null) {
      ctx.strokeStyle = '#ffb224';
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.moveTo(X(this.cursor_), top);
      ctx.lineTo(X(this.cursor_), top + ph);
      ctx.stroke();
    }
    ctx.strokeStyle = 'rgba(255,255,255,0.18)';
    ctx.lineWidth = 1;
    ctx.strokeRect(left + 0.5, top + 0.5, pw - 1, ph - 1);
  }
}

function niceCeil(v: number): number {
  const p = Math.pow(10, Math.floor(Math.log10(v)));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= v) return m * p;
  return 10 * p;
}

function axisArea(v: number): string {
  return v >= 1000 ? `${(v / 1000).toFixed(1)}k` : `${Math.round(v)}`;
}
