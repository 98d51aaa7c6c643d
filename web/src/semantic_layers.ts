// The map's semantic layers (issue 15 §4): walls coloured by type (walls.geojson), rooms and
// corridors with their labels and areas, doors and the graph of spaces (topology.json), each
// with a toggle; clicking a room shows its area and doors. Live: both files are polled every
// 5 s while the mission runs (docs/api.md "topology.json": the station recomputes at most that
// often) and redrawn when the topology's version changes; once after the mission.
import { el } from './dom';
import type { MapOverlay, MapProjection } from './map_view';

export interface TopologySpace {
  id: number;
  kind: 'room' | 'corridor';
  polygon: [number, number][];
  area_m2: number;
  centroid: [number, number];
  label: string;
  doors?: number[];
}
export interface TopologyDoor {
  id: number;
  position: [number, number];
  yaw: number;
  width_m: number;
  spaces: [number, number];
}
export interface TopologyFile {
  frame: string;
  version?: number;
  spaces: TopologySpace[];
  doors: TopologyDoor[];
  edges: { from: number; to: number; door: number }[];
}
export interface WallFeature {
  type: 'Feature';
  geometry: { type: 'LineString'; coordinates: [number, number][] };
  properties: { id?: number | string; type?: string; confidence?: number; length_m?: number };
}
export interface WallsFile {
  type: 'FeatureCollection';
  features: WallFeature[];
}

/** Wall colours by `type`; any other string is grey. */
export const WALL_COLORS: Readonly<Record<string, string>> = {
  plaster: '#f5c542',
  brick: '#e5484d',
  glass: '#3dd6f5',
  unknown: '#b48cff',
};
export const WALL_OTHER = '#8a8f98';
export const ROOM_FILL = 'rgba(62, 130, 247, 0.30)';
export const CORRIDOR_FILL = 'rgba(48, 196, 120, 0.30)';
export const DOOR_COLOR = '#ff8b1f';
export const GRAPH_COLOR = '#e040fb';
const SELECTED_STROKE = '#ffffff';

type LayerKey = 'walls' | 'rooms' | 'doors' | 'graph';
const POLL_MS = 5000;

function inside(poly: readonly [number, number][], x: number, y: number): boolean {
  let odd = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i]!;
    const [xj, yj] = poly[j]!;
    if (yi > y !== yj > y && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) odd = !odd;
  }
  return odd;
}

export class SemanticLayers implements MapOverlay {
  private layers_: Record<LayerKey, boolean> = { walls: true, rooms: true, doors: true, graph: true };
  private topology_: TopologyFile | null = null;
  private walls_: WallsFile | null = null;
  private mission_: number | null = null;
  private timer_: ReturnType<typeof setInterval> | null = null;
  private selected_: number | null = null;
  private view_: MapProjection | null = null; // the last draw's, for toScreen()
  private readonly panel_: HTMLElement;

  constructor(
    container: HTMLElement,
    private readonly onChange: () => void,
  ) {
    const toggle = (key: LayerKey, label: string) => {
      const input = el('input', { type: 'checkbox', 'data-layer': key, checked: true });
      input.addEventListener('change', () => {
        this.layers_[key] = input.checked;
        this.onChange();
      });
      return el('label', { class: 'tool-check' }, input, label);
    };
    container.append(
      el(
        'div',
        { class: 'map-toolbar semantic-toolbar', id: 'semantic-toolbar' },
        toggle('walls', 'Walls'),
        toggle('rooms', 'Rooms'),
        toggle('doors', 'Doors'),
        toggle('graph', 'Graph'),
      ),
    );
    this.panel_ = el('div', { class: 'room-panel', id: 'room-panel', hidden: true });
    container.append(this.panel_);
  }

