// The KTX2 files an atlas's shader data is stored in (libbake/ktx2.h writes them): uncompressed formats,
// supercompression none or Zstandard (three.js's ZSTDDecoder, WebAssembly), one level after another.
import { ZSTDDecoder } from 'three/examples/jsm/libs/zstddec.module.js';

const ID = [0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A];
let zstd = null;  // one decoder, initialised once (a promise, so parallel reads wait for it)

// { vkFormat, width, height, depth, layers, levels: [Uint8Array] } (depth 0: 2D; layers 0: not an array).
export async function parseKtx2(bytes, name = 'texture') {
  const fail = (why) => { throw new Error(`${name}: not a KTX2 texture this port reads: ${why}`); };
  if (bytes.length < 80 || ID.some((b, i) => bytes[i] !== b)) fail('no KTX2 identifier');
  const v = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const u32 = (at) => v.getUint32(at, true), u64 = (at) => Number(v.getBigUint64(at, true));
  const t = { vkFormat: u32(12), width: u32(20), height: u32(24), depth: u32(28), layers: u32(32), levels: [] };
  const faces = u32(36), count = u32(40), scheme = u32(44);
  if (faces !== 1) fail(`faceCount ${faces}`);
  if (scheme !== 0 && scheme !== 2) fail(`supercompression scheme ${scheme}`);
  if (count < 1 || 80 + 24 * count > bytes.length) fail(`levelCount ${count}`);
  if (scheme === 2) {
    if (!zstd) { const d = new ZSTDDecoder(); zstd = d.init().then(() => d); }
    var decoder = await zstd;
  }
  for (let k = 0; k < count; ++k) {
    const off = u64(80 + 24 * k), len = u64(88 + 24 * k), raw = u64(96 + 24 * k);
    if (off + len > bytes.length) fail(`level ${k} lies outside the file`);
    const data = bytes.subarray(off, off + len);
    const level = scheme === 2 ? decoder.decode(data, raw) : data.slice();
    if (level.length !== raw) fail(`level ${k} holds ${level.length} bytes, not ${raw}`);
    t.levels.push(level);
  }
  return t;
}
