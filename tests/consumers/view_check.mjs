// Opens an `envquad view` page from file:// in headless Chromium (Debian's chromium, driven by
// playwright-core) with software GL (SwiftShader), and prints one JSON object: the console
// messages and page errors, the first frame's time (performance.now() at the end of the first
// render, the page's own figure), and for each step of a plan (set mesh, camera azimuth, k;
// then read the drawing buffer) the mean sRGB value of a small window around each given world
// point, the JS-side probe SH and total for that k. Screenshots of each step go to OUT_DIR.
// Used by test_view.py.
//
//   node view_check.mjs PAGE_DIR PLAN.json OUT_DIR   (CONSUMERS_NODE_MODULES = node_modules)

import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { createRequire } from 'node:module';

const nm = process.env.CONSUMERS_NODE_MODULES;
if (!nm) throw new Error('CONSUMERS_NODE_MODULES is not set');
const require = createRequire(join(nm, 'noop.js'));
const { chromium } = require('playwright-core');
const [pageDir, planPath, outDir] = process.argv.slice(2);
const plan = JSON.parse(readFileSync(planPath, 'utf8'));
const executablePath = process.env.CHROMIUM_BIN || '/usr/lib/chromium/chromium';

const browser = await chromium.launch({
  executablePath,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
const out = { console: [], page_errors: [], steps: [] };
try {
  const page = await browser.newPage({ viewport: { width: 1200, height: 1400 }, deviceScaleFactor: 1 });
  page.on('console', (m) => out.console.push({ type: m.type(), text: m.text() }));
  page.on('pageerror', (e) => out.page_errors.push(String(e && e.stack || e)));
  const url = pathToFileURL(join(resolve(pageDir), 'index.html')).href;
  const t0 = Date.now();
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForSelector('body[data-ready="1"]', { timeout: 60000 });
  out.ready_wall_ms = Date.now() - t0;
  out.first_frame_ms = await page.evaluate(() => globalThis.envquadView.firstFrameMs);
  out.three_imported_ms = await page.evaluate(() => globalThis.envquadView.threeImportedMs);
  out.renderer = await page.evaluate(() => {
    const gl = document.getElementById('scene').getContext('webgl2');
    const ext = gl && gl.getExtension('WEBGL_debug_renderer_info');
    return gl ? (ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER)) : null;
  });
  out.data = await page.evaluate(() => globalThis.envquadView.data);
  for (const [i, step] of plan.steps.entries()) {
    const r = await page.evaluate(({ step }) => {
      const v = globalThis.envquadView;
      v.setMesh(step.mesh);
      v.setAzimuth(step.azimuth);
      v.setK(step.k);
      const { width, height, rgba_base64 } = v.readPixels();
      const bytes = Uint8Array.from(atob(rgba_base64), (c) => c.charCodeAt(0));
      const half = step.window ?? 2;
      const samples = step.points.map((p) => {
        const [cx, cy] = v.worldToCanvas(p);
        const x0 = Math.round(cx), y0 = Math.round(cy);
        if (x0 - half < 0 || y0 - half < 0 || x0 + half >= width || y0 + half >= height) return { pixel: [cx, cy], srgb: null };
        const acc = [0, 0, 0];
        let n = 0;
        for (let y = y0 - half; y <= y0 + half; y++) for (let x = x0 - half; x <= x0 + half; x++) {
          const o = (y * width + x) * 4;
          for (let c = 0; c < 3; c++) acc[c] += bytes[o + c];
          n++;
        }
        return { pixel: [cx, cy], srgb: acc.map((a) => a / n) };
      });
      return { k: v.k, samples, probe_sh: v.probeSh(v.k), total_rgb: v.totalRgb(v.k), mesh_bounds: v.meshBounds(), status: document.getElementById('status').textContent };
    }, { step });
    if (step.screenshot) await page.locator('#scene').screenshot({ path: join(outDir, step.screenshot) });
    out.steps.push(r);
  }
  await page.screenshot({ path: join(outDir, 'page.png'), fullPage: true });
} finally {
  await browser.close();
}
console.log(JSON.stringify(out));