  /** Follows a mission: polls its files while it runs, loads them once after. */
  setMission(id: number, state: string): void {
    const running = state === 'running';
    if (id !== this.mission_) {
      this.mission_ = id;
      this.topology_ = null;
      this.walls_ = null;
      this.select_(null);
      void this.refresh();
    }
    if (running && !this.timer_) {
      this.timer_ = setInterval(() => void this.refresh(), POLL_MS);
    } else if (!running && this.timer_) {
      clearInterval(this.timer_);
      this.timer_ = null;
      void this.refresh(); // the final map's
    }
  }

  /** Sets the data directly (the replay, tests). */
  setData(topology: TopologyFile | null, walls: WallsFile | null): void {
    this.topology_ = topology;
    this.walls_ = walls;
    this.onChange();
  }

  get topology(): TopologyFile | null {
    return this.topology_;
  }

  get walls(): WallsFile | null {
    return this.walls_;
  }

  /** A mission-frame point in canvas CSS pixels at the last draw (null before one). */
  toScreen(x: number, y: number): [number, number] | null {
    return this.view_ ? [this.view_.toScreenX(x), this.view_.toScreenY(y)] : null;
  }

  async refresh(): Promise<void> {
    const id = this.mission_;
    if (id === null) return;
    const get = async <T>(name: string): Promise<T | null> => {
      try {
        const r = await fetch(`/api/v1/missions/${id}/${name}`, { credentials: 'same-origin' });
        return r.ok ? ((await r.json()) as T) : null; // 404: not there (yet)
      } catch {
        return null;
      }
    };
    const [topology, walls] = await Promise.all([
      get<TopologyFile>('topology.json'),
      get<WallsFile>('walls.geojson'),
    ]);
    if (id !== this.mission_) return; // superseded
    const changed =
      (topology?.version ?? -1) !== (this.topology_?.version ?? -1) ||
      (topology === null) !== (this.topology_ === null) ||
      (walls?.features.length ?? -1) !== (this.walls_?.features.length ?? -1);
    if (topology) this.topology_ = topology;
    if (walls) this.walls_ = walls;
    if (changed) {
      if (this.selected_ !== null) this.select_(this.selected_);
      this.onChange();
    }
  }

  draw(ctx: CanvasRenderingContext2D, v: MapProjection): void {
    this.view_ = v;
    const t = this.topology_;
    if (t && this.layers_.rooms) this.drawSpaces_(ctx, v, t);
    if (this.walls_ && this.layers_.walls) this.drawWalls_(ctx, v, this.walls_);
    if (t && this.layers_.graph) this.drawGraph_(ctx, v, t);
    if (t && this.layers_.doors) this.drawDoors_(ctx, v, t);
  }

  click(x: number, y: number): boolean {
    const t = this.topology_;
    if (!t || !this.layers_.rooms) return false;
    const hit = t.spaces.find((s) => inside(s.polygon, x, y));
    this.select_(hit ? hit.id : null);
    this.onChange();
    return hit !== undefined;
  }

  private select_(id: number | null): void {
    this.selected_ = id;
    const s = id === null ? undefined : this.topology_?.spaces.find((q) => q.id === id);
    if (!s) {
      this.panel_.hidden = true;
      this.panel_.replaceChildren();
      return;
    }
    const t = this.topology_!;
    const doors = t.doors.filter((d) => d.spaces[0] === s.id || d.spaces[1] === s.id);
    const other = (d: TopologyDoor) => {
      const o = d.spaces[0] === s.id ? d.spaces[1] : d.spaces[0];
      return t.spaces.find((q) => q.id === o)?.label ?? `space ${o}`;
    };
    this.panel_.replaceChildren(
      el('div', { class: 'room-title' }, `${s.label} (${s.kind})`),
      el('div', { class: 'room-area' }, `area ${s.area_m2.toFixed(1)} m²`),
      el('div', { class: 'room-doors' }, `${doors.length} door${doors.length === 1 ? '' : 's'}`),
      ...doors.map((d) =>
        el('div', { class: 'room-door' }, `door ${d.id}: ${d.width_m.toFixed(2)} m to ${other(d)}`),
      ),
    );
    this.panel_.hidden = false;
  }

