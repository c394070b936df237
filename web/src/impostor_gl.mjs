// The impostor shader in WebGL2: an atlas (atlas.mjs) uploaded as the reference preview uploads it
// (libpreview/src/render/atlas_textures.cpp, impostor_renderer.cpp), the two std140 uniform blocks filled
// as libpreview/src/render/shader_contract.h lays them out, and instances drawn as camera-facing quads.
// The shaders are the GLSL ES 3.00 variant the C++ build writes (build/libpreview/es/, installed as
// share/impostor/shaders/es/).

// std140 offsets of `uniform ImpostorView` and `uniform ImpostorAtlas` (shader_contract.h asserts them).
const VIEW_BYTES = 192, ATLAS_BYTES = 352;
const UNIT = { uDepth: 0, uNormal: 1, uAlbedo: 2, uEnvMap: 3, uDepthLinear: 4, uNormalLinear: 5, uSmoothMask: 6,
  uPyramid: 7, uUnion: 8, uBounds: 9, uOccluder: 10 };
const VK = { R8_UNORM: 9, A2B10G10R10_UNORM_PACK32: 64, R16_UINT: 74, R16G16B16A16_UNORM: 91, R32G32B32A32_SFLOAT: 109 };
const AXIS = { x: 0, y: 1, z: 2 };
export const MODES = ['opaque', 'reflective', 'translucent'];
// The march's settings the port draws with: the preview's defaults (RenderOptions), which it does not change.
export const MARCH = { linearSteps: 16, binarySteps: 8, shadowSteps: 32 };

// libtrace's built-in environment (shading.glsl proceduralEnvironment), linear RGB, in float32: a sky above
// the horizon, a checker of 8 x 8 cells per quadrant below. What the translucent mode shows where no impostor
// covers a pixel.
const f32 = Math.fround;
export function proceduralEnvironment(d) {
  const l = f32(Math.sqrt(f32(f32(f32(d[0] * d[0]) + f32(d[1] * d[1])) + f32(d[2] * d[2]))));
  const n = d.map((c) => f32(c / l));
  if (n[1] >= 0) {
    const t = f32(Math.sqrt(n[1]));
    return [[0.8, 0.2], [0.85, 0.4], [0.9, 0.8]].map(([a, b]) => f32(f32(a) + f32(f32(f32(b) - f32(a)) * t)));
  }
  const az = f32(Math.atan2(n[0], n[2])), el = f32(Math.asin(Math.min(Math.max(n[1], -1), 1)));
  const cell = Math.floor(f32(f32(az * 8) / f32(Math.PI))) + Math.floor(f32(f32(el * 8) / f32(Math.PI)));
  return (cell & 1) === 0 ? [0.6, 0.6, 0.6].map(f32) : [0.15, 0.15, 0.15].map(f32);
}
const srgb8 = (c) => {
  c = Math.min(Math.max(c, 0), 1);
  const s = c <= 0.0031308 ? f32(c * f32(12.92)) : f32(f32(f32(1.055) * f32(Math.pow(c, f32(1 / 2.4)))) - f32(0.055));
  return Math.trunc(f32(f32(Math.min(Math.max(s, 0), 1) * 255) + 0.5));
};

export class PortError extends Error {}

// WebGL2 and the extensions the shader's textures need, or one clear line saying what is missing.
export function checkWebGL(gl) {
  if (!gl) throw new PortError('WebGL2 is not available in this browser (the impostor shader needs it)');
  const norm16 = gl.getExtension('EXT_texture_norm16');
  if (!norm16) throw new PortError(`EXT_texture_norm16 is missing (${gl.getParameter(gl.RENDERER)}): the depth layers and the occupancy pyramid are RGBA16 unorm textures`);
  return { norm16, RGBA16: norm16.RGBA16_EXT };
}

// Camera conventions of libtrace::Camera (orbit, basis, lookAt, perspective), in doubles.
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => { const l = Math.hypot(...a); return [a[0] / l, a[1] / l, a[2] / l]; };
function mul(a, b) {  // column-major 4x4
  const o = new Array(16).fill(0);
  for (let c = 0; c < 4; ++c) for (let r = 0; r < 4; ++r) for (let k = 0; k < 4; ++k) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return o;
}
const translate = (t) => [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, t[0], t[1], t[2], 1];

