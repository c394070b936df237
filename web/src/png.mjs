// A PNG decoder for the atlas's layer images, which browsers cannot decode for us: <img> and
// createImageBitmap give 8 bits per channel (and may premultiply or colour-manage), while the depth and
// octahedral normal images are 16-bit. Non-interlaced greyscale, grey-alpha, RGB and RGBA at 8 or 16 bits
// (what OpenImageIO writes); the zlib stream goes through the platform's DecompressionStream (browsers and
// Node 18+). Also a minimal 8-bit RGBA encoder (Node's zlib) for render.mjs's output.

const SIGNATURE = [137, 80, 78, 71, 13, 10, 26, 10];

async function inflate(bytes) {
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

function paeth(a, b, c) {
  const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

// { width, height, channels, bitDepth, data }: data is a Uint8Array (8 bits) or a Uint16Array (16 bits,
// host order), rows from the top, channels interleaved. Throws an Error naming `name` for anything else.
export async function decodePng(bytes, name = 'image') {
  const fail = (why) => { throw new Error(`${name}: not a PNG this port reads: ${why}`); };
  if (bytes.length < 8 || SIGNATURE.some((b, i) => bytes[i] !== b)) fail('no PNG signature');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let at = 8, width = 0, height = 0, bitDepth = 0, colorType = -1;
  const idat = [];
  while (at + 8 <= bytes.length) {
    const length = view.getUint32(at), type = String.fromCharCode(...bytes.subarray(at + 4, at + 8));
    if (at + 12 + length > bytes.length) fail(`chunk ${type} runs past the end`);
    const body = bytes.subarray(at + 8, at + 8 + length);
    if (type === 'IHDR') {
      width = view.getUint32(at + 8); height = view.getUint32(at + 12);
      bitDepth = body[8]; colorType = body[9];
      if (body[12] !== 0) fail('interlaced');
    } else if (type === 'IDAT') idat.push(body);
    else if (type === 'IEND') break;
    at += 12 + length;
  }
  const channels = { 0: 1, 2: 3, 4: 2, 6: 4 }[colorType];
  if (!channels) fail(`colour type ${colorType}`);
  if (bitDepth !== 8 && bitDepth !== 16) fail(`bit depth ${bitDepth}`);
  if (!(width > 0 && height > 0 && width <= 16384 && height <= 16384)) fail(`size ${width} x ${height}`);
  let total = 0;
  for (const c of idat) total += c.length;
  const z = new Uint8Array(total);
  let o = 0;
  for (const c of idat) { z.set(c, o); o += c.length; }
  const raw = await inflate(z);
  const bpp = channels * bitDepth / 8, stride = width * bpp;
  if (raw.length < height * (stride + 1)) fail('image data is short');
  const out = new Uint8Array(height * stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)], src = y * (stride + 1) + 1, dst = y * stride;
    for (let x = 0; x < stride; ++x) {
      const a = x >= bpp ? out[dst + x - bpp] : 0, b = y > 0 ? out[dst - stride + x] : 0;
      const c = x >= bpp && y > 0 ? out[dst - stride + x - bpp] : 0, v = raw[src + x];
      out[dst + x] = filter === 0 ? v : filter === 1 ? v + a : filter === 2 ? v + b
        : filter === 3 ? v + ((a + b) >> 1) : filter === 4 ? v + paeth(a, b, c) : fail(`row filter ${filter}`);
    }
  }
  if (bitDepth === 8) return { width, height, channels, bitDepth, data: out };
  const data = new Uint16Array(width * height * channels);
  for (let i = 0; i < data.length; ++i) data[i] = (out[2 * i] << 8) | out[2 * i + 1];
  return { width, height, channels, bitDepth, data };
}

function crc32(bytes) {
  let c = ~0;
  for (const b of bytes) {
    c ^= b;
    for (let k = 0; k < 8; ++k) c = (c >>> 1) ^ (0xEDB88320 & -(c & 1));
  }
  return ~c >>> 0;
}

// 8-bit RGBA rows from the top -> PNG bytes (Node only: zlib).
export async function encodePngRgba8(width, height, rgba) {
  const { deflateSync } = await import('node:zlib');
  const rows = Buffer.alloc(height * (width * 4 + 1));
  for (let y = 0; y < height; ++y) Buffer.from(rgba.buffer, rgba.byteOffset + y * width * 4, width * 4).copy(rows, y * (width * 4 + 1) + 1);
  const chunk = (type, body) => {
    const b = Buffer.alloc(12 + body.length);
    b.writeUInt32BE(body.length, 0);
    b.write(type, 4, 'ascii');
    body.copy(b, 8);
    b.writeUInt32BE(crc32(b.subarray(4, 8 + body.length)), 8 + body.length);
    return b;
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0); ihdr.writeUInt32BE(height, 4);
  ihdr[8] = 8; ihdr[9] = 6;
  return Buffer.concat([Buffer.from(SIGNATURE), chunk('IHDR', ihdr), chunk('IDAT', deflateSync(rows)), chunk('IEND', Buffer.alloc(0))]);
}
