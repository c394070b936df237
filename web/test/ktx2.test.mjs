// A second reader of our KTX2 files: Khronos-format parsing by ktx-parse (the library three.js's tooling
// uses) agrees with what the manifest says of each shader data file, with the data format descriptor the
// specification gives for its vkFormat, and with this port's own reader level for level.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { read } from 'ktx-parse';
import { bake, root, truckObj } from './support/helpers.mjs';
import { parseKtx2 } from '../src/ktx2.mjs';

// Per vkFormat: bytes per texel, typeSize, and each sample's [bitOffset, bits, channel | qualifiers,
// sampleUpper] (Khronos Data Format 1.3: unorm's upper the largest value, an integer's 1, a float's 1.0f).
const ONE = 0x3F800000;
const FORMATS = {
  9: { bytes: 1, typeSize: 1, samples: [[0, 8, 0, 255]] },                                               // R8_UNORM
  64: { bytes: 4, typeSize: 4, samples: [[0, 10, 0, 1023], [10, 10, 1, 1023], [20, 10, 2, 1023], [30, 2, 15, 3]] },  // A2B10G10R10
  74: { bytes: 2, typeSize: 2, samples: [[0, 16, 0, 1]] },                                               // R16_UINT
  91: { bytes: 8, typeSize: 2, samples: [[0, 16, 0, 65535], [16, 16, 1, 65535], [32, 16, 2, 65535], [48, 16, 15, 65535]] },
  109: { bytes: 16, typeSize: 4, samples: [[0, 32, 0xC0, ONE], [32, 32, 0xC1, ONE], [64, 32, 0xC2, ONE], [96, 32, 0xCF, ONE]] },
};

for (const [name, input, args] of [['duck', path.join(root, 'examples', 'duck', 'Duck.glb'), ['--resolution', '128']],
  ['truck-one-axis', null, ['--axes', '1', '--resolution', '96']]]) {
  test(`ktx-parse reads every shader data file of the ${name} atlas as the manifest describes it`, async () => {
    const atlas = bake(input ?? truckObj(), `ktx-${name}`, ...args);
    const m = JSON.parse(fs.readFileSync(path.join(atlas, 'manifest.json'), 'utf8'));
    const entries = Object.entries(m.shader_data).filter(([, e]) => e && e.file);
    assert.ok(entries.length >= 4, `only ${entries.length} shader data files`);
    for (const [key, e] of entries) {
      const bytes = new Uint8Array(fs.readFileSync(path.join(atlas, e.file)));
      const c = read(bytes);
      const f = FORMATS[c.vkFormat];
      assert.ok(f, `${key}: vkFormat ${c.vkFormat}`);
      assert.equal(c.vkFormat, e.vk_format, key);
      assert.equal(c.typeSize, f.typeSize, key);
      assert.deepEqual([c.pixelWidth, c.pixelHeight, c.pixelDepth, c.layerCount, c.faceCount],
        [e.width, e.height, e.depth ?? 0, e.layers ?? 0, 1], key);
      assert.equal(c.levels.length, e.levels, key);
      assert.equal(c.supercompressionScheme, 2, `${key}: Zstandard`);
      assert.equal(c.keyValue.KTXwriter, `impostor ${m.generator.replace(/^impostor /, '')}`, key);
      const d = c.dataFormatDescriptor[0];
      assert.deepEqual([d.vendorId, d.descriptorType, d.versionNumber, d.colorModel, d.colorPrimaries, d.transferFunction, d.flags],
        [0, 0, 2, 1, 1, 1, 0], `${key}: basic block, RGBSDA, BT.709, linear, straight alpha`);
      assert.deepEqual(d.texelBlockDimension, [0, 0, 0, 0], key);
      assert.equal(d.bytesPlane[0], f.bytes, key);
      assert.deepEqual(d.samples.map((s) => [s.bitOffset, s.bitLength + 1, s.channelType, s.sampleUpper >>> 0]), f.samples, key);
      // Level k of W x H (x D) x layers, uncompressed as the specification's level index says.
      let total = 0;
      c.levels.forEach((l, k) => {
        const w = Math.max(1, c.pixelWidth >> k), h = Math.max(1, c.pixelHeight >> k);
        const dz = c.pixelDepth ? Math.max(1, c.pixelDepth >> k) : 1;
        assert.equal(l.uncompressedByteLength, w * h * dz * Math.max(1, c.layerCount) * f.bytes, `${key} level ${k}`);
        total += l.uncompressedByteLength;
      });
      assert.equal(total, e.bytes, `${key}: bytes`);
      const ours = await parseKtx2(bytes, e.file);
      assert.deepEqual(ours.levels.map((l) => l.length), c.levels.map((l) => l.uncompressedByteLength), key);
    }
  });
}

