#!/usr/bin/env node
// node web/render.mjs ATLAS_DIR -o OUT.png [--view AZ,EL] [--size WxH] [--frame N] [--mode opaque|reflective|translucent] [--shaders DIR]
// node web/render.mjs --verify CAMERAS_JSON DIR   (what impostor verify --draw-command 'node web/render.mjs --verify' runs)
// The WebGL2 port drawing one view of an atlas in headless chromium, with `impostor preview`'s camera
// (an orbit at 3 bounding radii, 40 degree field of view), lighting and black background, so the two
// compare pixel for pixel. Chromium: $CHROMIUM or /usr/bin/chromium (ANGLE on the system's GL: Mesa's
// llvmpipe here; IMPOSTOR_ANGLE=swiftshader for chromium's own). Shaders: --shaders, $IMPOSTOR_SHADERS, or the build's build/libpreview/es/.
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { encodePngRgba8 } from './src/png.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));

function usage(why) {
  console.error(`render.mjs: ${why}\nusage: node web/render.mjs ATLAS_DIR -o OUT.png [--view AZ,EL] [--size WxH] [--frame N] [--mode opaque|reflective|translucent] [--shaders DIR]`);
  process.exit(2);
}

export function parseArgs(argv) {
  const o = { mode: 'opaque', view: '30,20', size: '512x512', frame: 0, shaders: process.env.IMPOSTOR_SHADERS || path.join(here, '..', 'build', 'libpreview', 'es') };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i], next = () => (i + 1 < argv.length ? argv[++i] : usage(`${a} needs a value`));
    if (a === '-o' || a === '--output') o.output = next();
    else if (a === '--view') o.view = next();
    else if (a === '--size') o.size = next();
    else if (a === '--frame') o.frame = Number(next());
    else if (a === '--mode') o.mode = next();
    else if (a === '--shaders') o.shaders = next();
    else if (a.startsWith('-')) usage(`unknown option ${a}`);
    else if (!o.atlas) o.atlas = a;
    else usage(`unexpected ${a}`);
  }
  if (!o.atlas) usage('no atlas folder given');
  if (!o.output) usage('no output given (-o OUT.png)');
  if (!/^-?[\d.]+,-?[\d.]+$/.test(o.view)) usage(`--view ${o.view}: not AZ,EL`);
  const m = /^(\d+)x(\d+)$/.exec(o.size);
  if (!m || +m[1] < 1 || +m[2] < 1 || +m[1] > 8192 || +m[2] > 8192) usage(`--size ${o.size}: not WxH (1 to 8192)`);
  if (!Number.isInteger(o.frame) || o.frame < 0) usage('--frame must be a whole number, 0 or more');
  if (!['opaque', 'reflective', 'translucent'].includes(o.mode)) usage(`--mode ${o.mode}: opaque, reflective or translucent`);
  return o;
}

const TYPES = { '.html': 'text/html', '.mjs': 'text/javascript', '.js': 'text/javascript', '.json': 'application/json' };

// Serves the port (web/), the atlas and the shaders on 127.0.0.1 (ES modules do not load from file://).
export function serve(roots, port = 0) {
  const server = http.createServer((req, res) => {
    const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    for (const [prefix, dir] of server.roots) {
      if (!url.startsWith(prefix)) continue;
      const file = path.resolve(dir, '.' + url.slice(prefix.length - 1));
      const outside = (base, f) => { const rel = path.relative(base, f); return rel.startsWith('..') || path.isAbsolute(rel); };
      if (outside(path.resolve(dir), file)) break;  // outside its folder (%2e%2e, a sibling)
      // Followed through symbolic links, still inside the folder's own real path (a link inside an atlas to
      // a file elsewhere is not served).
      let real;
      try {
        real = fs.realpathSync(file);
        if (outside(fs.realpathSync(dir), real)) break;
      } catch {
        break;
      }
      fs.readFile(real, (err, data) => {
        if (err) { res.writeHead(404); res.end(); return; }
        res.writeHead(200, { 'Content-Type': TYPES[path.extname(file)] || 'application/octet-stream' });
        res.end(data);
      });
      return;
    }
    res.writeHead(404);
    res.end();
  });
  server.roots = [...roots];  // [prefix, folder], the first match serves
  return new Promise((resolve) => server.listen(port, '127.0.0.1', () => resolve(server)));
}

