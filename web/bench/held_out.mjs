#!/usr/bin/env node
// node web/bench/held_out.mjs [OUT_DIR]: the port against impostor preview on atlases the tests never draw
// (issue 24's check): a textured delivery truck generated here (boxes and 16-sided wheels, one 512² livery
// image: lettering, stripes, windows, grille, treads, hubs; glTF binary) at the default bake, and an animated
// figure's frames (RiggedFigure from ../shared/models, its clip in 6 frames). Prints, per picture, the PSNR and
// the share of pixels off by more than 0.1 (the tests' thresholds: >= 32 dB, <= 1 %), and verify's worst
// figures for the port (--draw-command) beside the preview's. Needs the C++ build and chromium.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync, spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { encodePngRgba8, decodePng } from '../src/png.mjs';
import { comparePictures } from '../src/compare.mjs';
import { openSession } from '../render.mjs';

const web = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const root = path.resolve(web, '..');
const impostor = process.env.IMPOSTOR || path.join(root, 'build', 'apps', 'impostor');
const models = process.env.IMPOSTOR_MODELS || path.join(root, '..', 'shared', 'models');

// The livery: a 4 x 4 grid of 128-pixel tiles, each a part's paint (t: 0 at the tile's top).
const TILE = { cargoSide: 0, cargoEnd: 1, cabSide: 2, cabFront: 3, roof: 4, under: 5, tread: 6, hub: 7, cabBack: 8 };
function paint(tile, s, t) {
  const white = [235, 235, 228], red = [200, 30, 28], blue = [30, 60, 150], glass = [40, 55, 80], dark = [38, 38, 40];
  switch (tile) {
    case TILE.cargoSide: {
      if (t > 0.62 && t < 0.74) return red;                      // the stripe
      const letter = Math.floor(s * 9), ls = s * 9 - letter;      // nine letters, each its own blocks
      if (t > 0.24 && t < 0.5 && letter > 0 && letter < 8 && ls > 0.15 && ls < 0.85 &&
          ((letter * 7 + Math.floor(t * 12)) % 3 !== 0 || ls < 0.35)) return blue;
      return white;
    }
    case TILE.cargoEnd: return Math.abs(s - 0.5) < 0.01 ? dark : (Math.abs(s - 0.42) < 0.03 || Math.abs(s - 0.58) < 0.03) && Math.abs(t - 0.55) < 0.08 ? [150, 150, 150] : [205, 205, 200];
    case TILE.cabSide: return s > 0.15 && s < 0.85 && t > 0.1 && t < 0.45 ? glass : Math.abs(s - 0.5) < 0.012 ? dark : red;
    case TILE.cabFront:
      if (t > 0.08 && t < 0.45 && s > 0.08 && s < 0.92) return glass;   // the windscreen
      if (t > 0.6 && t < 0.85 && s > 0.3 && s < 0.7) return Math.floor(t * 40) % 2 ? [20, 20, 20] : [120, 120, 125];  // grille
      if (t > 0.62 && t < 0.78 && (s < 0.2 || s > 0.8) && s > 0.05 && s < 0.95) return [250, 240, 200];  // lamps
      return red;
    case TILE.cabBack: return red;
    case TILE.roof: return [150, 150, 150];
    case TILE.under: return dark;
    case TILE.tread: return Math.floor(s * 24) % 2 ? [18, 18, 18] : [45, 45, 45];
    case TILE.hub: {
      const r = Math.hypot(s - 0.5, t - 0.5);
      if (r < 0.18) return [200, 200, 205];
      for (let k = 0; k < 5; ++k) {
        const a = k * 2 * Math.PI / 5;
        if (Math.hypot(s - 0.5 - 0.3 * Math.cos(a), t - 0.5 - 0.3 * Math.sin(a)) < 0.04) return [170, 170, 175];
      }
      return r < 0.45 ? [55, 55, 58] : [18, 18, 18];
    }
    default: return [255, 0, 255];
  }
}

