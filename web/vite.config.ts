import { defineConfig } from 'vite';

// Built into web/dist, which crates/rosi_web embeds into the rosi3d binary (no CDN, offline).
export default defineConfig({
  base: '/',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    sourcemap: false,
    chunkSizeWarningLimit: 1500,
    assetsInlineLimit: 0,
  },
  server: {
    // `npm run dev` talks to a running `rosi3d serve` (port 8787).
    proxy: { '/api': 'http://127.0.0.1:8787' },
  },
});