export function orbitCamera(target, azDeg, elDeg, distance, width, height, fovDeg = 40) {
  const a = azDeg * Math.PI / 180, e = elDeg * Math.PI / 180;
  const eye = [target[0] + distance * Math.cos(e) * Math.sin(a), target[1] + distance * Math.sin(e), target[2] + distance * Math.cos(e) * Math.cos(a)];
  return { eye, target, up: [0, 1, 0], fov: fovDeg, width, height, near: distance * 1e-3, far: distance * 10 };
}

function basis(cam) {
  const forward = norm(sub(cam.target, cam.eye));
  let hint = norm(cam.up);
  if (Math.abs(dot(hint, forward)) > 0.999999) {
    const ab = forward.map(Math.abs);
    hint = ab[0] <= ab[1] && ab[0] <= ab[2] ? [1, 0, 0] : ab[1] <= ab[2] ? [0, 1, 0] : [0, 0, 1];
    if (Math.abs(forward[1]) > 0.5) hint = [0, 0, forward[1] < 0 ? -1 : 1];
  }
  const right = norm(cross(forward, hint));
  return { right, up: cross(right, forward), forward };
}

function viewProjection(cam) {
  const { right: s, up: u, forward: f } = basis(cam);
  // glm::lookAt(eye, eye + f, u) times a translation by the eye: the eye at the origin (camera-relative).
  const view = [s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, 0, 0, 0, 1];
  const aspect = cam.width / cam.height, n = cam.near, fa = cam.far;
  let proj;
  if (cam.ortho) {  // glm::ortho(-h aspect, h aspect, -h, h, near, far), h half the view's height
    const h = cam.orthoHeight / 2;
    proj = [1 / (h * aspect), 0, 0, 0, 0, 1 / h, 0, 0, 0, 0, -2 / (fa - n), 0, 0, 0, -(fa + n) / (fa - n), 1];
  } else {
    const t = Math.tan(cam.fov * Math.PI / 360);
    proj = [1 / (aspect * t), 0, 0, 0, 0, 1 / t, 0, 0, 0, 0, -(fa + n) / (fa - n), -1, 0, 0, -(2 * fa * n) / (fa - n), 0];
  }
  return { viewProj: mul(proj, view), forward: f };
}

// A linked impostor program's uniform blocks bound to points 0 and 1 and its samplers set to their units
// (GLSL ES 3.00 cannot say so in the source). Leaves the program in use.
// `points`: the uniform-buffer binding points for ImpostorView and ImpostorAtlas (bindAtlas's); `use`: how to
// make it current (three.js keeps a cache of the current program).
export function bindProgram(gl, p, points = [0, 1], use = (q) => gl.useProgram(q)) {
  use(p);
  gl.uniformBlockBinding(p, gl.getUniformBlockIndex(p, 'ImpostorView'), points[0]);
  gl.uniformBlockBinding(p, gl.getUniformBlockIndex(p, 'ImpostorAtlas'), points[1]);
  for (const [name, unit] of Object.entries(UNIT)) {
    const loc = gl.getUniformLocation(p, name);
    if (loc) gl.uniform1i(loc, unit);
  }
}

export class ImpostorRenderer {
  // `sources`: { vert, frag } GLSL ES 3.00 text; `atlas`: loadAtlas's result; `mode`: 'opaque' or
  // 'reflective' (a mirror tinted by the albedo, one bounce inside the volume, the procedural sky).
  // `program: false` uploads the atlas and fills its block without compiling a program (impostor_mesh.mjs
  // has three.js compile its own); `center`: the atlas block's uCenter (the port folds the atlas's centre
  // into each instance and leaves it at 0; three's instanceMatrix is the object's transform, so there it is
  // the manifest's volume.center).
  constructor(gl, atlas, sources, { mode = 'opaque', program = true, center = [0, 0, 0] } = {}) {
    this.gl = gl;
    this.ext = checkWebGL(gl);
    this.atlas = atlas;
    this.axes = atlas.bakes.length;
    this.sources = sources;
    this.center = center;
    if (program) this.setMode(mode);
    else this.checkMode(mode);
    this.upload();
  }

