// The port against the real mesh through verify's own metrics: `impostor verify MESH ATLAS --draw-command
// 'node web/render.mjs --verify'` has the port draw every one of verify's cameras (chromium, WebGL2) and
// compares its pictures with libtrace's renders of the mesh exactly as it compares the preview's. At the
// defaults the port's figures are the preview's (every view: IoU, depth and normal errors equal, PSNRs within
// 0.001 dB), on the shipped duck (three axes) and a one-axis truck.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { bake, impostor, root, tmp, truckObj, web } from './support/helpers.mjs';

const drawCommand = `${JSON.stringify(process.execPath)} ${JSON.stringify(path.join(web, 'render.mjs'))} --verify`;

function verify(mesh, atlas, name, ...args) {
  const json = path.join(tmp, `verify-${name}.json`);
  const r = spawnSync(impostor, ['verify', mesh, atlas, '--json', json, '--quiet', ...args], { encoding: 'utf8' });
  return { status: r.status, stderr: r.stderr, report: r.status === 0 || r.status === 1 ? JSON.parse(fs.readFileSync(json, 'utf8')) : null };
}

async function expectPreviewsFigures(mesh, atlas, name, ...args) {
  const [ours, ref] = [verify(mesh, atlas, `${name}-port`, '--draw-command', drawCommand, ...args), verify(mesh, atlas, `${name}-preview`, ...args)];
  assert.equal(ours.status, 0, ours.stderr);
  assert.equal(ref.status, 0, ref.stderr);
  assert.equal(ours.report.views.length, ref.report.views.length);
  let worst = 0;
  ours.report.views.forEach((v, k) => {
    const w = ref.report.views[k];
    for (const key of ['iou', 'depth_error_median', 'depth_error_p95', 'normal_error_median_deg'])
      assert.ok(Math.abs(v[key] - w[key]) <= 1e-6, `${name} ${v.name} ${key}: port ${v[key]}, preview ${w[key]}`);
    for (const key of ['albedo_psnr_db', 'color_psnr_db', 'image_psnr_db']) {
      worst = Math.max(worst, Math.abs(v[key] - w[key]));
      assert.ok(Math.abs(v[key] - w[key]) <= 1e-3, `${name} ${v.name} ${key}: port ${v[key]}, preview ${w[key]}`);
    }
  });
  const s = ours.report.summary;
  console.log(`${name}: ${ours.report.views.length} views, the port against the mesh: IoU ${s.iou_min.toFixed(4)}, depth p95 ${s.depth_error_p95_max.toFixed(5)} R, ` +
    `normal ${s.normal_error_median_deg_max.toFixed(2)} deg, albedo ${s.albedo_psnr_min.toFixed(1)} dB (the preview's within ${worst.toExponential(1)} dB); ${ours.report.render.renderer}`);
  assert.match(ours.report.render.renderer, /^WebGL2 port in chromium/);
}

// The duck's 28 default views take 24 s through the port (docs/web.md quotes them); the test draws 6, the
// near-vertical ones where the paper's billboard breaks among them.
test('the shipped duck at the default bake: the port\'s verify figures are the preview\'s', async () => {
  const glb = path.join(root, 'examples', 'duck', 'Duck.glb');
  await expectPreviewsFigures(glb, bake(glb, 'verify-duck'), 'duck', ...['30,20', '135,-25', '250,60', '90,0', '0,89.99', '0,-89.99'].flatMap((v) => ['--view', v]));
});

// (An animated figure's frames through verify: the Fox's frames 0 and 3 from 6 views each gave the preview's
// figures too, IoU 0.9574, 15 s more; port.test.mjs holds the port's frames to the preview's pixels.)
test('a one-axis truck (u8 depth, xyz8 normals)', async () => {
  const obj = truckObj();
  await expectPreviewsFigures(obj, bake(obj, 'verify-truck', '--axes', '1', '--depth-format', 'u8', '--normal-format', 'xyz8', '--resolution', '128'), 'truck one axis', '--views', '6');
});

test('settings the port does not draw are refused in one line (exit 13)', async () => {
  const glb = path.join(root, 'examples', 'duck', 'Duck.glb');
  const atlas = bake(glb, 'verify-duck-small', '--resolution', '64');
  const r = verify(glb, atlas, 'shadows', '--draw-command', drawCommand, '--views', '6', '--size', '64x64', '--shadows');
  assert.equal(r.status, 13);
  assert.match(r.stderr, /render\.mjs: .*cameras\.json: the port does not draw self-shadowing/);
  assert.match(r.stderr, /exited with status 1/);
});
