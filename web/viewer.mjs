#!/usr/bin/env node
// node web/viewer.mjs ATLAS_DIR [--port N] [--shaders DIR]: serves the viewer (viewer.html) for one atlas
// folder on 127.0.0.1 and prints its address; open it in a browser with WebGL2 and EXT_texture_norm16.
import path from 'node:path';
import fs from 'node:fs';
import { fileURLToPath } from 'node:url';
import { serve } from './render.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);
let atlas, port = 8080, shaders = process.env.IMPOSTOR_SHADERS || path.join(here, '..', 'build', 'libpreview', 'es');
for (let i = 0; i < argv.length; ++i) {
  if (argv[i] === '--port') port = Number(argv[++i]);
  else if (argv[i] === '--shaders') shaders = argv[++i];
  else atlas = argv[i];
}
if (!atlas || !fs.existsSync(path.join(atlas, 'manifest.json'))) {
  console.error('usage: node web/viewer.mjs ATLAS_DIR [--port N] [--shaders DIR] (a folder holding manifest.json)');
  process.exit(2);
}
const server = await serve([['/atlas/', atlas], ['/shaders/', shaders], ['/', here]], port);
console.log(`viewer: http://127.0.0.1:${server.address().port}/viewer.html?count=50 (Ctrl-C to stop)`);
