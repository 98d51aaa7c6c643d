// Shared by the dashboard's browser test and the 3D view's benchmark: the
// share of the 3D canvas' pixels that change when the map's points are
// hidden, read back inside the page (only the share leaves it).
export async function mapPointsShare(page) {
  const grab = (slot) => page.evaluate((key) => {
    window.__cartomatic.map3dRenderNow();
    const src = document.querySelector('#map3d-canvas');
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(src, 0, 0);
    window[key] = ctx.getImageData(0, 0, c.width, c.height).data;
  }, slot);
  const toggle = '#map3d-pane input[data-layer3d="map"]';
  await grab('__view3dWith');
  await page.uncheck(toggle);
  await grab('__view3dWithout');
  await page.check(toggle);
  return page.evaluate(() => {
    const a = window.__view3dWith;
    const b = window.__view3dWithout;
    let changed = 0;
    for (let i = 0; i < a.length; i += 4) {
      const d = Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]);
      if (d > 24) ++changed;
    }
    return changed / (a.length / 4);
  });
}
