// What the port's tests share: the impostor binary (the C++ build), bakes into a temporary folder, the
// reference preview's pictures, the port's (render.mjs in headless chromium), and generated meshes.
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { decodePng } from '../../src/png.mjs';

export const web = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
export const root = path.resolve(web, '..');
export const impostor = process.env.IMPOSTOR || path.join(root, 'build', 'apps', 'impostor');
export const models = process.env.IMPOSTOR_MODELS || path.join(root, '..', 'shared', 'models');
if (!fs.existsSync(impostor)) throw new Error(`${impostor}: no impostor binary (build the C++ first, or set IMPOSTOR)`);

export const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'impostor-web-'));
process.on('exit', () => fs.rmSync(tmp, { recursive: true, force: true }));

export function bake(input, name, ...args) {
  const out = path.join(tmp, name);
  execFileSync(impostor, ['bake', input, '-o', out, '--quiet', ...args], { stdio: 'pipe' });
  return out;
}

export async function readPng(file) {
  return decodePng(new Uint8Array(fs.readFileSync(file)), file);
}

export async function preview(atlas, view, size, frame = 0, mode = 'opaque') {
  const out = path.join(tmp, `preview-${path.basename(atlas)}-${view}-${frame}-${mode}.png`);
  execFileSync(impostor, ['preview', atlas, '-o', out, '--view', view, '--size', size, '--frame', String(frame), '--mode', mode, '--quiet'], { stdio: 'pipe' });
  return readPng(out);
}

// render.mjs as a user runs it: { status, stdout, stderr, picture }.
export async function port(atlas, view, size, frame = 0, env = {}, mode = 'opaque') {
  const out = path.join(tmp, `port-${path.basename(atlas)}-${view}-${frame}-${mode}.png`);
  const r = spawnSync(process.execPath, [path.join(web, 'render.mjs'), atlas, '-o', out, '--view', view, '--size', size, '--frame', String(frame), '--mode', mode],
    { encoding: 'utf8', env: { ...process.env, ...env } });
  return { status: r.status, stdout: r.stdout, stderr: r.stderr, picture: r.status === 0 ? await readPng(out) : null };
}

// The port's picture through one chromium session for a whole test file (openSession); `close()` at the end.
let session = null;
export async function portPicture(atlas, view, size, frame = 0, mode = 'opaque') {
  const { openSession } = await import('../../render.mjs');
  session ??= await openSession(process.env.IMPOSTOR_SHADERS || path.join(root, 'build', 'libpreview', 'es'));
  const r = await session.draw({ atlas, view, size, frame, mode });
  const data = Buffer.from(r.rgba, 'base64');
  return { width: r.width, height: r.height, channels: 4, data: new Uint8Array(data.buffer, data.byteOffset, data.length) };
}
export async function closePort() {
  if (session) await session.close();
  session = null;
}

// A delivery truck of boxes (a colour per part), as OBJ with vertex colours: man-made, walled, flat faces.
export function truckObj() {
  const lines = [];
  let base = 1;
  const box = ([x0, y0, z0], [x1, y1, z1], [r, g, b]) => {
    for (const [x, y, z] of [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0], [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]])
      lines.push(`v ${x} ${y} ${z} ${r} ${g} ${b}`);
    for (const f of [[1, 4, 3, 2], [5, 6, 7, 8], [1, 2, 6, 5], [4, 8, 7, 3], [1, 5, 8, 4], [2, 3, 7, 6]])
      lines.push(`f ${f[0] + base - 1} ${f[1] + base - 1} ${f[2] + base - 1}`, `f ${f[0] + base - 1} ${f[2] + base - 1} ${f[3] + base - 1}`);
    base += 8;
  };
  box([-2, 0.4, -0.9], [0.8, 2.4, 0.9], [0.9, 0.9, 0.85]);   // cargo box
  box([0.85, 0.4, -0.85], [2.0, 1.7, 0.85], [0.8, 0.1, 0.1]);  // cab
  box([1.2, 1.1, -0.86], [1.9, 1.6, 0.86], [0.2, 0.3, 0.5]);  // windows
  for (const x of [-1.3, 1.4]) for (const z of [-0.95, 0.65]) box([x - 0.35, 0, z], [x + 0.35, 0.7, z + 0.3], [0.08, 0.08, 0.08]);
  const file = path.join(tmp, 'truck.obj');
  fs.writeFileSync(file, lines.join('\n') + '\n');
  return file;
}