  private drawSpaces_(ctx: CanvasRenderingContext2D, v: MapProjection, t: TopologyFile): void {
    for (const s of t.spaces) {
      if (s.polygon.length < 3) continue;
      ctx.beginPath();
      s.polygon.forEach(([x, y], i) =>
        i ? ctx.lineTo(v.toScreenX(x), v.toScreenY(y)) : ctx.moveTo(v.toScreenX(x), v.toScreenY(y)),
      );
      ctx.closePath();
      ctx.fillStyle = s.kind === 'corridor' ? CORRIDOR_FILL : ROOM_FILL;
      ctx.fill();
      if (s.id === this.selected_) {
        ctx.lineWidth = 2;
        ctx.strokeStyle = SELECTED_STROKE;
        ctx.stroke();
      }
    }
    if (v.scale < 4) return; // labels only when they fit
    ctx.font = '11px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.fillStyle = '#f2f4f7';
    for (const s of t.spaces) {
      const sx = v.toScreenX(s.centroid[0]);
      const sy = v.toScreenY(s.centroid[1]);
      ctx.fillText(s.label, sx, sy + 16);
      ctx.fillText(`${s.area_m2.toFixed(1)} m²`, sx, sy + 29);
    }
  }

  private drawWalls_(ctx: CanvasRenderingContext2D, v: MapProjection, w: WallsFile): void {
    ctx.lineWidth = Math.max(3, 0.12 * v.scale);
    ctx.lineCap = 'round';
    for (const f of w.features) {
      if (f.geometry?.type !== 'LineString' || f.geometry.coordinates.length < 2) continue;
      ctx.strokeStyle = WALL_COLORS[f.properties?.type ?? ''] ?? WALL_OTHER;
      ctx.beginPath();
      f.geometry.coordinates.forEach(([x, y], i) =>
        i ? ctx.lineTo(v.toScreenX(x), v.toScreenY(y)) : ctx.moveTo(v.toScreenX(x), v.toScreenY(y)),
      );
      ctx.stroke();
    }
  }

  private drawGraph_(ctx: CanvasRenderingContext2D, v: MapProjection, t: TopologyFile): void {
    const spaces = new Map(t.spaces.map((s) => [s.id, s]));
    const doors = new Map(t.doors.map((d) => [d.id, d]));
    ctx.strokeStyle = GRAPH_COLOR;
    ctx.lineWidth = 2;
    ctx.beginPath();
    for (const e of t.edges) {
      const a = spaces.get(e.from);
      const b = spaces.get(e.to);
      const d = doors.get(e.door);
      if (!a || !b || !d) continue;
      ctx.moveTo(v.toScreenX(a.centroid[0]), v.toScreenY(a.centroid[1]));
      ctx.lineTo(v.toScreenX(d.position[0]), v.toScreenY(d.position[1]));
      ctx.lineTo(v.toScreenX(b.centroid[0]), v.toScreenY(b.centroid[1]));
    }
    ctx.stroke();
    ctx.fillStyle = GRAPH_COLOR;
    for (const s of t.spaces) {
      ctx.beginPath();
      ctx.arc(v.toScreenX(s.centroid[0]), v.toScreenY(s.centroid[1]), 4, 0, 2 * Math.PI);
      ctx.fill();
    }
  }

  private drawDoors_(ctx: CanvasRenderingContext2D, v: MapProjection, t: TopologyFile): void {
    ctx.strokeStyle = DOOR_COLOR;
    ctx.lineCap = 'butt';
    ctx.lineWidth = Math.max(4, 0.2 * v.scale);
    for (const d of t.doors) {
      // The opening runs across the direction of passage.
      const ax = -Math.sin(d.yaw) * d.width_m * 0.5;
      const ay = Math.cos(d.yaw) * d.width_m * 0.5;
      const [x, y] = d.position;
      ctx.beginPath();
      ctx.moveTo(v.toScreenX(x - ax), v.toScreenY(y - ay));
      ctx.lineTo(v.toScreenX(x + ax), v.toScreenY(y + ay));
      ctx.stroke();
    }
  }
}
