import { defineConfig } from 'vite';

// The dashboard is served by gcs-server from web/dist at the site root; in `npm run dev`
// the API and the live WebSocket are proxied to a gcs-server on its default port.
export default defineConfig({
  base: '/',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2022',
    sourcemap: true,
    // three.js (~575 kB minified, ~145 kB gzip) is one lazily loaded chunk, scene3d-*.js,
    // fetched only when the 3D view first opens (src/view3d.ts); the first bundle stays small.
    chunkSizeWarningLimit: 650,
  },
  server: {
    host: '127.0.0.1',
    proxy: {
      '/api': {
        target: 'http://127.0.0.1:8080',
        ws: true,
        changeOrigin: false,
      },
    },
  },
});