// Chromium headless through puppeteer-core, with ANGLE on the system's GL (see the top of this file).
export async function launchChromium() {
  const { default: puppeteer } = await import('puppeteer-core');
  const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(executablePath)) throw new Error(`${executablePath}: no chromium (install Debian's chromium, or set CHROMIUM)`);
  // ANGLE on the system's OpenGL ES through EGL (a GPU's driver, or Mesa's llvmpipe); IMPOSTOR_ANGLE picks
  // another ANGLE back end (swiftshader: chromium's own software GL, which lacks EXT_texture_norm16).
  const angle = process.env.IMPOSTOR_ANGLE || 'gl-egl';
  const args = ['--use-gl=angle', `--use-angle=${angle}`, '--ignore-gpu-blocklist'];
  if (angle === 'swiftshader') args.push('--enable-unsafe-swiftshader');
  if (process.getuid && process.getuid() === 0) args.push('--no-sandbox');
  return puppeteer.launch({ executablePath, headless: true, args });
}

// A session of pictures in one chromium: `draw({ atlas, view, size, frame, mode })` renders one (atlas: a
// folder), `close()` ends it. Each picture is a fresh page, so nothing carries over between them.
export async function openSession(shaders = parseArgs(['x', '-o', 'x']).shaders) {
  if (!fs.existsSync(shaders)) throw new Error(`${shaders}: no such shader folder`);
  const atlases = new Map();  // served as /atlas/<k>/
  const server = await serve([['/shaders/', shaders], ['/', here]]);
  const browser = await launchChromium();
  const port = server.address().port;
  return {
    async draw({ atlas, view = '30,20', size = '512x512', frame = 0, mode = 'opaque' }) {
      if (!fs.existsSync(atlas)) throw new Error(`${atlas}: no such atlas folder`);
      if (!atlases.has(atlas)) atlases.set(atlas, String(atlases.size));
      server.roots.unshift([`/atlas/${atlases.get(atlas)}/`, atlas]);
      const page = await browser.newPage();
      try {
        await page.goto(`http://127.0.0.1:${port}/render.html?atlas=${atlases.get(atlas)}&view=${view}&size=${size}&frame=${frame}&mode=${mode}`);
        await page.waitForFunction('window.__result || window.__error', { timeout: 120000, polling: 100 });
        const error = await page.evaluate('window.__error');
        if (error) throw new Error(error);
        return await page.evaluate('window.__result');
      } finally {
        await page.close();
      }
    },
    async close() {
      await browser.close();
      server.close();
    },
  };
}

