// The three.js objects (src/impostor_mesh.mjs) in headless chromium, on the shipped duck at the default bake:
// ImpostorMesh, three's own InstancedMesh drawing the impostor shader, draws what the port draws; it writes
// the hit's depth, so a plane through it hides and is hidden where it would be by the mesh; it casts the
// mesh's shadow into three's shadow map (the depth variant); and ImpostorLOD's dithered fade shows at each
// pixel either the impostor or the mesh, the impostor where impostor.frag's ordered-dither threshold is below
// the instance's share.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { bake, root, web } from './support/helpers.mjs';
import { launchChromium, serve } from '../render.mjs';
import { comparePictures } from '../src/compare.mjs';
import { encodePngRgba8 } from '../src/png.mjs';
import fs from 'node:fs';

// IMPOSTOR_WEB_PICTURES=DIR keeps each case's pictures there (to look at).
async function keep(name, px, width, height) {
  const dir = process.env.IMPOSTOR_WEB_PICTURES;
  if (!dir) return;
  const top = new Uint8Array(px.length);  // rows from the top
  for (let y = 0; y < height; ++y) top.set(px.subarray((height - 1 - y) * width * 4, (height - y) * width * 4), y * width * 4);
  fs.mkdirSync(dir, { recursive: true });
  fs.writeFileSync(path.join(dir, name + '.png'), await encodePngRgba8(width, height, top));
}

const glb = path.join(root, 'examples', 'duck', 'Duck.glb');
let server, browser, page;
before(async () => {
  const duck = bake(glb, 'three-duck');
  const shaders = process.env.IMPOSTOR_SHADERS || path.join(root, 'build', 'libpreview', 'es');
  server = await serve([['/atlas/', duck], ['/mesh/', path.dirname(glb)], ['/shaders/', shaders], ['/', web]]);
  browser = await launchChromium();
  page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(`http://127.0.0.1:${server.address().port}/test/support/three_scene.html?mesh=${path.basename(glb)}`);
  await page.waitForFunction('window.__ready || window.__error', { timeout: 120000, polling: 100 });
  assert.equal(await page.evaluate('window.__error'), undefined);
  assert.deepEqual(errors, []);
});
after(async () => {
  await browser?.close();
  server?.close();
});

const run = async (name, args) => {
  const r = await page.evaluate((n, a) => window.__run(n, a), name, args);
  const px = (s) => new Uint8Array(Buffer.from(s, 'base64'));
  const tag = `${name}-${Object.values(args).join('-')}`;
  for (const k of ['ours', 'ref', 'picture']) if (r[k]) { r[k] = px(r[k]); await keep(`${tag}-${k}`, r[k], r.width, r.height); }
  for (const k of ['impostor', 'mesh', 'fade']) if (r[k]) { r[k].picture = px(r[k].picture); await keep(`${tag}-${k}`, r[k].picture, r.width, r.height); }
  return r;
};
const at = (px, i) => [px[i * 4], px[i * 4 + 1], px[i * 4 + 2]];
const black = (c) => c[0] === 0 && c[1] === 0 && c[2] === 0;

test('ImpostorMesh (three draws it) matches the port drawing the same turned, scaled instance', async () => {
  for (const [az, el, mode] of [[30, 20, 'opaque'], [200, -35, 'opaque'], [120, 10, 'reflective']]) {
    const r = await run('match', { az, el, mode });
    const { psnr, offShare } = comparePictures(r.ref, r.ours, r.width, r.height);
    let covered = 0;
    for (let i = 0; i < r.width * r.height; ++i) covered += black(at(r.ref, i)) ? 0 : 1;
    console.log(`ImpostorMesh view ${az},${el} ${mode}: PSNR ${psnr.toFixed(1)} dB against the port, ${(offShare * 100).toFixed(3)} % off by more than 0.1, ${covered} pixels covered`);
    assert.ok(covered > 0.05 * r.width * r.height, `only ${covered} pixels drawn`);
    assert.ok(psnr >= 32 && offShare <= 0.01, `PSNR ${psnr} dB, ${offShare * 100} % off`);
  }
});

