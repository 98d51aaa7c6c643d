// The tiles of one mission's global map that the dashboard holds, newest version each.
import { TILE_CELLS, TILE_SIZE, UNKNOWN_CELL, type Tile, type TileFrame } from './types';

export interface MapBounds {
  minX: number;
  minY: number;
  maxX: number;
  maxY: number;
}

function countKnown(cells: Uint8Array): number {
  let n = 0;
  for (let i = 0; i < TILE_CELLS; ++i) if (cells[i] !== UNKNOWN_CELL) ++n;
  return n;
}

export function tileKey(tx: number, ty: number): string {
  return `${tx},${ty}`;
}

/** Not shared across threads; owned by the page. */
export class TileStore {
  private readonly tiles_ = new Map<string, Tile>();
  private readonly known_ = new Map<string, number>();
  private mission_: number | null = null;
  private maxVersion_ = 0;
  private knownCells_ = 0;
  private revision_ = 0;
  private generation_ = 0;

  /** Mission whose tiles are held, or null when empty and unassigned. */
  get mission(): number | null {
    return this.mission_;
  }
  /** Highest tile version held: the `tiles_since` of a resuming subscription. */
  get maxVersion(): number {
    return this.maxVersion_;
  }
  /** Count of non-unknown cells over all held tiles. */
  get knownCells(): number {
    return this.knownCells_;
  }
  get size(): number {
    return this.tiles_.size;
  }
  /** Increases on every change; views compare it to know whether to redraw. */
  get revision(): number {
    return this.revision_;
  }
  /** Increases on reset(); views drop their caches when it changes. */
  get generation(): number {
    return this.generation_;
  }

  tiles(): IterableIterator<Tile> {
    return this.tiles_.values();
  }

  get(tx: number, ty: number): Tile | undefined {
    return this.tiles_.get(tileKey(tx, ty));
  }

  /** Forgets every tile and binds the store to `mission` (null = unassigned). */
  reset(mission: number | null): void {
    this.tiles_.clear();
    this.known_.clear();
    this.mission_ = mission;
    this.maxVersion_ = 0;
    this.knownCells_ = 0;
    ++this.generation_;
    ++this.revision_;
  }

  /**
   * Merges a frame; a frame of another mission first resets the store to that mission.
   * Tiles no newer than the held version are ignored. Returns how many tiles changed.
   */
  apply(frame: TileFrame): number {
    if (this.mission_ !== frame.mission) this.reset(frame.mission);
    let changed = 0;
    for (const tile of frame.tiles) {
      const key = tileKey(tile.tx, tile.ty);
      const held = this.tiles_.get(key);
      if (held && held.version >= tile.version) continue;
      const known = countKnown(tile.cells);
      this.knownCells_ += known - (this.known_.get(key) ?? 0);
      this.known_.set(key, known);
      this.tiles_.set(key, tile);
      if (tile.version > this.maxVersion_) this.maxVersion_ = tile.version;
      ++changed;
    }
    if (changed > 0) ++this.revision_;
    return changed;
  }

  /**
   * Holds exactly the tiles of `frame` (a replay's map at some time). Keeps the
   * generation: a tile version names one content, so views may keep their caches.
   */
  replace(frame: TileFrame): void {
    if (this.mission_ !== frame.mission) this.reset(frame.mission);
    this.tiles_.clear();
    this.known_.clear();
    this.maxVersion_ = 0;
    this.knownCells_ = 0;
    ++this.revision_;
    this.apply({ mission: frame.mission, tiles: frame.tiles });
  }

  /** Extent of the held tiles in the mission frame, or null when there are none. */
  bounds(): MapBounds | null {
    let b: MapBounds | null = null;
    for (const tile of this.tiles_.values()) {
      const side = TILE_SIZE * tile.resolution;
      const x0 = tile.tx * side;
      const y0 = tile.ty * side;
      if (!b) b = { minX: x0, minY: y0, maxX: x0 + side, maxY: y0 + side };
      else {
        b.minX = Math.min(b.minX, x0);
        b.minY = Math.min(b.minY, y0);
        b.maxX = Math.max(b.maxX, x0 + side);
        b.maxY = Math.max(b.maxY, y0 + side);
      }
    }
    return b;
  }

  /** Extent of the known cells only (tighter than bounds() for fitting the view). */
  knownBounds(): MapBounds | null {
    let b: MapBounds | null = null;
    for (const tile of this.tiles_.values()) {
      const res = tile.resolution;
      let minI = TILE_SIZE, minJ = TILE_SIZE, maxI = -1, maxJ = -1;
      const c = tile.cells;
      for (let j = 0; j < TILE_SIZE; ++j) {
        const row = j * TILE_SIZE;
        for (let i = 0; i < TILE_SIZE; ++i) {
          if (c[row + i] === UNKNOWN_CELL) continue;
          if (i < minI) minI = i;
          if (i > maxI) maxI = i;
          if (j < minJ) minJ = j;
          if (j > maxJ) maxJ = j;
        }
      }
      if (maxI < 0) continue;
      const x0 = (tile.tx * TILE_SIZE + minI) * res;
      const y0 = (tile.ty * TILE_SIZE + minJ) * res;
      const x1 = (tile.tx * TILE_SIZE + maxI + 1) * res;
      const y1 = (tile.ty * TILE_SIZE + maxJ + 1) * res;
      if (!b) b = { minX: x0, minY: y0, maxX: x1, maxY: y1 };
      else {
        b.minX = Math.min(b.minX, x0);
        b.minY = Math.min(b.minY, y0);
        b.maxX = Math.max(b.maxX, x1);
        b.maxY = Math.max(b.maxY, y1);
      }
    }
    return b;
  }
}
