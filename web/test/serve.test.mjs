// render.mjs's and viewer.mjs's local server: files under each folder it serves, nothing outside them (a
// URL with encoded dots, a sibling folder whose name starts like the served one, a symbolic link out).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { serve } from '../render.mjs';

test('the server answers inside its folders and 404 outside them', async () => {
  const root = fs.mkdtempSync(path.join(os.tmpdir(), 'impostor-serve-'));
  fs.mkdirSync(path.join(root, 'atlas'));
  fs.mkdirSync(path.join(root, 'atlas2'));
  fs.writeFileSync(path.join(root, 'atlas', 'manifest.json'), '{}');
  fs.writeFileSync(path.join(root, 'atlas2', 'secret'), 'no');
  fs.writeFileSync(path.join(root, 'secret'), 'no');
  fs.symlinkSync(path.join(root, 'secret'), path.join(root, 'atlas', 'link'));        // a link out of the folder
  fs.symlinkSync(path.join(root, 'atlas', 'manifest.json'), path.join(root, 'atlas', 'same'));  // one within it
  fs.symlinkSync(path.join(root, 'atlas'), path.join(root, 'alias'));                  // the folder through a link
  const server = await serve([['/atlas/', path.join(root, 'atlas')], ['/alias/', path.join(root, 'alias')]]);
  const base = `http://127.0.0.1:${server.address().port}`;
  try {
    for (const url of ['/atlas/manifest.json', '/atlas/same', '/alias/manifest.json'])
      assert.equal((await fetch(base + url)).status, 200, url);
    for (const url of ['/atlas/%2e%2e/secret', '/atlas/%2E%2E%2Fsecret', '/atlas/..%2fatlas2/secret', '/atlas/missing', '/secret', '/atlas/link', '/alias/link'])
      assert.equal((await fetch(base + url)).status, 404, url);
  } finally {
    server.close();
    fs.rmSync(root, { recursive: true, force: true });
  }
});
