// The map canvas: occupancy tiles (each rendered once per version into its own 64×64
// canvas), robots, trails, planned paths, targets and frontiers, in the mission frame with
// y up. Pan by dragging, zoom with the wheel around the cursor, fit to the known map.
import { robotColor } from './colors';
import { el } from './dom';
import type { TileStore, MapBounds } from './tile_store';
import { tileKey } from './tile_store';
import type { TrailStore } from './trails';
import { TILE_SIZE, UNKNOWN_CELL, type Point, type Tile } from './types';

export interface RobotMarker {
  id: number;
  x: number;
  y: number;
  theta: number;
  alive: boolean;
  mode: string;
}

/** Issue 15 §4: how an overlay (semantic_layers.ts) maps the mission frame to the canvas. */
export interface MapProjection {
  toScreenX(x: number): number;
  toScreenY(y: number): number;
  /** CSS px per metre. */
  scale: number;
}
/** Extra layers drawn over the map, after the tiles (issue 15 §4: semantic_layers.ts; issue 16: objects.ts). */
export interface MapOverlay {
  draw(ctx: CanvasRenderingContext2D, view: MapProjection): void;
  /** A click at (x, y) in the mission frame that hit no robot; true if the overlay took it. */
  click?(x: number, y: number): boolean;
}

/** What the view draws; the live page and the replay each provide one. */
export interface MapScene {
  tiles: TileStore;
  robots: readonly RobotMarker[];
  trails: TrailStore | null;
  /** Draw only trail points with t ≤ this (replay); undefined = all. */
  trailsUntil?: number;
  paths: ReadonlyMap<number, readonly Point[]>;
  targets: ReadonlyMap<number, Point>;
  frontiers: readonly Point[];
}

export function emptyScene(tiles: TileStore): MapScene {
  return { tiles, robots: [], trails: null, paths: new Map(), targets: new Map(), frontiers: [] };
}

// Cell colours: unknown mid grey, free light, occupied dark, linear in the probability.
const UNKNOWN_RGB = [0x5b, 0x60, 0x68];
const FREE_RGB = [0xe8, 0xea, 0xed];
const OCC_RGB = [0x14, 0x17, 0x1c];
const BACKGROUND = '#1d2127';

function buildLut(): Uint32Array {
  const lut = new Uint32Array(256);
  const pack = (r: number, g: number, b: number) =>
    ((0xff << 24) | (b << 16) | (g << 8) | r) >>> 0; // ImageData is RGBA bytes; LE u32
  for (let v = 0; v < 256; ++v) {
    if (v === UNKNOWN_CELL) {
      lut[v] = pack(UNKNOWN_RGB[0]!, UNKNOWN_RGB[1]!, UNKNOWN_RGB[2]!);
      continue;
    }
    const p = Math.min(v, 100) / 100;
    const c = [0, 1, 2].map((k) => Math.round(FREE_RGB[k]! + (OCC_RGB[k]! - FREE_RGB[k]!) * p));
    lut[v] = pack(c[0]!, c[1]!, c[2]!);
  }
  return lut;
}
const LUT = buildLut();

interface CachedTile {
  version: number;
  canvas: HTMLCanvasElement;
}

const MIN_SCALE = 1.5; // px per metre
const MAX_SCALE = 600;
const FIT_TOP_INSET_PX = 48; // the toolbar floats over the top of the canvas

export interface MapViewOptions {
  /** Called when the operator clicks a robot on the map. */
  onRobotClick?(id: number): void;
}

/** Owned by the page; draws on requestAnimationFrame when something changed. */
export class MapView {
  private scene_: MapScene;
  private readonly ctx_: CanvasRenderingContext2D;
  private readonly cache_ = new Map<string, CachedTile>();
  private cacheGeneration_ = -1;
  private cacheStore_: TileStore | null = null;
  private cx_ = 0; // world point at the canvas centre
  private cy_ = 0;
  private scale_ = 20; // CSS px per metre
  private cssW_ = 1;
  private cssH_ = 1;
  private dpr_ = 1;
  private frame_ = 0;
  private userMoved_ = false;
  private lastAutoFitMs_ = 0;
  private selected_: number | null = null;
  private follow_ = false;
  private drag_: { x: number; y: number; startX: number; startY: number; id: number } | null =
    null;
  private readonly coords_: HTMLElement;
  private readonly followBtn_: HTMLButtonElement;
  private layers_ = { trails: true, paths: true, frontiers: true };
  private readonly overlays_: MapOverlay[] = []; // Issue 15 §4.