// The port's side of `impostor verify MESH ATLAS --draw-command 'node web/render.mjs --verify'`: verify runs it
// as `... --verify CAMERAS_JSON DIR`; it draws every camera listed into DIR/view_K.f32 (12 float32 a pixel,
// as cameras.json's `picture` says) and names the renderer in DIR/renderer.json. It refuses settings the port
// does not draw (another march, shadows, Fresnel, an environment image), in one line.
export async function verifyPictures(camerasFile, dir, shaders = parseArgs(['x', '-o', 'x']).shaders) {
  const req = JSON.parse(fs.readFileSync(camerasFile, 'utf8'));
  const r = req.render ?? {};
  const refuse = (what) => { throw new Error(`${camerasFile}: the port does not draw ${what}`); };
  if (r.march !== 'hierarchical') refuse(`the ${r.march} march (only the default, hierarchical)`);
  if (r.shadows) refuse('self-shadowing (--shadows)');
  if (r.fresnel) refuse('the Fresnel blend (--fresnel)');
  if (r.environment !== 'procedural') refuse(`an environment image (${r.environment})`);
  if (r.fetch_budget) refuse('a fetch budget');
  if (r.normal_lod) refuse('another normal mip level');
  if (r.lod_on_shells) refuse('level of detail on open shells');
  const { MARCH } = await import('./src/impostor_gl.mjs');
  if (r.linear_steps !== MARCH.linearSteps || r.binary_steps !== MARCH.binarySteps)
    refuse(`${r.linear_steps} linear and ${r.binary_steps} binary steps (it draws ${MARCH.linearSteps} and ${MARCH.binarySteps})`);
  const server = await serve([['/atlas/', req.atlas], ['/shaders/', shaders], ['/', here]]);
  const browser = await launchChromium();
  try {
    const page = await browser.newPage();
    await page.goto(`http://127.0.0.1:${server.address().port}/render.html?verify=1`);
    await page.waitForFunction('window.__ready || window.__error', { timeout: 120000, polling: 100 });
    const error = await page.evaluate('window.__error');
    if (error) throw new Error(error);
    const filter = await page.evaluate((m) => window.__filter(m), r.mode);
    if (filter !== r.filter) refuse(`the ${r.filter} filter (for ${r.mode} shading on this atlas it draws the ${filter} one)`);
    const light = req.lighting?.light_dir, ambient = req.lighting?.ambient;
    for (const [k, c] of req.cameras.entries()) {
      const camera = { eye: c.eye, target: c.target, up: c.up, fov: c.fov_deg, ortho: c.ortho, orthoHeight: c.ortho_height,
        width: c.width, height: c.height, near: c.near, far: c.far, frame: c.frame };
      const b64 = await page.evaluate((q) => window.__drawView(q), { camera, mode: r.mode, background: req.background, light, ambient });
      const file = path.join(dir, `view_${k}.f32`), tmp = `${file}.tmp-${process.pid}`;
      fs.writeFileSync(tmp, Buffer.from(b64, 'base64'));
      fs.renameSync(tmp, file);
    }
    fs.writeFileSync(path.join(dir, 'renderer.json'), JSON.stringify({ renderer: `WebGL2 port in chromium: ${await page.evaluate('window.__renderer')}` }));
    return req.cameras.length;
  } finally {
    await browser.close();
    server.close();
  }
}

export async function render(o) {
  const session = await openSession(o.shaders);
  try {
    return await session.draw(o);
  } finally {
    await session.close();
  }
}

if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1]) && process.argv[2] === '--verify') {
  const [camerasFile, dir] = process.argv.slice(3);
  if (!camerasFile || !dir) usage('--verify needs CAMERAS_JSON and DIR (impostor verify --draw-command appends them)');
  try {
    await verifyPictures(camerasFile, dir, process.env.IMPOSTOR_SHADERS || parseArgs(['x', '-o', 'x']).shaders);
  } catch (e) {
    console.error(`render.mjs: ${String(e.message || e).split('\n')[0]}`);
    process.exit(1);
  }
} else if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1])) {
  const o = parseArgs(process.argv.slice(2));
  try {
    const r = await render(o);
    const rgba = Buffer.from(r.rgba, 'base64');
    const tmp = o.output + '.tmp-' + process.pid;
    fs.writeFileSync(tmp, await encodePngRgba8(r.width, r.height, new Uint8Array(rgba.buffer, rgba.byteOffset, rgba.length)));
    fs.renameSync(tmp, o.output);
    console.log(`${o.output}: ${r.width} x ${r.height}, ${r.ms.toFixed(1)} ms (${r.renderer}); atlas loaded in ${r.loadMs.toFixed(0)} ms`);
  } catch (e) {
    console.error(`render.mjs: ${String(e.message || e).split('\n')[0]}`);
    process.exit(1);
  }
}
