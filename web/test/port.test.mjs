// The WebGL2 port (render.mjs, in headless chromium) against the reference preview (impostor preview,
// OSMesa) on atlases baked here at the defaults: PSNR >= 32 dB and at most 1 % of pixels off by more than
// 0.1, from several views; one-axis and multi-axis, animated frames, textured, u8 depth and xyz8 normals.
// Where the port cannot draw, one clear line.
import { after, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { bake, closePort, models, port, portPicture, preview, root, truckObj, web } from './support/helpers.mjs';
import { comparePictures } from '../src/compare.mjs';

after(closePort);

// The port's picture (one chromium for the file; `cli`: through render.mjs as a user runs it) against the
// preview's.
async function expectMatch(atlas, view, size, frame = 0, mode = 'opaque', cli = false) {
  const [ref, ours] = await Promise.all([preview(atlas, view, size, frame, mode),
    cli ? port(atlas, view, size, frame, {}, mode) : portPicture(atlas, view, size, frame, mode).then((picture) => ({ status: 0, picture }))]);
  assert.equal(ours.status, 0, `render.mjs failed: ${ours.stderr}`);
  const { psnr, offShare } = comparePictures(ref.data, ours.picture.data, ref.width, ref.height);
  const what = `${path.basename(atlas)} view ${view} frame ${frame} ${mode}`;
  console.log(`${what}: PSNR ${psnr.toFixed(1)} dB, ${(offShare * 100).toFixed(3)} % of pixels off by more than 0.1`);
  assert.ok(psnr >= 32, `${what}: PSNR ${psnr} dB`);
  assert.ok(offShare <= 0.01, `${what}: ${offShare * 100} % of pixels off`);
  let covered = 0;  // not an empty picture matching an empty picture
  for (let i = 0; i < ref.width * ref.height; ++i) covered += ref.data[i * 4] || ref.data[i * 4 + 1] || ref.data[i * 4 + 2] ? 1 : 0;
  assert.ok(covered > ref.width * ref.height * 0.05, `${what}: only ${covered} pixels drawn`);
}

test('the shipped duck (three axes, the smooth filter) matches the preview from four views', async () => {
  const duck = bake(path.join(root, 'examples', 'duck', 'Duck.glb'), 'duck');
  await expectMatch(duck, '30,20', '320x240', 0, 'opaque', true);  // render.mjs itself
  for (const view of ['135,-25', '250,60', '0,-89']) await expectMatch(duck, view, '320x240');
});

test('the reflective and translucent modes match too (the environment behind the glass included)', async () => {
  const duck = bake(path.join(root, 'examples', 'duck', 'Duck.glb'), 'duck-mirror', '--resolution', '256');
  for (const view of ['30,20', '200,-10']) await expectMatch(duck, view, '320x240', 0, 'reflective');
  await expectMatch(duck, '30,20', '200x150', 0, 'translucent');
});

test('a generated truck of coloured boxes (walls, flat faces), default bake', async () => {
  const truck = bake(truckObj(), 'truck');
  for (const view of ['40,15', '200,30']) await expectMatch(truck, view, '320x240');
});

test('block-compressed maps (--textures bc: BC5 normals, BC1 albedo; --textures astc; uploaded compressed) match too', async () => {
  // (one opaque and one reflective view: CI time; the one-axis case, a truck and a second view matched
  // too when this was written, and the gl tests draw block maps along one axis)
  const duck = bake(path.join(root, 'examples', 'duck', 'Duck.glb'), 'duck-bc', '--textures', 'bc', '--resolution', '256');
  await expectMatch(duck, '30,20', '320x240');
  await expectMatch(duck, '200,-10', '200x150', 0, 'reflective');
  // --textures astc (ASTC 4x4 normals read as R and A, sRGB albedo): ANGLE exposes WEBGL_compressed_texture_astc
  // on Mesa's llvmpipe, as on mobile GPUs.
  const astc = bake(path.join(root, 'examples', 'duck', 'Duck.glb'), 'duck-astc', '--textures', 'astc', '--resolution', '128');
  await expectMatch(astc, '30,20', '200x150');
});

test('one axis with u8 depth and xyz8 normals (the nearest filter)', async () => {
  const truck = bake(truckObj(), 'truck-u8', '--axes', '1', '--depth-format', 'u8', '--normal-format', 'xyz8', '--resolution', '128');
  for (const view of ['10,5', '300,45']) await expectMatch(truck, view, '256x256');
});

const fox = path.join(models, 'Fox.glb'), spot = path.join(models, 'spot', 'spot_triangulated.obj');
test('an animated figure\'s frames (Fox, 4 frames tiled with gutters)', { skip: !fs.existsSync(fox) && `no ${fox}` }, async () => {
  const atlas = bake(fox, 'fox', '--animation', '0', '--frames', '4', '--resolution', '192');
  for (const frame of [0, 3]) await expectMatch(atlas, '60,10', '320x240', frame);
});

test('a textured scan at the default bake (spot)', { skip: !fs.existsSync(spot) && `no ${spot}` }, async () => {
  const atlas = bake(spot, 'spot');
  await expectMatch(atlas, '120,25', '320x240');
});

test('what the port cannot draw is one clear line', async () => {
  const duck = bake(path.join(root, 'examples', 'duck', 'Duck.glb'), 'duck-small', '--resolution', '64');
  // Chromium's own software GL (SwiftShader, its default without a GPU) has no EXT_texture_norm16.
  const sw = await port(duck, '30,20', '64x64', 0, { IMPOSTOR_ANGLE: 'swiftshader' });
  assert.equal(sw.status, 1);
  assert.match(sw.stderr, /^render\.mjs: EXT_texture_norm16 is missing/);
  assert.equal(sw.stderr.trim().split('\n').length, 1, sw.stderr);
  const m = JSON.parse(fs.readFileSync(path.join(duck, 'manifest.json'), 'utf8'));
  delete m.shader_data;
  m.version = 2;
  fs.writeFileSync(path.join(duck, 'manifest.json'), JSON.stringify(m));
  const old = await port(duck, '30,20', '64x64');
  assert.equal(old.status, 1);
  assert.match(old.stderr, /^render\.mjs: atlas: manifest version 2 has no shader_data; bake it again/);
  assert.equal(old.stderr.trim().split('\n').length, 1, old.stderr);
  const glass = spawnSync(process.execPath, [path.join(web, 'render.mjs'), duck, '-o', path.join(duck, 'x.png'), '--mode', 'glass'], { encoding: 'utf8' });
  assert.equal(glass.status, 2);
  assert.match(glass.stderr, /--mode glass: opaque, reflective or translucent/);
  const bad = await port(duck, 'up', '64x64');
  assert.equal(bad.status, 2);
  assert.match(bad.stderr, /--view up: not AZ,EL/);
});