test('the depth it writes: a plane through the duck hides and is hidden as by the mesh', async () => {
  const [mesh, imp, alone] = [await run('depth', { impostor: false }), await run('depth', { impostor: true }),
    await run('depth', { impostor: false, withPlane: false })];
  const n = mesh.width * mesh.height;
  const plane = (c) => c[0] === 0 && c[1] === 0 && c[2] === 255;
  let silhouette = 0, hidden = 0, differ = 0;
  for (let i = 0; i < n; ++i) {
    if (black(at(alone.picture, i))) continue;  // the mesh's silhouette without the plane
    ++silhouette;
    const a = at(mesh.picture, i), b = at(imp.picture, i);
    if (plane(a)) ++hidden;                    // behind the plane
    if (plane(a) !== plane(b)) ++differ;       // the plane in one picture and not in the other
  }
  console.log(`depth: the plane hides ${hidden} of the mesh's ${silhouette} pixels; the impostor's picture differs on ${differ} (${(100 * differ / silhouette).toFixed(2)} %)`);
  assert.ok(silhouette > 0.05 * n && hidden > 0.2 * silhouette && hidden < 0.8 * silhouette, `${hidden} of ${silhouette}: the plane does not cut the duck`);
  assert.ok(differ <= 0.02 * silhouette, `${differ} pixels differ`);
});

test('it casts the mesh\'s shadow into three\'s shadow map (the depth variant)', async () => {
  const masks = [];
  for (const args of [{ impostor: false }, { impostor: true }, { impostor: true, cast: false }]) {
    const r = await run('shadow', args);
    const n = r.width * r.height, mask = new Uint8Array(n);
    for (let i = 0; i < n; ++i) {
      const c = at(r.picture, i);
      mask[i] = c[0];
    }
    // The ground in shadow: under half the lit ground's value (the brightest pixel; ambient 0.3 against 1.3).
    const lit = mask.reduce((m, x) => Math.max(m, x), 0);
    for (let i = 0; i < n; ++i) mask[i] = mask[i] > 0 && mask[i] < 0.5 * lit ? 1 : 0;
    masks.push(mask);
  }
  const area = (m) => m.reduce((s, x) => s + x, 0);
  let both = 0, either = 0;
  for (let i = 0; i < masks[0].length; ++i) { both += masks[0][i] & masks[1][i]; either += masks[0][i] | masks[1][i]; }
  console.log(`shadow: the mesh's ${area(masks[0])} pixels, the impostor's ${area(masks[1])}, IoU ${(both / either).toFixed(4)}; with castShadow off ${area(masks[2])}`);
  assert.ok(area(masks[0]) > 0.02 * masks[0].length, 'the mesh casts no shadow here');
  assert.ok(both / either >= 0.95, `shadow IoU ${both / either}`);
  assert.equal(area(masks[2]), 0);
});

