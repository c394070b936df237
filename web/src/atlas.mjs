// An atlas folder as the textures the impostor shader reads (docs/atlas-format.md): the manifest, the layer
// images decoded and joined across bake axes exactly as the reference preview uploads them, and the
// shader data the bake stored (manifest version 3). `read(name)` returns a file's bytes (fetch in a page,
// fs in Node).
import { decodePng } from './png.mjs';
import { parseKtx2 } from './ktx2.mjs';

// libbake's octahedral decode and oct16 packing, in float32 as the C++ computes them.
const f = Math.fround;
function octDecode(ex, ey) {
  let x = ex, y = ey;
  const z = f(f(1 - Math.abs(ex)) - Math.abs(ey));
  if (z < 0) {
    x = f(f(1 - Math.abs(ey)) * (ex >= 0 ? 1 : -1));
    y = f(f(1 - Math.abs(ex)) * (ey >= 0 ? 1 : -1));
  }
  const inv = f(1 / f(Math.sqrt(f(f(f(x * x) + f(y * y)) + f(z * z)))));
  return [f(x * inv), f(y * inv), f(z * inv)];
}
const unorm16 = (c) => Math.trunc(f(f(Math.min(Math.max(c, 0), 1) * 65535) + 0.5));
function octEncode(n) {
  const s = f(f(Math.abs(n[0]) + Math.abs(n[1])) + Math.abs(n[2]));
  const x = f(n[0] / s), y = f(n[1] / s), z = f(n[2] / s);
  if (z >= 0) return [x, y];
  return [f(f(1 - Math.abs(y)) * (x >= 0 ? 1 : -1)), f(f(1 - Math.abs(x)) * (y >= 0 ? 1 : -1))];
}
// A normal from a file's two 16-bit values, through the reader's decode and the packed form it keeps
// (packNormalOct16, unpackNormalOct16), to the shader's RGB10_A2 texel (packNormal10); 0 for no surface.
function normal10(a, b) {
  if (a === 0 && b === 0) return 0;
  let n = octDecode(f(f(f(a / 65535) * 2) - 1), f(f(f(b / 65535) * 2) - 1));
  const len = f(Math.sqrt(f(f(f(n[0] * n[0]) + f(n[1] * n[1])) + f(n[2] * n[2]))));
  if (!(len > 0)) return 0;
  const e = octEncode([f(n[0] / len), f(n[1] / len), f(n[2] / len)]);
  const pa = unorm16(f(f(e[0] * 0.5) + 0.5)), pb = unorm16(f(f(e[1] * 0.5) + 0.5));
  n = octDecode(f(f(f(pa / 65535) * 2) - 1), f(f(f(pb / 65535) * 2) - 1));
  const u10 = (c) => Math.round(Math.min(Math.max(f(f(c * 0.5) + 0.5), 0), 1) * 1023);
  return (u10(n[0]) | (u10(n[1]) << 10) | (u10(n[2]) << 20) | (3 << 30)) >>> 0;
}

export class AtlasError extends Error {}