  constructor(
    private readonly canvas: HTMLCanvasElement,
    container: HTMLElement,
    scene: MapScene,
    private readonly options: MapViewOptions = {},
  ) {
    this.scene_ = scene;
    const ctx = canvas.getContext('2d', { alpha: false });
    if (!ctx) throw new Error('map: no 2D canvas context');
    this.ctx_ = ctx;

    const btn = (id: string, label: string, title: string, onClick: () => void) => {
      const b = el('button', { id, type: 'button', class: 'tool', title }, label);
      b.addEventListener('click', onClick);
      return b;
    };
    const toggle = (key: keyof MapView['layers_'], label: string) => {
      const input = el('input', { type: 'checkbox', 'data-layer': key, checked: true });
      input.addEventListener('change', () => {
        this.layers_[key] = input.checked;
        this.invalidate();
      });
      return el('label', { class: 'tool-check' }, input, label);
    };
    this.followBtn_ = btn('map-follow', 'Follow', 'Keep the selected robot centred', () =>
      this.setFollow(!this.follow_),
    );
    this.followBtn_.disabled = true;
    container.append(
      el(
        'div',
        { class: 'map-toolbar' },
        btn('map-fit', 'Fit', 'Fit the view to the map', () => this.fit(true)),
        btn('map-zoom-in', '+', 'Zoom in', () => this.zoomAt(this.cssW_ / 2, this.cssH_ / 2, 1.4)),
        btn('map-zoom-out', '−', 'Zoom out', () =>
          this.zoomAt(this.cssW_ / 2, this.cssH_ / 2, 1 / 1.4),
        ),
        this.followBtn_,
        el('span', { class: 'tool-sep' }),
        toggle('trails', 'Trails'),
        toggle('paths', 'Paths'),
        toggle('frontiers', 'Frontiers'),
      ),
    );
    this.coords_ = el('div', { class: 'map-coords', id: 'map-coords' }, '');
    container.append(this.coords_);

    new ResizeObserver(() => this.resize_()).observe(container);
    this.resize_();
    this.bindInput_();
  }

  get scene(): MapScene {
    return this.scene_;
  }

  setScene(scene: MapScene): void {
    const storeChanged = scene.tiles !== this.scene_.tiles;
    this.scene_ = scene;
    if (storeChanged) this.userMoved_ = false;
    this.invalidate();
  }

  /** Highlights a robot (null = none). */
  select(id: number | null): void {
    this.selected_ = id;
    this.followBtn_.disabled = id === null;
    if (id === null) this.setFollow(false);
    this.invalidate();
  }

  setFollow(on: boolean): void {
    this.follow_ = on && this.selected_ !== null;
    this.followBtn_.classList.toggle('active', this.follow_);
    if (this.follow_) this.userMoved_ = true;
    this.invalidate();
  }

  /** Centres the view on a robot without changing the zoom. */
  centreOn(x: number, y: number): void {
    this.cx_ = x;
    this.cy_ = y;
    this.userMoved_ = true;
    this.invalidate();
  }

  /** Fits the view to the known map and the robots. `explicit` = the operator asked. */
  fit(explicit = false): void {
    const b = this.sceneBounds_();
    if (explicit) {
      this.userMoved_ = false;
      this.setFollow(false);
    }
    if (!b) {
      this.invalidate();
      return;
    }
    const w = Math.max(b.maxX - b.minX, 2);
    const h = Math.max(b.maxY - b.minY, 2);
    const pad = 1.1;
    const top = FIT_TOP_INSET_PX;
    const usableH = Math.max(1, this.cssH_ - top);
    this.scale_ = clamp(Math.min(this.cssW_ / (w * pad), usableH / (h * pad)), MIN_SCALE, MAX_SCALE);
    this.cx_ = (b.minX + b.maxX) / 2;
    // Centre the map in the area below the toolbar.
    this.cy_ = (b.minY + b.maxY) / 2 + top / (2 * this.scale_);
    this.invalidate();
  }