test('ImpostorLOD\'s dithered fade: each pixel the impostor\'s or the mesh\'s, the impostor below its share\'s threshold', async () => {
  const bayer = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];
  for (const share of [0.5, 0.2]) {
    const r = await run('fade', { share });
    assert.deepEqual([r.impostor.share, r.mesh.share], [1, 0]);
    assert.deepEqual([r.impostor.counts, r.mesh.counts, r.fade.counts], [{ impostors: 1, meshes: 0 }, { impostors: 0, meshes: 1 }, { impostors: 1, meshes: 1 }]);
    assert.ok(Math.abs(r.fade.share - share) < 1e-6, `share ${r.fade.share}`);
    let overlap = 0, wrong = 0, fromImpostor = 0, holes = 0;
    for (let y = 0; y < r.height; ++y)
      for (let x = 0; x < r.width; ++x) {
        const i = y * r.width + x, a = at(r.impostor.picture, i), b = at(r.mesh.picture, i), f = at(r.fade.picture, i);
        if (black(a) || black(b)) continue;
        ++overlap;
        const wantImpostor = (bayer[(y & 3) * 4 + (x & 3)] + 0.5) / 16 < share;  // rows from the bottom: gl_FragCoord
        const want = wantImpostor ? a : b;
        if (black(f)) ++holes;
        if (f.some((c, k) => Math.abs(c - want[k]) > 1)) ++wrong;
        fromImpostor += wantImpostor ? 1 : 0;
      }
    console.log(`fade at share ${share}: ${overlap} pixels both cover, ${(100 * fromImpostor / overlap).toFixed(1)} % the impostor's; ${wrong} not the one the dither names, ${holes} holes`);
    assert.ok(overlap > 0.03 * r.width * r.height, `only ${overlap} pixels`);
    assert.equal(holes, 0);
    assert.ok(wrong <= 0.002 * overlap, `${wrong} pixels not the dither's`);
  }
});

test('lit by the scene\'s lights as three lights the mesh (MeshLambertMaterial)', async () => {
  const mesh = await run('lighting', { impostor: false });
  const stats = [];
  for (const lighting of ['scene', 'preview']) {
    const imp = await run('lighting', { impostor: true, lighting });
    let n = 0, se = 0;
    for (let i = 0; i < mesh.width * mesh.height; ++i) {
      const a = at(mesh.picture, i), b = at(imp.picture, i);
      if (black(a) || black(b)) continue;
      ++n;
      for (let c = 0; c < 3; ++c) se += (a[c] - b[c]) ** 2;
    }
    const psnr = 10 * Math.log10(255 * 255 / (se / (3 * n)));
    stats.push(psnr);
    console.log(`lighting '${lighting}': the impostor against the Lambert mesh under a warm sun and a blue sky, ${psnr.toFixed(1)} dB over the ${n} pixels both cover`);
    assert.ok(n > 0.05 * mesh.width * mesh.height, `only ${n} pixels`);
  }
  assert.ok(stats[0] >= 28, `scene lighting: ${stats[0]} dB`);
  assert.ok(stats[0] > stats[1] + 6, `scene lighting ${stats[0]} dB, the preview's ${stats[1]} dB`);
});

test('a point light\'s shadows are not drawn, with one warning; dispose() frees the atlas\'s textures', async () => {
  const r = await run('lifecycle', {});
  assert.equal(r.warnings.length, 1, JSON.stringify(r.warnings));
  assert.match(r.warnings[0], /point lights cast no impostor shadows/);
  assert.equal(r.before, true);
  assert.equal(r.after, false);
  assert.equal(r.error, 0);
});

test('meshParts keeps a mesh\'s materials and node transforms; ImpostorLOD refuses counts and indices out of range', async () => {
  const r = await run('api', {});
  assert.equal(r.parts, 2);
  assert.equal(r.materials, 6);
  assert.deepEqual(r.movedMin, [1, -1, -1]);  // (1, 0, 0) under a parent scaled 2: x from 2 * (1 - 0.5)
  assert.deepEqual(r.dithered, Array(6).fill('impostor-lod-dither'));
  assert.match(r.tooMany, /ImpostorLOD.count 5: a whole number from 0 to 4/);
  assert.match(r.badIndex, /instance 4: 0 to 3/);
  assert.equal(r.fine, false);
});

test('ImpostorLOD.update splits 10 000 instances between the mesh and the impostor', async () => {
  const r = await run('split', { n: 10000 });
  console.log(`ImpostorLOD.update, 10 000 instances: ${r.ms.toFixed(1)} ms (${r.counts.meshes} drawn as the mesh, ${r.counts.impostors} as impostors)`);
  assert.equal(r.counts.impostors + r.counts.meshes >= 10000, true);
  assert.ok(r.counts.meshes >= 1 && r.counts.impostors > 9000, JSON.stringify(r.counts));
});