export async function loadAtlas(read, name = 'atlas') {
  const m = JSON.parse(new TextDecoder().decode(await read('manifest.json')));
  if (m.format !== 'true-impostor-atlas') throw new AtlasError(`${name}: manifest.json is not an impostor atlas`);
  if (!(m.version >= 3) || !m.shader_data)
    throw new AtlasError(`${name}: manifest version ${m.version} has no shader_data; bake it again with impostor (version 3 atlases hold what the shader reads)`);
  if (m.depth.format !== 'u8' && m.depth.format !== 'u16')
    throw new AtlasError(`${name}: ${m.depth.format} depth is stored as OpenEXR, which this port does not read (bake with --depth-format u16)`);
  const W = m.atlas.width, H = m.atlas.height, plane = W * H;
  const bakes = m.axis_bakes && m.axis_bakes.length ? m.axis_bakes : [{ axes: m.axes, layers: m.layers, depth: m.depth, normal: m.normal, albedo: m.albedo }];
  const axisLayers = [0, 0, 0], axisBase = [0, 0, 0];
  let total = 0;
  bakes.forEach((b, k) => { axisBase[k] = k ? Math.ceil(total / 4) * 4 : 0; axisLayers[k] = b.layers.count; total = axisBase[k] + b.layers.count; });
  const slices = Math.ceil(total / 4);
  const depth = new Uint16Array(plane * 4 * slices).fill(65535);
  const hasNormal = !!m.normal, hasAlbedo = !!m.albedo, oct = hasNormal && m.normal.format === 'oct16';
  // Block maps (manifest version 4, impostor bake --textures bc or astc): one KTX2 array per map and axis,
  // uploaded as the files hold them (bc: BC5 normals with their mips, BC1/BC3 albedo; astc: ASTC 4x4 both).
  const packed = (c) => c === 'bc' || c === 'astc';
  const normalBc = hasNormal && packed(m.normal.compression), albedoBc = hasAlbedo && packed(m.albedo.compression);
  for (const [map, on] of [['normal', m.normal?.compression], ['albedo', m.albedo?.compression]])
    if (on !== undefined && !packed(on)) throw new AtlasError(`${name}: ${map}.compression ${on} is not one this port reads (bc, astc)`);
  const normal = hasNormal && !normalBc ? new Uint32Array(plane * total) : null;
  const albedo = hasAlbedo && !albedoBc ? new Uint8Array(plane * total * 4) : null;
  const normalBlocks = normalBc ? [] : null, albedoBlocks = albedoBc ? [] : null;
  const blocks = async (fl, k, list, formats, map) => {
    const t = await parseKtx2(await read(fl.file), fl.file);
    if (!formats.includes(t.vkFormat) || t.width !== W || t.height !== H || t.layers !== axisLayers[k])
      throw new AtlasError(`${fl.file}: vkFormat ${t.vkFormat}, ${t.width} x ${t.height} x ${t.layers} layers; the manifest's ${map} needs ${formats.join(' or ')} of ${W} x ${H} x ${axisLayers[k]}`);
    list[k] = t;
  };
  const image = async (file) => {
    const img = await decodePng(await read(file), file);
    if (img.width !== W || img.height !== H) throw new AtlasError(`${file}: ${img.width} x ${img.height}, the manifest says ${W} x ${H}`);
    return img;
  };
  await Promise.all(bakes.flatMap((b, k) => [
    ...b.depth.files.map(async (fl) => {
      const img = await image(fl.file);
      const scale = img.bitDepth === 8 ? 257 : 1;  // u8 as the preview uploads it: RGBA16 unorm, v * 257
      fl.layers.forEach((l, c) => {
        if (l === null) return;
        const L = axisBase[k] + l, s = L >> 2, ch = L & 3;
        for (let i = 0; i < plane; ++i) depth[(s * plane + i) * 4 + ch] = img.data[i * img.channels + c] * scale;
      });
    }),
    ...(normalBc ? b.normal.files.map((fl) => blocks(fl, k, normalBlocks, m.normal.compression === 'astc' ? [157] : [141], 'normal')) : []),
    ...(albedoBc ? b.albedo.files.map((fl) => blocks(fl, k, albedoBlocks, m.albedo.compression === 'astc' ? [158] : [134, 138], 'albedo')) : []),
    ...(hasNormal && !normalBc ? b.normal.files : []).map(async (fl) => {
      const img = await image(fl.file);
      fl.layers.forEach((l, j) => {
        if (l === null) return;
        const base = (axisBase[k] + l) * plane;
        for (let i = 0; i < plane; ++i) {
          if (oct) normal[base + i] = normal10(img.data[i * 4 + 2 * j], img.data[i * 4 + 2 * j + 1]);
          else {
            const px = img.data.subarray(i * 3, i * 3 + 3);
            if (px[0] || px[1] || px[2]) {
              const v = [0, 1, 2].map((c) => f(f(f(px[c] / 255) * 2) - 1));
              const len = Math.hypot(...v);
              if (len * len >= 1e-8) {
                const e = octEncode(v.map((c) => f(c / len)));
                normal[base + i] = normal10(unorm16(f(f(e[0] * 0.5) + 0.5)), unorm16(f(f(e[1] * 0.5) + 0.5)));
              }
            }
          }
        }
      });
    }),
    ...(hasAlbedo && !albedoBc ? b.albedo.files : []).map(async (fl) => {
      const img = await image(fl.file);
      if (fl.layers[0] === null) return;
      albedo.set(img.data.subarray(0, plane * 4), (axisBase[k] + fl.layers[0]) * plane * 4);
    }),
  ]));
  const sd = {};
  await Promise.all(Object.entries(m.shader_data).filter(([, e]) => e && e.file).map(async ([key, e]) => {
    sd[key] = await parseKtx2(await read(e.file), e.file);
  }));
  return { manifest: m, width: W, height: H, layers: total, slices, axisLayers, axisBase, bakes, depth, normal, albedo,
    normalBlocks, albedoBlocks, hasNormal, hasAlbedo, shader: sd };
}

// The clip's frame at time t (seconds, wrapping around the period), as impostor preview --time picks it.
export function frameAt(manifest, t) {
  const list = manifest.frames.list ?? [];
  const times = list.map((f) => f.time ?? 0);
  if (times.length < 2) return 0;
  const period = manifest.frames.clip?.period ?? (times[times.length - 1] - times[0] + (times[1] - times[0]));
  const u = times[0] + ((((t - times[0]) % period) + period) % period);
  let k = 0;
  while (k + 1 < times.length && times[k + 1] <= u) ++k;
  return k;
}