  /** Issue 15 §4: draws `overlay` over the map from now on. */
  addOverlay(overlay: MapOverlay): void {
    this.overlays_.push(overlay);
    this.invalidate();
  }

  /** Schedules one redraw. */
  invalidate(): void {
    if (this.frame_) return;
    this.frame_ = requestAnimationFrame(() => {
      this.frame_ = 0;
      this.draw_();
    });
  }

  // ---- coordinates ----

  private toScreenX(x: number): number {
    return (x - this.cx_) * this.scale_ + this.cssW_ / 2;
  }
  private toScreenY(y: number): number {
    return this.cssH_ / 2 - (y - this.cy_) * this.scale_; // y up in the mission frame
  }
  private toWorld(sx: number, sy: number): Point {
    return [
      (sx - this.cssW_ / 2) / this.scale_ + this.cx_,
      (this.cssH_ / 2 - sy) / this.scale_ + this.cy_,
    ];
  }

  zoomAt(sx: number, sy: number, factor: number): void {
    const [wx, wy] = this.toWorld(sx, sy);
    this.scale_ = clamp(this.scale_ * factor, MIN_SCALE, MAX_SCALE);
    // Keep the world point under the cursor fixed.
    this.cx_ = wx - (sx - this.cssW_ / 2) / this.scale_;
    this.cy_ = wy - (this.cssH_ / 2 - sy) / this.scale_;
    this.userMoved_ = true;
    this.invalidate();
  }

  private sceneBounds_(): MapBounds | null {
    let b = this.scene_.tiles.knownBounds();
    for (const r of this.scene_.robots) {
      if (!b) b = { minX: r.x, minY: r.y, maxX: r.x, maxY: r.y };
      else {
        b.minX = Math.min(b.minX, r.x);
        b.minY = Math.min(b.minY, r.y);
        b.maxX = Math.max(b.maxX, r.x);
        b.maxY = Math.max(b.maxY, r.y);
      }
    }
    return b;
  }

  private resize_(): void {
    const rect = this.canvas.getBoundingClientRect();
    this.cssW_ = Math.max(1, rect.width);
    this.cssH_ = Math.max(1, rect.height);
    this.dpr_ = window.devicePixelRatio || 1;
    this.canvas.width = Math.round(this.cssW_ * this.dpr_);
    this.canvas.height = Math.round(this.cssH_ * this.dpr_);
    if (!this.userMoved_) this.fit();
    this.invalidate();
  }