async function livery(side = 512) {
  const px = new Uint8Array(side * side * 4), cell = side / 4;
  for (let y = 0; y < side; ++y)
    for (let x = 0; x < side; ++x) {
      const tile = Math.floor(y / cell) * 4 + Math.floor(x / cell);
      const c = paint(tile, (x % cell + 0.5) / cell, (y % cell + 0.5) / cell);
      px.set([...c, 255], (y * side + x) * 4);
    }
  return encodePngRgba8(side, side, px);
}

// The truck as glTF binary: flat-shaded faces, each a quad mapped to its tile (inset by two texels).
export async function writeTexturedTruck(file) {
  const pos = [], nrm = [], uv = [], idx = [];
  const tileUv = (tile, s, t) => {
    const inset = 2 / 512, u0 = (tile % 4) / 4 + inset, v0 = Math.floor(tile / 4) / 4 + inset, span = 0.25 - 2 * inset;
    return [u0 + s * span, v0 + t * span];
  };
  const quad = (corners, n, tile) => {  // corners clockwise seen from outside, from the top left
    const base = pos.length / 3;
    corners.forEach((c, k) => {
      pos.push(...c);
      nrm.push(...n);
      uv.push(...tileUv(tile, k === 1 || k === 2 ? 1 : 0, k >= 2 ? 1 : 0));
    });
    idx.push(base, base + 2, base + 1, base, base + 3, base + 2);
  };
  const box = ([x0, y0, z0], [x1, y1, z1], tiles) => {
    quad([[x1, y1, z1], [x1, y1, z0], [x1, y0, z0], [x1, y0, z1]], [1, 0, 0], tiles.px);
    quad([[x0, y1, z0], [x0, y1, z1], [x0, y0, z1], [x0, y0, z0]], [-1, 0, 0], tiles.nx);
    quad([[x0, y1, z0], [x1, y1, z0], [x1, y1, z1], [x0, y1, z1]], [0, 1, 0], tiles.py);
    quad([[x0, y0, z1], [x1, y0, z1], [x1, y0, z0], [x0, y0, z0]], [0, -1, 0], tiles.ny);
    quad([[x0, y1, z1], [x1, y1, z1], [x1, y0, z1], [x0, y0, z1]], [0, 0, 1], tiles.pz);
    quad([[x1, y1, z0], [x0, y1, z0], [x0, y0, z0], [x1, y0, z0]], [0, 0, -1], tiles.nz);
  };
  const T = TILE;
  // Closed parts that touch nowhere: the body above the wheels' tops, a frame between them, axles short of them.
  const under = { px: T.under, nx: T.under, py: T.under, ny: T.under, pz: T.under, nz: T.under };
  box([-2, 0.8, -0.9], [0.8, 2.7, 0.9], { px: T.cargoEnd, nx: T.cargoEnd, py: T.roof, ny: T.under, pz: T.cargoSide, nz: T.cargoSide });
  box([0.85, 0.8, -0.85], [2.0, 2.05, 0.85], { px: T.cabFront, nx: T.cabBack, py: T.roof, ny: T.under, pz: T.cabSide, nz: T.cabSide });
  box([-1.9, 0.6, -0.5], [1.9, 0.78, 0.5], under);
  for (const x of [-1.3, 1.4]) box([x - 0.05, 0.31, -0.58], [x + 0.05, 0.41, 0.58], under);
  const wheel = (cx, cz, dir) => {  // a 16-sided wheel, radius 0.36, 0.28 wide, its hub facing `dir` (+1/-1 z)
    const r = 0.36, cy = 0.36, z0 = cz, z1 = cz + 0.28 * dir, k = 16;
    for (let i = 0; i < k; ++i) {
      const a0 = i * 2 * Math.PI / k, a1 = (i + 1) * 2 * Math.PI / k, am = (a0 + a1) / 2;
      const p = (a, z) => [cx + r * Math.cos(a), cy + r * Math.sin(a), z];
      const c = dir > 0 ? [p(a0, z1), p(a1, z1), p(a1, z0), p(a0, z0)] : [p(a1, z1), p(a0, z1), p(a0, z0), p(a1, z0)];
      quad(c, [Math.cos(am), Math.sin(am), 0], T.tread);
    }
    for (const [z, n] of [[z1, dir], [z0, -dir]]) {  // the two faces, fans with the hub tile mapped on
      const base = pos.length / 3;
      pos.push(cx, cy, z); nrm.push(0, 0, n); uv.push(...tileUv(T.hub, 0.5, 0.5));
      for (let i = 0; i <= k; ++i) {
        const a = i * 2 * Math.PI / k;
        pos.push(cx + r * Math.cos(a), cy + r * Math.sin(a), z); nrm.push(0, 0, n);
        uv.push(...tileUv(T.hub, 0.5 + 0.5 * Math.cos(a), 0.5 - 0.5 * Math.sin(a)));
      }
      for (let i = 0; i < k; ++i) idx.push(...(n > 0 ? [base, base + 1 + i, base + 2 + i] : [base, base + 2 + i, base + 1 + i]));
    }
  };
  for (const x of [-1.3, 1.4]) { wheel(x, 0.6, 1); wheel(x, -0.6, -1); }
  const png = await livery();
  const f32 = (a) => Buffer.from(new Float32Array(a).buffer), pad4 = (b) => Buffer.concat([b, Buffer.alloc((4 - b.length % 4) % 4)]);
  const parts = [f32(pos), f32(nrm), f32(uv), Buffer.from(new Uint32Array(idx).buffer), Buffer.from(png)].map(pad4);
  let offset = 0;
  const views = parts.map((p, k) => { const v = { buffer: 0, byteOffset: offset, byteLength: k === 4 ? png.length : p.length }; offset += p.length; return v; });
  const n = pos.length / 3, lo = [0, 1, 2].map((c) => Math.min(...pos.filter((_, i) => i % 3 === c))), hi = [0, 1, 2].map((c) => Math.max(...pos.filter((_, i) => i % 3 === c)));
  const gltf = {
    asset: { version: '2.0', generator: 'impostor web/bench/held_out.mjs' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0, name: 'delivery truck' }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0, NORMAL: 1, TEXCOORD_0: 2 }, indices: 3, material: 0 }] }],
    materials: [{ name: 'livery', pbrMetallicRoughness: { baseColorTexture: { index: 0 }, metallicFactor: 0, roughnessFactor: 0.8 } }],
    textures: [{ source: 0, sampler: 0 }], samplers: [{ magFilter: 9729, minFilter: 9729 }], images: [{ bufferView: 4, mimeType: 'image/png' }],
    accessors: [{ bufferView: 0, componentType: 5126, count: n, type: 'VEC3', min: lo, max: hi }, { bufferView: 1, componentType: 5126, count: n, type: 'VEC3' },
      { bufferView: 2, componentType: 5126, count: n, type: 'VEC2' }, { bufferView: 3, componentType: 5125, count: idx.length, type: 'SCALAR' }],
    bufferViews: views, buffers: [{ byteLength: offset }],
  };
  const json = Buffer.from(JSON.stringify(gltf));
  const jsonChunk = Buffer.concat([json, Buffer.alloc((4 - json.length % 4) % 4, 0x20)]), bin = Buffer.concat(parts);
  const header = Buffer.alloc(12), jh = Buffer.alloc(8), bh = Buffer.alloc(8);
  header.writeUInt32LE(0x46546c67, 0); header.writeUInt32LE(2, 4); header.writeUInt32LE(12 + 8 + jsonChunk.length + 8 + bin.length, 8);
  jh.writeUInt32LE(jsonChunk.length, 0); jh.writeUInt32LE(0x4e4f534a, 4);
  bh.writeUInt32LE(bin.length, 0); bh.writeUInt32LE(0x004e4942, 4);
  fs.writeFileSync(file, Buffer.concat([header, jh, jsonChunk, bh, bin]));
  return { triangles: idx.length / 3 };
}

