// Two pictures of the same size compared as the port's tests hold them: PSNR over RGB (dB) and the share of
// pixels whose largest channel difference exceeds 0.1 (25.5 of 255). Also a difference picture.
export function comparePictures(a, b, width, height) {
  let se = 0, off = 0;
  const diff = new Uint8Array(width * height * 4);
  for (let i = 0; i < width * height; ++i) {
    let worst = 0;
    for (let c = 0; c < 3; ++c) {
      const d = a[i * 4 + c] - b[i * 4 + c];
      se += d * d;
      worst = Math.max(worst, Math.abs(d));
    }
    if (worst > 25.5) ++off;
    const v = Math.min(255, worst * 4);
    diff.set([v, v, v, 255], i * 4);
  }
  const mse = se / (width * height * 3);
  return { psnr: mse === 0 ? Infinity : 10 * Math.log10(255 * 255 / mse), offShare: off / (width * height), diff };
}