// Block maps (--textures bc and astc): BC5 normals with their mips and BC1 albedo, or ASTC 4x4 ones, per axis.
// Per vkFormat: the colour model (BC1A 128, BC5 132, ASTC 162), bytes per 4 x 4 block, and the samples
// [bitOffset, bits, channel, sampleUpper] (BC: one per 64-bit half; ASTC: one of the whole block).
const BLOCKS = {
  134: { name: 'BC1_RGBA_SRGB_BLOCK', model: 128, transfer: 2, bytes: 8, samples: [[0, 64, 1, 0xFFFFFFFF]] },
  141: { name: 'BC5_UNORM_BLOCK', model: 132, transfer: 1, bytes: 16, samples: [[0, 64, 0, 0xFFFFFFFF], [64, 64, 1, 0xFFFFFFFF]] },
  157: { name: 'ASTC_4x4_UNORM_BLOCK', model: 162, transfer: 1, bytes: 16, samples: [[0, 128, 0, 0xFFFFFFFF]] },
  158: { name: 'ASTC_4x4_SRGB_BLOCK', model: 162, transfer: 2, bytes: 16, samples: [[0, 128, 0, 0xFFFFFFFF]] },
};
for (const textures of ['bc', 'astc']) test(`ktx-parse reads the ${textures} normal and albedo arrays as the manifest names them`, async () => {
  const atlas = bake(path.join(root, 'examples', 'duck', 'Duck.glb'), `ktx-${textures}`, '--resolution', '96', '--textures', textures);
  const m = JSON.parse(fs.readFileSync(path.join(atlas, 'manifest.json'), 'utf8'));
  assert.equal(m.normal.compression, textures);
  assert.equal(m.version, 4);
  assert.equal(m.shader_data.normal_mips, undefined, 'BC5 normals hold their own mips');
  for (const b of m.axis_bakes)
    for (const map of ['normal', 'albedo']) {
      const [e] = b[map].files;
      const c = read(new Uint8Array(fs.readFileSync(path.join(atlas, e.file))));
      const f = BLOCKS[c.vkFormat];
      assert.ok(f, `${e.file}: vkFormat ${c.vkFormat}`);
      assert.equal(e.format, f.name);
      assert.equal(c.vkFormat >= 157, textures === 'astc', `${e.file}: ${f.name} with --textures ${textures}`);
      assert.equal(c.typeSize, 1);
      assert.deepEqual([c.pixelWidth, c.pixelHeight, c.pixelDepth, c.layerCount], [m.atlas.width, m.atlas.height, 0, b.layers.count]);
      assert.equal(c.levels.length, map === 'normal' ? 7 : 1, e.file);
      const d = c.dataFormatDescriptor[0];
      assert.deepEqual([d.colorModel, d.colorPrimaries, d.transferFunction, d.flags], [f.model, 1, f.transfer, 0], e.file);
      assert.deepEqual(d.texelBlockDimension, [3, 3, 0, 0], e.file);
      assert.equal(d.bytesPlane[0], f.bytes, e.file);
      assert.deepEqual(d.samples.map((s) => [s.bitOffset, s.bitLength + 1, s.channelType, s.sampleUpper >>> 0]), f.samples, e.file);
      c.levels.forEach((l, k) => {
        const w = Math.max(1, c.pixelWidth >> k), h = Math.max(1, c.pixelHeight >> k);
        assert.equal(l.uncompressedByteLength, Math.ceil(w / 4) * Math.ceil(h / 4) * c.layerCount * f.bytes, `${e.file} level ${k}`);
      });
    }
});
