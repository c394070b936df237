// Fetching an atlas's files and the shaders in a page (render.html, viewer.html): bytes or text, an Error
// naming the address otherwise.
export async function fetchBytes(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status} ${r.statusText}`);
  return new Uint8Array(await r.arrayBuffer());
}

export async function fetchText(url) {
  return new TextDecoder().decode(await fetchBytes(url));
}

// The ES shaders served under `base` (render.mjs and viewer.mjs serve the build's under /shaders/).
export async function fetchShaders(base = '/shaders/') {
  return { vert: await fetchText(base + 'impostor.vert'), frag: await fetchText(base + 'impostor.frag') };
}
