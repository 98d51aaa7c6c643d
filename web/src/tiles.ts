// Decoder of the binary tile frame (docs/api.md, "binary: tile frames"). Little-endian.
import { TILE_CELLS, type Tile, type TileFrame } from './types';

export const TILE_FRAME_MAGIC = 0x4c544d43; // bytes 'C' 'M' 'T' 'L'
const HEADER_BYTES = 16;
const TILE_HEADER_BYTES = 32;
export const TILE_RECORD_BYTES = TILE_HEADER_BYTES + TILE_CELLS; // 4128

export class TileFrameError extends Error {}

/**
 * Decodes one frame. The returned cells are copies, so the caller may keep them after the
 * socket's buffer is gone. Throws TileFrameError on a bad magic or a truncated frame.
 */
export function decodeTileFrame(buffer: ArrayBuffer): TileFrame {
  if (buffer.byteLength < HEADER_BYTES) {
    throw new TileFrameError(`tile frame: ${buffer.byteLength} bytes, shorter than its header`);
  }
  const view = new DataView(buffer);
  const magic = view.getUint32(0, true);
  if (magic !== TILE_FRAME_MAGIC) {
    throw new TileFrameError(`tile frame: bad magic 0x${magic.toString(16)}`);
  }
  const mission = view.getUint32(4, true);
  const count = view.getUint32(8, true);
  const expected = HEADER_BYTES + count * TILE_RECORD_BYTES;
  if (buffer.byteLength < expected) {
    throw new TileFrameError(
      `tile frame: ${count} tiles need ${expected} bytes, got ${buffer.byteLength}`,
    );
  }
  const tiles: Tile[] = new Array(count);
  for (let k = 0; k < count; ++k) {
    const base = HEADER_BYTES + k * TILE_RECORD_BYTES;
    const cellsStart = base + TILE_HEADER_BYTES;
    tiles[k] = {
      tx: view.getInt32(base, true),
      ty: view.getInt32(base + 4, true),
      // Versions stay far below 2^53, so a number is exact.
      version: Number(view.getBigUint64(base + 8, true)),
      resolution: view.getFloat32(base + 16, true),
      t: view.getFloat32(base + 20, true),
      cells: new Uint8Array(buffer.slice(cellsStart, cellsStart + TILE_CELLS)),
    };
  }
  return { mission, tiles };
}