  private bindInput_(): void {
    const c = this.canvas;
    c.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      c.setPointerCapture(e.pointerId);
      this.drag_ = { x: e.offsetX, y: e.offsetY, startX: e.offsetX, startY: e.offsetY, id: e.pointerId };
      c.classList.add('dragging');
    });
    c.addEventListener('pointermove', (e) => {
      const [wx, wy] = this.toWorld(e.offsetX, e.offsetY);
      this.coords_.textContent = `x ${wx.toFixed(2)}  y ${wy.toFixed(2)} m`;
      const d = this.drag_;
      if (!d || d.id !== e.pointerId) return;
      const dx = e.offsetX - d.x;
      const dy = e.offsetY - d.y;
      d.x = e.offsetX;
      d.y = e.offsetY;
      if (Math.abs(e.offsetX - d.startX) + Math.abs(e.offsetY - d.startY) < 4) return;
      this.cx_ -= dx / this.scale_;
      this.cy_ += dy / this.scale_;
      this.userMoved_ = true;
      this.setFollow(false);
      this.invalidate();
    });
    const end = (e: PointerEvent) => {
      const d = this.drag_;
      if (!d || d.id !== e.pointerId) return;
      this.drag_ = null;
      c.classList.remove('dragging');
      if (Math.abs(e.offsetX - d.startX) + Math.abs(e.offsetY - d.startY) < 4) {
        const id = this.hitRobot_(e.offsetX, e.offsetY);
        if (id !== null) this.options.onRobotClick?.(id);
        else {
          const [wx, wy] = this.toWorld(e.offsetX, e.offsetY);
          for (const o of this.overlays_) if (o.click?.(wx, wy)) break;
        }
      }
    };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    c.addEventListener('pointerleave', () => (this.coords_.textContent = ''));
    c.addEventListener(
      'wheel',
      (e) => {
        e.preventDefault();
        const delta = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY;
        this.zoomAt(e.offsetX, e.offsetY, Math.exp(-delta * 0.0015));
      },
      { passive: false },
    );
    c.addEventListener('dblclick', () => this.fit(true));
  }

  private robotSize_(): number {
    return clamp(0.5 * this.scale_, 13, 36);
  }

  private hitRobot_(sx: number, sy: number): number | null {
    const r2 = (this.robotSize_() * 0.8) ** 2;
    let best: number | null = null;
    let bestD = Infinity;
    for (const r of this.scene_.robots) {
      const dx = this.toScreenX(r.x) - sx;
      const dy = this.toScreenY(r.y) - sy;
      const d = dx * dx + dy * dy;
      if (d < r2 && d < bestD) {
        bestD = d;
        best = r.id;
      }
    }
    return best;
  }

  // ---- drawing ----

  private tileCanvas_(tile: Tile): HTMLCanvasElement {
    const store = this.scene_.tiles;
    if (this.cacheStore_ !== store || this.cacheGeneration_ !== store.generation) {
      this.cache_.clear();
      this.cacheStore_ = store;
      this.cacheGeneration_ = store.generation;
    }
    const key = tileKey(tile.tx, tile.ty);
    let entry = this.cache_.get(key);
    if (entry && entry.version === tile.version) return entry.canvas;
    if (!entry) {
      const canvas = document.createElement('canvas');
      canvas.width = TILE_SIZE;
      canvas.height = TILE_SIZE;
      entry = { version: -1, canvas };
      this.cache_.set(key, entry);
    }
    const ctx = entry.canvas.getContext('2d');
    if (ctx) {
      const image = ctx.createImageData(TILE_SIZE, TILE_SIZE);
      const px = new Uint32Array(image.data.buffer);
      const cells = tile.cells;
      for (let j = 0; j < TILE_SIZE; ++j) {
        // Row 0 of the tile is its lowest y: the bottom row of the image.
        const src = j * TILE_SIZE;
        const dst = (TILE_SIZE - 1 - j) * TILE_SIZE;
        for (let i = 0; i < TILE_SIZE; ++i) px[dst + i] = LUT[cells[src + i]!]!;
      }
      ctx.putImageData(image, 0, 0);
    }
    entry.version = tile.version;
    return entry.canvas;
  }

  private draw_(): void {
    const now = performance.now();
    if (!this.userMoved_ && now - this.lastAutoFitMs_ > 1000 && this.scene_.tiles.size > 0) {
      // Until the operator moves the view, keep the growing map in frame.
      this.lastAutoFitMs_ = now;
      this.fit();
    }
    if (this.follow_ && this.selected_ !== null) {
      const r = this.scene_.robots.find((m) => m.id === this.selected_);
      if (r) {
        this.cx_ = r.x;
        this.cy_ = r.y;
      }
    }
    const ctx = this.ctx_;
    ctx.setTransform(this.dpr_, 0, 0, this.dpr_, 0, 0);
    ctx.fillStyle = BACKGROUND;
    ctx.fillRect(0, 0, this.cssW_, this.cssH_);

    this.drawTiles_(ctx);
    if (this.overlays_.length) {
      const view: MapProjection = {
        toScreenX: (x) => this.toScreenX(x),
        toScreenY: (y) => this.toScreenY(y),
        scale: this.scale_,
      };
      for (const o of this.overlays_) o.draw(ctx, view);
    }
    this.drawAxes_(ctx);
    if (this.layers_.frontiers) this.drawFrontiers_(ctx);
    if (this.layers_.trails) this.drawTrails_(ctx);
    if (this.layers_.paths) this.drawPaths_(ctx);
    this.drawRobots_(ctx);
    this.drawScaleBar_(ctx);
  }

  private drawTiles_(ctx: CanvasRenderingContext2D): void {
    ctx.imageSmoothingEnabled = false;
    for (const tile of this.scene_.tiles.tiles()) {
      const side = TILE_SIZE * tile.resolution;
      const x0 = tile.tx * side;
      const y1 = (tile.ty + 1) * side;
      const sx = this.toScreenX(x0);
      const sy = this.toScreenY(y1);
      const size = side * this.scale_;
      if (sx > this.cssW_ || sy > this.cssH_ || sx + size < 0 || sy + size < 0) continue;
      // Snap to device pixels and overlap by a hair so tile seams never show.
      ctx.drawImage(this.tileCanvas_(tile), sx, sy, size + 0.5, size + 0.5);
    }
  }

  private drawAxes_(ctx: CanvasRenderingContext2D): void {
    const ox = this.toScreenX(0);
    const oy = this.toScreenY(0);
    const len = 18;
    ctx.lineWidth = 2;
    ctx.strokeStyle = '#e5484d';
    ctx.beginPath();
    ctx.moveTo(ox, oy);
    ctx.lineTo(ox + len, oy);
    ctx.stroke();
    ctx.strokeStyle = '#30a46c';
    ctx.beginPath();
    ctx.moveTo(ox, oy);
    ctx.lineTo(ox, oy - len);
    ctx.stroke();
  }

  private drawFrontiers_(ctx: CanvasRenderingContext2D): void {
    const pts = this.scene_.frontiers;
    if (pts.length === 0) return;
    ctx.fillStyle = '#ffb224';
    ctx.strokeStyle = 'rgba(20,23,28,0.9)';
    ctx.lineWidth = 1;
    const r = 4;
    ctx.beginPath();
    for (const [x, y] of pts) {
      const sx = this.toScreenX(x);
      const sy = this.toScreenY(y);
      ctx.moveTo(sx, sy - r);
      ctx.lineTo(sx + r, sy);
      ctx.lineTo(sx, sy + r);
      ctx.lineTo(sx - r, sy);
      ctx.closePath();
    }
    ctx.fill();
    ctx.stroke();
  }

  private drawTrails_(ctx: CanvasRenderingContext2D): void {
    const trails = this.scene_.trails;
    if (!trails) return;
    const until = this.scene_.trailsUntil ?? Infinity;
    ctx.lineWidth = 2;
    ctx.lineJoin = 'round';
    ctx.lineCap = 'round';
    ctx.globalAlpha = 0.6;
    for (const [id, trail] of trails.entries()) {
      if (trail.length < 6) continue;
      ctx.strokeStyle = robotColor(id);
      ctx.beginPath();
      ctx.moveTo(this.toScreenX(trail[1]!), this.toScreenY(trail[2]!));
      for (let k = 3; k < trail.length; k += 3) {
        if (trail[k]! > until) break;
        ctx.lineTo(this.toScreenX(trail[k + 1]!), this.toScreenY(trail[k + 2]!));
      }
      ctx.stroke();
    }
    ctx.globalAlpha = 1;
  }

  private drawPaths_(ctx: CanvasRenderingContext2D): void {
    const robots = new Map(this.scene_.robots.map((r) => [r.id, r]));
    ctx.lineWidth = 1.5;
    ctx.setLineDash([5, 4]);
    for (const [id, path] of this.scene_.paths) {
      if (path.length === 0) continue;
      const r = robots.get(id);
      ctx.strokeStyle = robotColor(id);
      ctx.beginPath();
      if (r) ctx.moveTo(this.toScreenX(r.x), this.toScreenY(r.y));
      else ctx.moveTo(this.toScreenX(path[0]![0]), this.toScreenY(path[0]![1]));
      for (const [x, y] of path) ctx.lineTo(this.toScreenX(x), this.toScreenY(y));
      ctx.stroke();
    }
    ctx.setLineDash([]);
    for (const [id, [x, y]] of this.scene_.targets) {
      const sx = this.toScreenX(x);
      const sy = this.toScreenY(y);
      ctx.strokeStyle = 'rgba(20,23,28,0.85)';
      ctx.lineWidth = 4;
      ctx.beginPath();
      ctx.arc(sx, sy, 7, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.strokeStyle = robotColor(id);
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(sx, sy, 7, 0, 2 * Math.PI);
      ctx.moveTo(sx - 11, sy);
      ctx.lineTo(sx - 3, sy);
      ctx.moveTo(sx + 3, sy);
      ctx.lineTo(sx + 11, sy);
      ctx.moveTo(sx, sy - 11);
      ctx.lineTo(sx, sy - 3);
      ctx.moveTo(sx, sy + 3);
      ctx.lineTo(sx, sy + 11);
      ctx.stroke();
    }
  }

  private drawRobots_(ctx: CanvasRenderingContext2D): void {
    const size = this.robotSize_();
    ctx.font = '600 11px system-ui, sans-serif';
    ctx.textBaseline = 'middle';
    for (const r of this.scene_.robots) {
      const sx = this.toScreenX(r.x);
      const sy = this.toScreenY(r.y);
      if (sx < -50 || sy < -50 || sx > this.cssW_ + 50 || sy > this.cssH_ + 50) continue;
      const colour = r.alive ? robotColor(r.id) : '#8b8d98';
      if (r.id === this.selected_) {
        ctx.strokeStyle = '#ffffff';
        ctx.lineWidth = 2;
        ctx.beginPath();
        ctx.arc(sx, sy, size * 0.95, 0, 2 * Math.PI);
        ctx.stroke();
        ctx.strokeStyle = colour;
        ctx.globalAlpha = 0.35;
        ctx.lineWidth = 6;
        ctx.beginPath();
        ctx.arc(sx, sy, size * 0.95 + 4, 0, 2 * Math.PI);
        ctx.stroke();
        ctx.globalAlpha = 1;
      }
      // Screen y points down, so the screen angle is −theta.
      ctx.save();
      ctx.translate(sx, sy);
      ctx.rotate(-r.theta);
      ctx.beginPath();
      ctx.moveTo(size * 0.75, 0);
      ctx.lineTo(-size * 0.5, size * 0.45);
      ctx.lineTo(-size * 0.3, 0);
      ctx.lineTo(-size * 0.5, -size * 0.45);
      ctx.closePath();
      ctx.fillStyle = colour;
      ctx.fill();
      ctx.lineWidth = 1.5;
      ctx.strokeStyle = '#0d0f12';
      if (!r.alive) ctx.setLineDash([3, 2]);
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.restore();

      const label = String(r.id);
      const tw = ctx.measureText(label).width;
      const lx = sx + size * 0.6;
      const ly = sy - size * 0.6;
      ctx.fillStyle = 'rgba(13,15,18,0.85)';
      roundRect(ctx, lx, ly - 8, tw + 8, 16, 3);
      ctx.fill();
      ctx.fillStyle = colour;
      ctx.fillText(label, lx + 4, ly);
    }
  }

  private drawScaleBar_(ctx: CanvasRenderingContext2D): void {
    const targetPx = 110;
    const raw = targetPx / this.scale_;
    const pow = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * pow).find((v) => v * this.scale_ >= targetPx * 0.6) ?? pow;
    const px = step * this.scale_;
    const x = 14;
    const y = this.cssH_ - 18;
    ctx.fillStyle = 'rgba(13,15,18,0.75)';
    roundRect(ctx, x - 8, y - 26, Math.max(px + 16 + 44, 96), 36, 4);
    ctx.fill();
    ctx.strokeStyle = '#e8eaed';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x, y - 5);
    ctx.lineTo(x, y);
    ctx.lineTo(x + px, y);
    ctx.lineTo(x + px, y - 5);
    ctx.stroke();
    ctx.fillStyle = '#e8eaed';
    ctx.font = '11px system-ui, sans-serif';
    ctx.textBaseline = 'alphabetic';
    const label = step >= 1 ? `${step} m` : `${Math.round(step * 100)} cm`;
    ctx.fillText(label, x + px + 8, y + 1);
    ctx.fillStyle = '#9ba1a6';
    ctx.fillText(`${this.scale_.toFixed(1)} px/m`, x, y - 12);
  }
}

function clamp(v: number, lo: number, hi: number): number {
  return Math.min(hi, Math.max(lo, v));
}

function roundRect(ctx: CanvasRenderingContext2D, x: number, y: number, w: number, h: number, r: number) {
  ctx.beginPath();
  ctx.moveTo(x + r, y);
  ctx.arcTo(x + w, y, x + w, y + h, r);
  ctx.arcTo(x + w, y + h, x, y + h, r);
  ctx.arcTo(x, y + h, x, y, r);
  ctx.arcTo(x, y, x + w, y, r);
  ctx.closePath();
}