if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1])) {
  const out = process.argv[2] || fs.mkdtempSync(path.join(os.tmpdir(), 'impostor-held-out-'));
  fs.mkdirSync(out, { recursive: true });
  const truck = path.join(out, 'textured_truck.glb');
  const { triangles } = await writeTexturedTruck(truck);
  console.log(`${truck}: ${triangles} triangles, one 512² livery texture`);
  const cases = [{ name: 'textured truck, default bake', mesh: truck, atlas: path.join(out, 'truck'), bake: [], frames: [0],
    views: ['35,15', '150,25', '250,-10', '90,60'], verify: [] }];
  const figure = path.join(models, 'RiggedFigure.glb');
  if (fs.existsSync(figure))
    cases.push({ name: 'RiggedFigure, its clip in 6 frames', mesh: figure, atlas: path.join(out, 'figure'), bake: ['--animation', '0', '--frames', '6'],
      frames: [0, 2, 5], views: ['30,10', '200,20'], verify: ['--frames', '0,2,5', '--views', '6'] });
  const session = await openSession();
  try {
    for (const c of cases) {
      const t0 = Date.now();
      execFileSync(impostor, ['bake', c.mesh, '-o', c.atlas, '--quiet', ...c.bake]);
      console.log(`\n${c.name}: baked in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
      for (const frame of c.frames)
        for (const view of c.views) {
          const png = path.join(out, `preview-${path.basename(c.atlas)}-${frame}-${view}.png`);
          execFileSync(impostor, ['preview', c.atlas, '-o', png, '--view', view, '--size', '512x384', '--frame', String(frame), '--quiet']);
          const ref = await decodePng(new Uint8Array(fs.readFileSync(png)), png);
          const r = await session.draw({ atlas: c.atlas, view, size: '512x384', frame });
          const ours = new Uint8Array(Buffer.from(r.rgba, 'base64'));
          const { psnr, offShare } = comparePictures(ref.data, ours, r.width, r.height);
          fs.writeFileSync(path.join(out, `port-${path.basename(c.atlas)}-${frame}-${view}.png`), await encodePngRgba8(r.width, r.height, ours));
          console.log(`  frame ${frame} view ${view.padEnd(7)}: PSNR ${psnr === Infinity ? 'inf (identical)' : psnr.toFixed(1) + ' dB'}, ${(100 * offShare).toFixed(3)} % of pixels off by more than 0.1`);
        }
      const verify = (extra, tag) => {
        const json = path.join(out, `verify-${path.basename(c.atlas)}-${tag}.json`);
        const r = spawnSync(impostor, ['verify', c.mesh, c.atlas, '--json', json, '--quiet', ...c.verify, ...extra], { encoding: 'utf8' });
        if (r.status !== 0 && r.status !== 1) throw new Error(`verify (${tag}): ${r.stderr}`);
        return JSON.parse(fs.readFileSync(json, 'utf8')).summary;
      };
      const port = verify(['--draw-command', `${process.execPath} ${path.join(web, 'render.mjs')} --verify`], 'port'), pre = verify([], 'preview');
      const line = (s) => `IoU ${s.iou_min.toFixed(4)}, depth p95 ${s.depth_error_p95_max.toFixed(5)} R, normal ${s.normal_error_median_deg_max.toFixed(2)} deg, albedo ${s.albedo_psnr_min.toFixed(2)} dB`;
      console.log(`  verify (${c.verify.length ? c.verify.join(' ') : '28 views'}), worst: port ${line(port)}\n${' '.repeat(26)}preview ${line(pre)}`);
    }
  } finally {
    await session.close();
  }
  console.log(`\npictures in ${out}`);
}