  // The mode's index and the preview's default filter for it, or an error where the stored pyramid does not
  // fit that filter.
  checkMode(mode) {
    if (!MODES.includes(mode)) throw new PortError(`mode ${mode}: the port draws ${MODES.join(', ')}`);
    // The preview's default filter (--filter auto): nearest for opaque shading on one axis, else smooth.
    const smooth = this.axes > 1 || mode !== 'opaque';
    const reach = this.atlas.manifest.shader_data.pyramid.reach;
    if (reach !== (smooth ? 'smooth' : 'own'))
      throw new PortError(`${mode} shading on this atlas needs the smooth filter's pyramid; the atlas stores the ${reach} one (bake it on several axes)`);
    this.mode = MODES.indexOf(mode);
    this.smooth = smooth;
  }

  // The #defines of the mode's variant (ahead of the shaders' text, after #version).
  defines() {
    return { IMPOSTOR_MODE: this.mode, IMPOSTOR_SHADOWS: 0, IMPOSTOR_SMOOTH: this.smooth ? 1 : 0, IMPOSTOR_AXES: this.axes,
      IMPOSTOR_MARCH: 1, IMPOSTOR_FAR: 0, IMPOSTOR_NORMAL_OCT: !this.atlas.normalBlocks ? 0 : this.atlas.normalBlocks[0].vkFormat === 157 ? 2 : 1 };
  }

  // The shading mode's program (the textures stay). Error where the stored pyramid does not fit its filter.
  setMode(mode) {
    this.checkMode(mode);
    if (this.program) this.gl.deleteProgram(this.program);
    this.program = this.compile(this.sources);
  }

