// Headless Chromium test of the rpk viewer page (playwright-core drives Debian's chromium):
// the page loads without console errors, the WebGL canvas draws non-background pixels, toggling a
// layer changes the picture, and the shown / total counts are on the page.
// Usage: node viewer_test.mjs VIEWER.html   Exit 0 pass, 1 fail, 77 skip (no chromium / playwright).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const SKIP = 77;
const here = path.dirname(fileURLToPath(import.meta.url));
const chromiumPath = process.env.RPK_CHROMIUM || '/usr/bin/chromium';
const page_path = process.argv[2];
if (!page_path || !fs.existsSync(page_path)) {
  console.error(`viewer_test: page '${page_path}' not found`);
  process.exit(1);
}
if (!fs.existsSync(chromiumPath)) {
  console.log(`SKIP: ${chromiumPath} not found (run scripts/install-deps.sh to install chromium)`);
  process.exit(SKIP);
}
let chromium;
try {
  const require = createRequire(path.join(here, '../../../web/package.json'));
  ({ chromium } = require('playwright-core'));
} catch (e) {
  console.log('SKIP: playwright-core not installed in web/node_modules (run scripts/install-deps.sh)');
  process.exit(SKIP);
}

const failures = [];
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'rpk-viewer-chromium-'));
// A fresh profile in userDataDir (playwright passes it as --user-data-dir). WebGL runs on SwiftShader
// (CPU) since the GPU is disabled.
const browser = await chromium.launchPersistentContext(userDataDir, {
  executablePath: chromiumPath,
  headless: true,
  viewport: { width: 640, height: 480 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  timeout: 20000,
});
let exitCode = 0;
try {
  const page = browser.pages()[0] || await browser.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:')) errors.push('network request: ' + r.url()); });
  await page.goto('file://' + path.resolve(page_path), { waitUntil: 'load', timeout: 15000 });
  await page.waitForFunction(() => window.rpkViewer && window.rpkViewer.ready, null, { timeout: 10000 }).catch(() => {});
  const ready = await page.evaluate(() => !!(window.rpkViewer && window.rpkViewer.ready));
  check(ready, 'viewer initialised (window.rpkViewer.ready)');
  check(errors.length === 0, 'no console errors' + (errors.length ? ': ' + errors.join(' | ') : ''));

  // Count non-background pixels of the WebGL canvas (drawing buffer is preserved).
  const countPixels = () => page.evaluate(() => {
    const src = document.getElementById('view');
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(src, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) ++n;
    return n;
  });
  if (ready) {
    const all = await countPixels();
    check(all > 500, `canvas draws non-background pixels (${all})`);
    const layers = await page.evaluate(() => window.rpkViewer.layers);
    check(layers.map((l) => l.name).join(',') === 'sphere,floor,tent,path,detections', 'five layers: ' + layers.map((l) => l.name).join(','));
    const toggles = await page.$$('.layer-toggle');
    check(toggles.length === 5, `one visibility checkbox per layer (${toggles.length})`);
    await page.click('.layer-toggle[data-layer="floor"]');
    const withoutFloor = await countPixels();
    check(withoutFloor < all - 200, `hiding the floor changes the picture (${all} -> ${withoutFloor})`);
    await page.click('.layer-toggle[data-layer="floor"]');
    const back = await countPixels();
    check(Math.abs(back - all) <= 2, `showing it again restores it (${back})`);
    const counts = await page.textContent('#counts');
    check(counts.includes('sphere: 2,500 of 4,000 points shown'), 'decimation count shown: ' + JSON.stringify(counts));
    const modes = await page.$$eval('#color-by option', (o) => o.map((x) => x.value));
    check(modes.includes('label') && modes.includes('height') && modes.includes('layer'), 'colour-by offers label, height, layer: ' + modes.join(','));
    // Changing the colour mode and point size changes the picture too.
    const before = await page.evaluate(() => document.getElementById('view').toDataURL());
    await page.selectOption('#color-by', 'height');
    await page.fill('#point-size', '6');
    await page.dispatchEvent('#point-size', 'input');
    const after = await page.evaluate(() => document.getElementById('view').toDataURL());
    check(before !== after, 'colour-by and point size change the picture');
    check(errors.length === 0, 'still no console errors' + (errors.length ? ': ' + errors.join(' | ') : ''));
    if (process.env.RPK_VIEWER_SCREENSHOT) await page.screenshot({ path: process.env.RPK_VIEWER_SCREENSHOT });
  }
} catch (e) {
  check(false, 'browser session: ' + e.message);
} finally {
  await browser.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) exitCode = 1;
console.log(`${failures.length ? 'FAILED' : 'PASSED'}: ${failures.length} failure(s)`);
process.exit(exitCode);
