// The viewer page (viewer.html through viewer.mjs's server) in headless chromium: three.js draws the ground
// and 50 ducks as ImpostorLOD objects (the impostor shader in three's own pass, the mesh up close), their
// shadows on the ground; a screenshot of it (saved where IMPOSTOR_SCREENSHOT says, for the README) shows
// the ducks standing on the ground in their shadows, and the page reports no error.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { bake, root, tmp, web } from './support/helpers.mjs';
import { launchChromium, serve } from '../render.mjs';
import { decodePng } from '../src/png.mjs';

test('the viewer draws 50 impostors standing on a three.js ground, in their shadows', async () => {
  const duck = bake(path.join(root, 'examples', 'duck', 'Duck.glb'), 'viewer-duck');
  const shaders = process.env.IMPOSTOR_SHADERS || path.join(root, 'build', 'libpreview', 'es');
  const glb = path.join(root, 'examples', 'duck', 'Duck.glb');
  const server = await serve([['/atlas/', duck], ['/mesh/', path.dirname(glb)], ['/shaders/', shaders], ['/', web]]);
  const browser = await launchChromium();
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.setViewport({ width: 960, height: 540 });
    await page.goto(`http://127.0.0.1:${server.address().port}/viewer.html?count=50&az=30&el=22&mesh=Duck.glb`);
    await page.waitForFunction('window.__ready || window.__error', { timeout: 120000, polling: 200 });
    assert.equal(await page.evaluate('window.__error'), undefined);
    await page.waitForFunction(() => /frames\/s/.test(document.getElementById('stats').textContent), { timeout: 120000 });
    const file = path.join(tmp, 'viewer.png');
    await page.screenshot({ path: file });
    if (process.env.IMPOSTOR_SCREENSHOT) fs.copyFileSync(file, process.env.IMPOSTOR_SCREENSHOT);
    const img = await decodePng(new Uint8Array(fs.readFileSync(file)), file);
    let yellow = 0, ground = 0, shade = 0;
    for (let i = 0; i < img.width * img.height; ++i) {
      const [r, g, b] = [0, 1, 2].map((c) => img.data[i * img.channels + c]);
      if (r > 150 && g > 120 && b < 80) ++yellow;           // the duck's body
      else if (g > r && g > b && Math.abs(r - b) < 40) {    // the green-grey ground, lit or in a shadow
        if (g > 90) ++ground;
        else if (g > 20) ++shade;
      }
    }
    const n = img.width * img.height;
    const lodLine = await page.evaluate(() => document.getElementById('lod').textContent);
    console.log(`viewer: ${(100 * yellow / n).toFixed(1)} % duck, ${(100 * ground / n).toFixed(1)} % lit ground, ${(100 * shade / n).toFixed(1)} % ground in shadow; ${lodLine}`);
    assert.ok(yellow > 0.02 * n, `only ${yellow} duck pixels`);
    assert.ok(ground > 0.1 * n, `only ${ground} ground pixels`);
    assert.ok(shade > 0.01 * n, `only ${shade} pixels of the ground in shadow`);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
  }
});