  // `extra`: more #defines (IMPOSTOR_OUTPUT for verify's buffers).
  compile({ vert, frag }, extra = {}) {
    const gl = this.gl;
    const defines = Object.entries({ ...this.defines(), ...extra }).map(([k, v]) => `#define ${k} ${v}\n`).join('');
    const withDefines = (src) => src.replace(/^#version 300 es\n/, (v) => v + defines);
    const shader = (type, src, name) => {
      const s = gl.createShader(type);
      gl.shaderSource(s, withDefines(src));
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new PortError(`${name} does not compile: ${gl.getShaderInfoLog(s)}`);
      return s;
    };
    const p = gl.createProgram();
    gl.attachShader(p, shader(gl.VERTEX_SHADER, vert, 'impostor.vert'));
    gl.attachShader(p, shader(gl.FRAGMENT_SHADER, frag, 'impostor.frag'));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new PortError(`the impostor shaders do not link: ${gl.getProgramInfoLog(p)}`);
    gl.useProgram(p);
    bindProgram(gl, p);
    return p;
  }

  texture(target, internal, format, type, img, { levels = img.levels.length, firstLevel = 0, min, mag, clamp = false } = {}) {
    const gl = this.gl, t = gl.createTexture();
    gl.bindTexture(target, t);
    const w = img.width << firstLevel, h = img.height << firstLevel;
    const d = target === gl.TEXTURE_3D ? img.depth : img.layers;
    if (target === gl.TEXTURE_2D) gl.texStorage2D(target, firstLevel + levels, internal, w, h);
    else gl.texStorage3D(target, firstLevel + levels, internal, w, h, d);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    img.levels.forEach((bytes, k) => {
      const lw = Math.max(1, img.width >> k), lh = Math.max(1, img.height >> k);
      const ld = target === gl.TEXTURE_3D ? Math.max(1, img.depth >> k) : img.layers;
      const data = type === gl.UNSIGNED_SHORT ? new Uint16Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 2)
        : type === gl.FLOAT ? new Float32Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 4)
        : type === gl.UNSIGNED_INT_2_10_10_10_REV ? new Uint32Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 4)
        : bytes;
      if (target === gl.TEXTURE_2D) gl.texSubImage2D(target, firstLevel + k, 0, 0, lw, lh, format, type, data);
      else gl.texSubImage3D(target, firstLevel + k, 0, 0, 0, lw, lh, ld, format, type, data);
    });
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, min ?? gl.NEAREST);
    gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, mag ?? gl.NEAREST);
    if (clamp) {
      gl.texParameteri(target, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(target, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    }
    return t;
  }

  upload() {
    const gl = this.gl, a = this.atlas, sd = a.shader, A = gl.TEXTURE_2D_ARRAY;
    const bytesOf = (arr) => new Uint8Array(arr.buffer, arr.byteOffset, arr.byteLength);
    const expect = (img, vk, what) => { if (!img || img.vkFormat !== vk) throw new PortError(`shader_data.${what}: missing or not vkFormat ${vk}`); };
    this.tex = {};
    this.tex.depth = this.texture(A, this.ext.RGBA16, gl.RGBA, gl.UNSIGNED_SHORT,
      { width: a.width, height: a.height, layers: a.slices, levels: [bytesOf(a.depth)] }, { clamp: true });
    // Block maps: a compressed array of every axis's layers at its base, each level as the file holds it.
    const blockArray = (list, format, what) => {
      const astc = list[0].vkFormat === 157 || list[0].vkFormat === 158;
      const name = astc ? 'WEBGL_compressed_texture_astc' : what === 'normal' ? 'EXT_texture_compression_rgtc' : 'WEBGL_compressed_texture_s3tc_srgb';
      if (!gl.getExtension(name)) throw new PortError(`${name} is missing (${gl.getParameter(gl.RENDERER)}): the atlas's ${what} map is block-compressed (bake with --textures png${astc ? ' or bc' : ''})`);
      const t = gl.createTexture(), levels = list[0].levels.length;
      gl.bindTexture(A, t);
      gl.texStorage3D(A, levels, format, a.width, a.height, a.layers);
      list.forEach((img, k) => img.levels.forEach((bytes, l) =>
        gl.compressedTexSubImage3D(A, l, 0, 0, a.axisBase[k], Math.max(1, img.width >> l), Math.max(1, img.height >> l), img.layers, format, bytes)));
      gl.texParameteri(A, gl.TEXTURE_MIN_FILTER, levels > 1 ? gl.NEAREST_MIPMAP_NEAREST : gl.NEAREST);
      gl.texParameteri(A, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(A, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(A, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      return t;
    };
    // COMPRESSED_RED_GREEN_RGTC2, or COMPRESSED_RGBA_ASTC_4x4 (read as R and A: IMPOSTOR_NORMAL_OCT 2)
    if (a.normalBlocks) this.tex.normal = blockArray(a.normalBlocks, a.normalBlocks[0].vkFormat === 157 ? 0x93B0 : 0x8DBD, 'normal');
    if (a.albedoBlocks) {  // COMPRESSED_SRGB_ALPHA_S3TC_DXT1 / DXT5, or COMPRESSED_SRGB8_ALPHA8_ASTC_4x4
      const vk = a.albedoBlocks[0].vkFormat;
      this.tex.albedo = blockArray(a.albedoBlocks, vk === 158 ? 0x93D0 : vk === 138 ? 0x8C4F : 0x8C4D, 'albedo');
    }
    if (a.normal) {
      expect(sd.normal_mips, VK.A2B10G10R10_UNORM_PACK32, 'normal_mips');
      const levels = 1 + sd.normal_mips.levels.length;
      this.tex.normal = this.texture(A, gl.RGB10_A2, gl.RGBA, gl.UNSIGNED_INT_2_10_10_10_REV,
        { width: a.width, height: a.height, layers: a.layers, levels: [bytesOf(a.normal)] },
        { levels, min: gl.NEAREST_MIPMAP_NEAREST, clamp: true });
      const mips = sd.normal_mips;
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      mips.levels.forEach((bytes, k) => gl.texSubImage3D(A, k + 1, 0, 0, 0, Math.max(1, mips.width >> k), Math.max(1, mips.height >> k),
        a.layers, gl.RGBA, gl.UNSIGNED_INT_2_10_10_10_REV, new Uint32Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 4)));
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    }
    if (a.albedo)
      this.tex.albedo = this.texture(A, gl.SRGB8_ALPHA8, gl.RGBA, gl.UNSIGNED_BYTE,
        { width: a.width, height: a.height, layers: a.layers, levels: [a.albedo] }, { clamp: true });
    expect(sd.smooth_mask, VK.R16_UINT, 'smooth_mask');
    this.tex.mask = this.texture(gl.TEXTURE_2D, gl.R16UI, gl.RED_INTEGER, gl.UNSIGNED_SHORT, sd.smooth_mask);
    expect(sd.pyramid, VK.R16G16B16A16_UNORM, 'pyramid');
    this.tex.pyramid = this.texture(A, this.ext.RGBA16, gl.RGBA, gl.UNSIGNED_SHORT, sd.pyramid, { min: gl.NEAREST_MIPMAP_NEAREST });
    if (sd.union_grid) {
      expect(sd.union_grid, VK.R8_UNORM, 'union_grid');
      this.tex.union = this.texture(gl.TEXTURE_3D, gl.R8, gl.RED, gl.UNSIGNED_BYTE, sd.union_grid, { min: gl.NEAREST_MIPMAP_NEAREST });
    }
    expect(sd.bounds, VK.R32G32B32A32_SFLOAT, 'bounds');
    this.tex.bounds = this.texture(gl.TEXTURE_2D, gl.RGBA32F, gl.RGBA, gl.FLOAT, sd.bounds);
    this.linear = gl.createSampler();
    gl.samplerParameteri(this.linear, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_NEAREST);
    gl.samplerParameteri(this.linear, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.samplerParameteri(this.linear, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.samplerParameteri(this.linear, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    const quad = this.quad = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, quad);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
    this.instances = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, this.instances);
    for (let c = 0; c < 5; ++c) {  // the model matrix (locations 1-4) and the frame (5), 17 floats an instance
      gl.enableVertexAttribArray(1 + c);
      gl.vertexAttribPointer(1 + c, c < 4 ? 4 : 1, gl.FLOAT, false, 17 * 4, 16 * c);
      gl.vertexAttribDivisor(1 + c, 1);
    }
    this.viewBlock = gl.createBuffer();
    this.atlasBlock = gl.createBuffer();
    this.fillAtlasBlock();
  }

  fillAtlasBlock() {
    const gl = this.gl, a = this.atlas, m = a.manifest;
    const buf = new ArrayBuffer(ATLAS_BYTES), F = new Float32Array(buf), I = new Int32Array(buf);
    const axesOf = (b) => [AXIS[b.axes.u], AXIS[b.axes.v], AXIS[b.axes.w]];
    const mat3 = (at, cols) => cols.forEach((col, c) => col.forEach((v, r) => { F[at / 4 + c * 4 + r] = v; }));
    // to_uvw[primary axis k][k] = 1: column axes[k], row k.
    const p = axesOf(a.bakes[0]);
    const toUvw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    for (let k = 0; k < 3; ++k) toUvw[p[k]][k] = 1;
    mat3(0, toUvw);
    for (let k = 0; k < 3; ++k) {
      let perm = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
      const w = [0, 0, 0];
      if (k < a.bakes.length) {
        const ax = axesOf(a.bakes[k]), toK = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
        for (let c = 0; c < 3; ++c) toK[ax[c]][c] = 1;
        // perm = to_k * transpose(to_uvw), column-major: perm[col][row] = sum_j toK[j][row] * toUvw[j][col]
        perm = [0, 1, 2].map((col) => [0, 1, 2].map((row) => [0, 1, 2].reduce((s, j) => s + toK[j][row] * toUvw[j][col], 0)));
        w[ax[2]] = 1;
      }
      mat3(48 + 48 * k, perm);
      F.set([...w, 0], (192 + 16 * k) / 4);
    }
    I.set([...a.axisLayers, 0], 240 / 4);
    I.set([...a.axisBase, 0], 256 / 4);
    const v = m.volume, H = v.half_size, frames = m.frames;
    F.set([...this.center, v.radius], 272 / 4);
    F.set([a.width, a.height, H, Math.fround(v.radius / (2 * H)) * 1.0001], 288 / 4);
    F[304 / 4] = 1 / m.resolution;
    F[308 / 4] = m.resolution;
    F[312 / 4] = frames.gutter || 0;
    I[316 / 4] = frames.grid ? frames.grid[0] : 1;
    I[320 / 4] = a.bakes[0].layers.count;
    I[324 / 4] = a.hasNormal ? 1 : 0;
    I[328 / 4] = a.hasAlbedo ? 1 : 0;
    I[332 / 4] = a.shader.pyramid.levels.length - 1;
    const list = frames.list || [];
    I[336 / 4] = list.length === (frames.count || 1) && list.every((fr) => fr.bounds) ? 1 : 0;
    gl.bindBuffer(gl.UNIFORM_BUFFER, this.atlasBlock);
    gl.bufferData(gl.UNIFORM_BUFFER, buf, gl.STATIC_DRAW);
  }

  fillViewBlock(view) {
    const gl = this.gl, a = this.atlas, m = a.manifest;
    const buf = new ArrayBuffer(VIEW_BYTES), F = new Float32Array(buf), I = new Int32Array(buf);
    const { viewProj, forward } = view, light = norm(view.light ?? [0.4, 0.8, 0.45]);
    F.set(viewProj, 0);
    // The eye: the origin where viewProj is camera-relative (draw()), else view.worldEye (impostor_mesh.mjs:
    // three's matrices are absolute); the ambient term.
    F.set([...(view.worldEye ?? [0, 0, 0]), view.ambient ?? 0.25], 64 / 4);
    F.set(forward, 80 / 4); I[92 / 4] = view.ortho ? 1 : 0;
    F.set(light, 96 / 4); F[108 / 4] = m.optics?.ior ?? 1.5;  // the translucent mode's optics: the atlas's
    F.set(m.optics?.absorption ?? [0, 0, 0], 112 / 4); I[124 / 4] = 8;  // absorption per unit, max bounces
    I.set([MARCH.linearSteps, MARCH.binarySteps, MARCH.shadowSteps, 0, 0], 128 / 4);  // steps; fresnel; environment map
    F[148 / 4] = 0;                              // normal lod
    const u = m.shader_data.union_grid;
    I[152 / 4] = u ? u.first_level : 99;
    I[156 / 4] = u ? u.width : 0;
    I[160 / 4] = 0;                              // fetch counter
    F[164 / 4] = (m.open_surfaces?.open_triangles ?? 0) > 0 ? 0 : 0.5;  // lod pixels (not on open shells)
    I[168 / 4] = 0;                              // fetch budget
    F[172 / 4] = view.near;
    I[176 / 4] = 0; F[180 / 4] = view.far; I[184 / 4] = 1 << 30; I[188 / 4] = 0;  // no occlusion pre-pass
    gl.bindBuffer(gl.UNIFORM_BUFFER, this.viewBlock);
    gl.bufferData(gl.UNIFORM_BUFFER, buf, gl.DYNAMIC_DRAW);
  }

  // Draws `instances` ({ model: column-major object-to-world, frame }) into the bound framebuffer with
  // depth testing (it writes the hit's depth), for a view { viewProj (camera-relative: the eye at the
  // origin), eye, forward, near, far, ortho, light, ambient }. Nearest first, as the preview orders them.
  draw(view, instances, program = this.program) {
    const gl = this.gl, a = this.atlas;
    const center = a.manifest.volume.center, toEye = translate(view.eye.map((c) => -c));
    const placed = instances.map((inst) => {
      const m = inst.model ?? translate([0, 0, 0]);
      const c = [0, 1, 2].map((r) => m[r] * center[0] + m[4 + r] * center[1] + m[8 + r] * center[2] + m[12 + r] - view.eye[r]);
      return { d: Math.hypot(...c), m, frame: Math.min(Math.max(inst.frame ?? 0, 0), (a.manifest.frames.count ?? 1) - 1) };
    }).sort((x, y) => x.d - y.d);
    const data = new Float32Array(placed.length * 17);
    // Object space relative to the atlas's centre, world relative to the eye (impostor_renderer.cpp render()).
    placed.forEach((p, i) => { data.set(mul(mul(toEye, p.m), translate(center)), i * 17); data[i * 17 + 16] = p.frame; });
    gl.bindVertexArray(this.vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.instances);
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.STREAM_DRAW);
    gl.useProgram(program);
    this.bindAtlas(view);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.depthMask(true);
    gl.disable(gl.BLEND);
    gl.disable(gl.CULL_FACE);
    gl.drawArraysInstanced(gl.TRIANGLE_STRIP, 0, 4, placed.length);
    gl.bindVertexArray(null);
    this.unbindSamplers();
  }

  // Fills the view block for `view` and binds both blocks and every texture at its unit, for the next draw
  // with a program bound by bindProgram. `bindTexture(unit, target, texture)`: how to bind (three.js's state
  // keeps a cache of what is bound where: impostor_mesh.mjs binds through it).
  bindAtlas(view, bindTexture = null, points = [0, 1]) {
    const gl = this.gl;
    this.fillViewBlock(view);
    gl.bindBufferBase(gl.UNIFORM_BUFFER, points[0], this.viewBlock);
    gl.bindBufferBase(gl.UNIFORM_BUFFER, points[1], this.atlasBlock);
    const bindTex = bindTexture ?? ((unit, target, tex) => {
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(target, tex);
    });
    const bind = (unit, target, tex, sampler = null) => {
      bindTex(unit, target, tex ?? null);
      gl.bindSampler(unit, sampler);
    };
    const A = gl.TEXTURE_2D_ARRAY;
    bind(UNIT.uDepth, A, this.tex.depth);
    bind(UNIT.uNormal, A, this.tex.normal);
    bind(UNIT.uAlbedo, A, this.tex.albedo);
    bind(UNIT.uDepthLinear, A, this.tex.depth, this.linear);
    bind(UNIT.uNormalLinear, A, this.tex.normal, this.linear);
    bind(UNIT.uSmoothMask, gl.TEXTURE_2D, this.tex.mask);
    bind(UNIT.uPyramid, A, this.tex.pyramid);
    bind(UNIT.uUnion, gl.TEXTURE_3D, this.tex.union);
    bind(UNIT.uBounds, gl.TEXTURE_2D, this.tex.bounds);
    // Nothing at the two units the port leaves unused (no environment image, no occlusion pre-pass): a texture
    // another renderer left there could be the framebuffer's own (a feedback loop, an error in WebGL).
    bind(UNIT.uEnvMap, gl.TEXTURE_2D, null);
    bind(UNIT.uOccluder, gl.TEXTURE_2D, null);
  }

  // The atlas's textures, buffers, sampler and programs deleted.
  dispose() {
    const gl = this.gl;
    for (const t of Object.values(this.tex)) if (t) gl.deleteTexture(t);
    for (const b of [this.quad, this.instances, this.viewBlock, this.atlasBlock]) gl.deleteBuffer(b);
    gl.deleteSampler(this.linear);
    gl.deleteVertexArray(this.vao);
    for (const p of [this.program, ...Object.values(this.outputs ?? {})]) if (p) gl.deleteProgram(p);
    this.tex = {};
  }

  // The bilinear sampler off every unit (where other code binds its textures, they filter as their own).
  unbindSamplers() {
    for (let u = 0; u <= UNIT.uOccluder; ++u) this.gl.bindSampler(u, null);
  }

  // One picture as impostor preview draws it (libtrace::Camera `cam`, orbitCamera): the instances into an
  // RGBA8 framebuffer of the camera's size, read back as RGBA8 rows from the top, the background where
  // nothing was hit.
  render(cam, { instances = [{}], background = [0, 0, 0], light, ambient } = {}) {
    const gl = this.gl, w = cam.width, h = cam.height;
    const release = this.bindTarget(w, h, gl.RGBA8);
    const { viewProj, forward } = viewProjection(cam);
    const t0 = performance.now();
    this.draw({ viewProj, forward, eye: cam.eye, near: cam.near, far: cam.far, ortho: !!cam.ortho, light, ambient }, instances);
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);  // waits for the draw
    this.lastMs = performance.now() - t0;  // the draw and the read-back, as the preview's wall time counts
    const err = gl.getError();
    if (err !== gl.NO_ERROR) throw new PortError(`WebGL error 0x${err.toString(16)} drawing the impostor`);
    const out = new Uint8Array(w * h * 4);
    this.lastCoverage = new Uint8Array(w * h);  // rows from the top: 1 where an impostor drew
    const bg = background.map(srgb8);
    const { right, up } = basis(cam), t = Math.tan(cam.fov * Math.PI / 360), aspect = w / h;
    for (let y = 0; y < h; ++y)
      for (let x = 0; x < w; ++x) {
        const s = ((h - 1 - y) * w + x) * 4, d = (y * w + x) * 4, hit = px[s + 3] > 0;
        let miss = bg;
        if (!hit && this.mode === 2) {  // translucent: the environment behind (libtrace::Camera::pixelRay)
          const sx = ((x + 0.5) / w * 2 - 1) * t * aspect, sy = (1 - (y + 0.5) / h * 2) * t;
          miss = proceduralEnvironment(cam.ortho ? forward : norm([0, 1, 2].map((c) => forward[c] + right[c] * sx + up[c] * sy))).map(srgb8);
        }
        for (let c = 0; c < 3; ++c) out[d + c] = hit ? px[s + c] : miss[c];
        out[d + 3] = 255;
        this.lastCoverage[y * w + x] = hit ? 1 : 0;
      }
    release();
    return out;
  }

  // A framebuffer of w x h with a colour renderbuffer of `internal` format and a float depth buffer, bound,
  // cleared (colour 0, depth 1) and its viewport set; the function returned unbinds and deletes it.
  bindTarget(w, h, internal) {
    const gl = this.gl;
    const fb = gl.createFramebuffer(), color = gl.createRenderbuffer(), depth = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, color);
    gl.renderbufferStorage(gl.RENDERBUFFER, internal, w, h);
    gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT32F, w, h);
    gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.RENDERBUFFER, color);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
    gl.viewport(0, 0, w, h);
    gl.clearBufferfv(gl.COLOR, 0, [0, 0, 0, 0]);
    gl.clearBufferfv(gl.DEPTH, 0, [1]);
    return () => {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.deleteFramebuffer(fb);
      gl.deleteRenderbuffer(color);
      gl.deleteRenderbuffer(depth);
    };
  }

  // What impostor verify compares (--draw-command, render.mjs --verify): per pixel, rows from the top, 12
  // floats: covered, the distance from the eye, the world normal (3), linear albedo (4), the sRGB-encoded
  // colour (3; the background or the environment where nothing is covered). Three draws: the picture as
  // render() draws it, then the IMPOSTOR_OUTPUT variants into RGBA32F (EXT_color_buffer_float).
  renderBuffers(cam, { instances = [{}], background = [0, 0, 0], light, ambient } = {}) {
    const gl = this.gl, w = cam.width, h = cam.height, n = w * h;
    if (!gl.getExtension('EXT_color_buffer_float')) throw new PortError('EXT_color_buffer_float is missing: verify\'s buffers are float render targets');
    const rgba = this.render(cam, { instances, background, light, ambient });
    const covered = this.lastCoverage;
    this.outputs ??= { 1: this.compile(this.sources, { IMPOSTOR_OUTPUT: 1 }), 2: this.compile(this.sources, { IMPOSTOR_OUTPUT: 2 }) };
    const { viewProj, forward } = viewProjection(cam);
    const read = (program) => {
      const release = this.bindTarget(w, h, gl.RGBA32F);
      this.draw({ viewProj, forward, eye: cam.eye, near: cam.near, far: cam.far, ortho: !!cam.ortho, light, ambient }, instances, program);
      const px = new Float32Array(n * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.FLOAT, px);
      const err = gl.getError();
      if (err !== gl.NO_ERROR) throw new PortError(`WebGL error 0x${err.toString(16)} drawing verify's buffers`);
      release();
      return px;
    };
    const surface = read(this.outputs[1]), albedo = read(this.outputs[2]);
    const out = new Float32Array(n * 12);
    for (let y = 0; y < h; ++y)
      for (let x = 0; x < w; ++x) {
        const d = y * w + x, s = (h - 1 - y) * w + x, o = d * 12;
        if (covered[d]) {
          out[o] = 1;
          out.set(surface.subarray(s * 4, s * 4 + 4), o + 1);
          out.set(albedo.subarray(s * 4, s * 4 + 4), o + 5);
        }
        for (let c = 0; c < 3; ++c) out[o + 9 + c] = rgba[d * 4 + c] / 255;
      }
    return out;
  }
}
