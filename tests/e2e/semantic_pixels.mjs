// Shared by the semantic-layer browser tests (topology_layers.mjs against a stub API,
// topology_layers_station.mjs against a real station): the layer colours of
// web/src/semantic_layers.ts as RGB, and pixel counts of the map canvas.

// Walls by type, doors, the graph; fills are blended over the map and checked apart.
export const COLORS = {
  plaster: [0xf5, 0xc5, 0x42], brick: [0xe5, 0x48, 0x4d], glass: [0x3d, 0xd6, 0xf5],
  unknown: [0xb4, 0x8c, 0xff], other: [0x8a, 0x8f, 0x98], door: [0xff, 0x8b, 0x1f],
  graph: [0xe0, 0x40, 0xfb],
};

// Pixels of the map canvas within `tol` (sum of channel differences) of each colour.
export async function countColors(page, colors, tol = 18) {
  return page.evaluate(({ colors, tol }) => {
    const c = document.querySelector('#map-canvas');
    const data = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const counts = {};
    for (const k of Object.keys(colors)) counts[k] = 0;
    for (let i = 0; i < data.length; i += 4) {
      for (const [k, [r, g, b]] of Object.entries(colors)) {
        if (Math.abs(data[i] - r) + Math.abs(data[i + 1] - g) + Math.abs(data[i + 2] - b) <= tol) ++counts[k];
      }
    }
    return counts;
  }, { colors, tol });
}

// Two animation frames: whatever was invalidated has been drawn.
export const frame = (page) =>
  page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
