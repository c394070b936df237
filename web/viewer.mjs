#!/usr/bin/env node
// node web/viewer.mjs ATLAS_DIR [--mesh FILE.glb] [--port N] [--shaders DIR]: serves the viewer (viewer.html)
// for one atlas folder on 127.0.0.1 and prints its address; open it in a browser with WebGL2 and
// EXT_texture_norm16. With --mesh (the mesh the atlas was baked from, glTF binary), instances near the
// camera are drawn as the mesh and fade to the impostor by dithering.
import path from 'node:path';
import fs from 'node:fs';
import { fileURLToPath } from 'node:url';
import { serve } from './render.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);
let atlas, mesh = null, port = 8080, shaders = process.env.IMPOSTOR_SHADERS || path.join(here, '..', 'build', 'libpreview', 'es');
for (let i = 0; i < argv.length; ++i) {
  if (argv[i] === '--port') port = Number(argv[++i]);
  else if (argv[i] === '--shaders') shaders = argv[++i];
  else if (argv[i] === '--mesh') mesh = argv[++i];
  else atlas = argv[i];
}
if (!atlas || !fs.existsSync(path.join(atlas, 'manifest.json'))) {
  console.error('usage: node web/viewer.mjs ATLAS_DIR [--mesh FILE.glb] [--port N] [--shaders DIR] (a folder holding manifest.json)');
  process.exit(2);
}
if (mesh && !/\.glb$/i.test(mesh)) {
  console.error(`viewer.mjs: --mesh ${mesh}: the viewer loads glTF binary (.glb) meshes`);
  process.exit(2);
}
if (mesh && !fs.existsSync(mesh)) {
  console.error(`viewer.mjs: --mesh ${mesh}: no such file`);
  process.exit(2);
}
const roots = [['/atlas/', atlas], ['/shaders/', shaders], ['/', here]];
if (mesh) roots.unshift(['/mesh/', path.dirname(path.resolve(mesh))]);
const server = await serve(roots, port);
const query = mesh ? `count=50&mesh=${encodeURIComponent(path.basename(mesh))}` : 'count=50';
console.log(`viewer: http://127.0.0.1:${server.address().port}/viewer.html?${query} (Ctrl-C to stop)`);
