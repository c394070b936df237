// Impostors as three.js objects. `ImpostorMesh` is a THREE.InstancedMesh whose material is the impostor shader
// (the GLSL ES 3.00 variant, through three's RawShaderMaterial): three draws it in its own render pass with
// the scene's other objects, it tests and writes depth (the hit's, so it intersects scene geometry as a mesh
// would), is lit by the scene's lights as three lights a diffuse mesh (sceneLights), and casts shadows into three's shadow maps through a
// depth variant of the same shader (its customDepthMaterial). `ImpostorLOD` is a THREE.Group that draws each
// instance as the real mesh up close and as the impostor far away, with a dithered fade between the two at
// a threshold of projected size, as engines' impostor LODs do.
//
// What three does not do for this shader (r170), done here: it cannot upload RGBA16 unorm or RGB10_A2 array
// textures with mips from our KTX2 files, and its UniformsGroup writes integers as floats, so the atlas is
// uploaded and the two std140 blocks filled by impostor_gl.mjs (the port's own code), bound before each draw
// (onBeforeRender, onBeforeShadow) through three's state cache, at the two highest uniform-buffer binding
// points (three allocates its own from 0). The programs are three's, compiled when the object is made.
import * as THREE from 'three';
import { ImpostorRenderer, PortError, bindProgram } from './impostor_gl.mjs';
import { frameAt } from './atlas.mjs';

const stripVersion = (src) => src.replace(/^#version 300 es\n/, '');

// three's RGBA depth packing (ShaderChunk packing: packDepthToRGBA), what its shadow maps hold for directional
// and spot lights: the depth variant's depthColor (impostor.frag, IMPOSTOR_DEPTH_ONLY).
const DEPTH_COLOR = `
vec4 depthColor(float v) {
    if (v <= 0.0) return vec4(0.0);
    if (v >= 1.0) return vec4(1.0);
    float vuf;
    float af = modf(v * 16777216.0, vuf);
    float bf = modf(vuf * (1.0 / 256.0), vuf);
    float gf = modf(vuf * (1.0 / 256.0), vuf);
    return vec4(vuf * (1.0 / 255.0), gf * (256.0 / 255.0), bf * (256.0 / 255.0), af);
}
`;

// The ordered dither's thresholds, taken from impostor.frag itself so that the mesh's fade uses exactly the
// impostor's pattern (one source).
export function ditherSource(frag) {
  const m = frag.match(/float ditherThreshold\(vec2 fragCoord\) \{[\s\S]*?\n\}\n/);
  if (!m) throw new PortError('impostor.frag has no ditherThreshold (IMPOSTOR_DITHER): shaders older than this module');
  return m[0];
}

// A scene's lights as the shader takes them: the first directional light as the key (the direction towards
// it, world, unit; its colour times its intensity) and the ambient and hemisphere lights summed (a hemisphere
// light as the mean of its two colours), each divided by pi as three's Lambert BRDF divides them, so that an
// impostor is lit as MeshLambertMaterial lights a mesh. No key light: the preview's direction, no colour.
export function sceneLights(scene) {
  let dir = null;
  const key = new THREE.Vector3(), ambient = new THREE.Vector3();
  scene?.traverseVisible((o) => {
    if (!dir && o.isDirectionalLight) {
      const p = o.getWorldPosition(new THREE.Vector3()), t = o.target.getWorldPosition(new THREE.Vector3());
      dir = p.sub(t).normalize().toArray();
      key.set(o.color.r, o.color.g, o.color.b).multiplyScalar(o.intensity / Math.PI);
    } else if (o.isAmbientLight) {
      ambient.add(new THREE.Vector3(o.color.r, o.color.g, o.color.b).multiplyScalar(o.intensity / Math.PI));
    } else if (o.isHemisphereLight) {
      const c = o.color.clone().add(o.groundColor).multiplyScalar(0.5);
      ambient.add(new THREE.Vector3(c.r, c.g, c.b).multiplyScalar(o.intensity / Math.PI));
    }
  });
  return { dir, key, ambient };
}

export class ImpostorMesh extends THREE.InstancedMesh {
  // `atlas`: loadAtlas's result; `sources`: the GLSL ES shaders ({ vert, frag }); `count`: the most
  // instances. Options: mode (opaque, reflective, translucent); lighting: 'scene' (the default: the scene's
  // key, ambient and hemisphere lights in three's units, sceneLights) or 'preview' (impostor preview's
  // Lambert: white, ambient `ambient`, 0.25); light (towards the light, instead of the key light's
  // direction); dither (each instance's share in aFade: ImpostorLOD's fade).
  constructor(renderer, atlas, sources, count, { mode = 'opaque', lighting = 'scene', ambient = 0.25, light = null, dither = false } = {}) {
    if (!['scene', 'preview'].includes(lighting)) throw new PortError(`lighting ${lighting}: 'scene' or 'preview'`);
    const gl = renderer.getContext();
    const port = new ImpostorRenderer(gl, atlas, sources, { mode, program: false, center: atlas.manifest.volume.center });
    renderer.resetState();
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('aCorner', new THREE.Float32BufferAttribute([-1, -1, 1, -1, -1, 1, 1, 1], 2));
    geometry.setIndex([0, 1, 2, 2, 1, 3]);
    geometry.setAttribute('aFrame', new THREE.InstancedBufferAttribute(new Float32Array(count), 1));
    geometry.setAttribute('aFade', new THREE.InstancedBufferAttribute(new Float32Array(count).fill(1), 1));
    super(geometry, undefined, count);
    this.port = port;
    this.sources = sources;
    this.dither = dither;
    this.lighting = lighting;
    this.makeMaterials();
    this.atlas = atlas;
    this.ambient = ambient;
    this.light = light;
    this.frustumCulled = false;  // the quad's corners are not positions: three cannot bound it
    const top = gl.getParameter(gl.MAX_UNIFORM_BUFFER_BINDINGS);
    this.points = [top - 2, top - 1];
    this.bound = new WeakSet();
    this.compileWith(renderer);
  }

  // The shading mode's materials (the atlas's textures stay), compiled and bound now.
  setMode(renderer, mode) {
    this.port.checkMode(mode);
    for (const m of [this.material, this.customDepthMaterial]) m.dispose();
    this.makeMaterials();
    this.compileWith(renderer);
  }

  makeMaterials() {
    const { vert, frag } = this.sources;
    // The shader's instance transform is three's instanceMatrix (object to world; uCenter the atlas's centre).
    const defines = { ...this.port.defines(), aModel: 'instanceMatrix' };
    const own = { ...defines };
    if (this.dither) own.IMPOSTOR_DITHER = '';
    if (this.lighting === 'scene') own.IMPOSTOR_SCENE_LIGHTS = '';
    this.material = new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: stripVersion(vert), fragmentShader: stripVersion(frag), defines: own,
      uniforms: { uKeyLight: { value: new THREE.Vector3() }, uAmbientLight: { value: new THREE.Vector3() } },
      side: THREE.DoubleSide });
    this.customDepthMaterial = new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: stripVersion(vert), fragmentShader: stripVersion(frag) + DEPTH_COLOR,
      defines: { ...defines, IMPOSTOR_MODE: 0, IMPOSTOR_DEPTH_ONLY: '' }, side: THREE.DoubleSide });
    // Point lights' shadow pass (three's distance packing) is not ported: a material that draws nothing, so
    // such a light casts no impostor shadow (warned once) instead of three's own material drawing the quads.
    this.customDistanceMaterial ??= new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: 'void main() { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); }',
      fragmentShader: 'precision mediump float;\nout vec4 c;\nvoid main() { c = vec4(0.0); }' });
  }

  // The atlas's GL textures and buffers with the object's geometry and materials.
  dispose() {
    this.port.dispose();
    for (const m of [this.material, this.customDepthMaterial, this.customDistanceMaterial]) m.dispose();
    super.dispose();
  }

  get frameCount() { return this.atlas.manifest.frames.count ?? 1; }
  // The clip's frame at time t (seconds), as impostor preview --time picks it.
  frameAt(t) { return frameAt(this.atlas.manifest, t); }
  setFrameAt(i, frame) {
    this.geometry.attributes.aFrame.array[i] = Math.min(Math.max(Math.round(frame), 0), this.frameCount - 1);
    this.geometry.attributes.aFrame.needsUpdate = true;
  }
  // The impostor's share of instance i where it fades to and from the mesh (dither: true), 0 to 1.
  setFadeAt(i, share) {
    this.geometry.attributes.aFade.array[i] = share;
    this.geometry.attributes.aFade.needsUpdate = true;
  }

  // Both programs compiled now, so that their blocks and samplers are bound before the first draw (three
  // compiles a program during the draw that first needs it, after onBeforeRender).
  compileWith(renderer) {
    const camera = new THREE.PerspectiveCamera();
    const main = this.material;
    renderer.compile(this, camera);
    this.material = this.customDepthMaterial;
    renderer.compile(this, camera);
    this.material = main;
    for (const m of [main, this.customDepthMaterial]) this.bindPrograms(renderer, m);
    renderer.resetState();
  }

  bindPrograms(renderer, material) {
    const program = renderer.properties.get(material).currentProgram;
    if (!program) throw new PortError('three did not compile the impostor shader');
    const gl = renderer.getContext();
    if (!this.bound.has(program.program)) {
      const log = gl.getProgramInfoLog(program.program);
      if (!gl.getProgramParameter(program.program, gl.LINK_STATUS)) throw new PortError(`the impostor shaders do not link in three: ${log}`);
      bindProgram(gl, program.program, this.points, (p) => renderer.state.useProgram(p));
      this.bound.add(program.program);
    }
  }

  viewOf(camera, light) {
    const eye = camera.getWorldPosition(new THREE.Vector3());
    const viewProj = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
    return { viewProj: viewProj.elements, forward: camera.getWorldDirection(new THREE.Vector3()).toArray(), worldEye: eye.toArray(),
      near: camera.near, far: camera.far, ortho: !!camera.isOrthographicCamera, light: light ?? undefined, ambient: this.ambient };
  }

  prepare(renderer, material, view) {
    this.bindPrograms(renderer, material);
    const gl = renderer.getContext(), state = renderer.state;
    this.port.bindAtlas(view, (unit, target, tex) => state.bindTexture(target, tex, gl.TEXTURE0 + unit), this.points);
  }

  onBeforeRender(renderer, scene, camera, geometry, material) {
    const lights = sceneLights(scene);
    if (this.lighting === 'scene') {
      material.uniforms.uKeyLight.value.copy(lights.key);
      material.uniforms.uAmbientLight.value.copy(lights.ambient);
      material.uniformsNeedUpdate = true;
    }
    this.prepare(renderer, material, this.viewOf(camera, this.light ?? lights.dir));
  }
  onAfterRender() { this.port.unbindSamplers(); }
  onBeforeShadow(renderer, object, camera, shadowCamera, geometry, depthMaterial) {
    if (depthMaterial !== this.customDepthMaterial) {
      if (!this.warnedPointLight) console.warn('impostor: point lights cast no impostor shadows (their distance pass is not ported): use a directional or spot light');
      this.warnedPointLight = true;
      return;
    }
    this.prepare(renderer, depthMaterial, this.viewOf(shadowCamera, null));
  }
  onAfterShadow() { this.port.unbindSamplers(); }
  raycast() {}  // no positions to hit
}

// A copy of a mesh's material that draws only where the impostor does not: the complement of impostor.frag's
// dither at each instance's share (instanceFade: 0 mesh only, 1 impostor only).
function ditheredMaterial(material, dither) {
  const m = material.clone();
  m.onBeforeCompile = (shader) => {
    shader.vertexShader = shader.vertexShader.replace('void main() {',
      'attribute float instanceFade;\nvarying float vImpostorShare;\nvoid main() {\n\tvImpostorShare = instanceFade;');
    shader.fragmentShader = shader.fragmentShader.replace('void main() {',
      `varying float vImpostorShare;\n${dither}void main() {\n\tif (ditherThreshold(gl_FragCoord.xy) < vImpostorShare) discard;`);
  };
  m.customProgramCacheKey = () => 'impostor-lod-dither';
  return m;
}

// Meshes under `root` (a GLTFLoader scene, an OBJLoader group) as parts in root's space, the space the bake
// traced them in: [{ geometry, material }], each geometry a copy with the node transforms applied, and
// `material` an array where the mesh has several (its geometry's groups pick them, as three draws them).
export function meshParts(root) {
  root.updateMatrixWorld(true);
  const inv = root.matrixWorld.clone().invert(), parts = [];
  root.traverse((o) => {
    if (!o.isMesh || o.isInstancedMesh) return;
    parts.push({ geometry: o.geometry.clone().applyMatrix4(new THREE.Matrix4().multiplyMatrices(inv, o.matrixWorld)), material: o.material });
  });
  return parts;
}

export class ImpostorLOD extends THREE.Group {
  // `parts`: the real mesh (meshParts), in the atlas's object space; `count`: the most instances. Options as
  // ImpostorMesh's, and fadePixels [lo, hi]: an instance whose bounding sphere is more than hi pixels across
  // on screen is the mesh, less than lo the impostor, and between the two is dithered (the impostor's share
  // rising from 0 at hi to 1 at lo). Default: the atlas's tile side (where a texel is about a pixel) down to
  // 0.75 of it. Call update(camera) before each render, as three's LOD.update.
  constructor(renderer, atlas, sources, parts, count, { fadePixels = null, ...options } = {}) {
    super();
    this.renderer = renderer;
    this.impostor = new ImpostorMesh(renderer, atlas, sources, count, { ...options, dither: true });
    const dither = ditherSource(sources.frag);
    this.meshes = parts.map(({ geometry, material }) => {
      const g = geometry.clone();
      g.setAttribute('instanceFade', new THREE.InstancedBufferAttribute(new Float32Array(count), 1));
      const dithered = Array.isArray(material) ? material.map((m) => ditheredMaterial(m, dither)) : ditheredMaterial(material, dither);
      const mesh = new THREE.InstancedMesh(g, dithered, count);
      mesh.frustumCulled = false;
      return mesh;
    });
    this.add(this.impostor, ...this.meshes);
    const tile = atlas.manifest.resolution;
    this.fadePixels = fadePixels ?? [0.75 * tile, tile];
    this.center = new THREE.Vector3(...atlas.manifest.volume.center);
    this.radius = atlas.manifest.volume.radius;
    this.matrices = Array.from({ length: count }, () => new THREE.Matrix4());
    this.frames = new Float32Array(count);
    this.shares = new Float32Array(count);  // each instance's share at the last update
    this.capacity = count;
    this.count = count;
  }

  // The instances drawn: the first `count` set by setMatrixAt (at most the count the object was made for).
  set count(n) {
    if (!(Number.isInteger(n) && n >= 0 && n <= (this.capacity ?? n)))
      throw new PortError(`ImpostorLOD.count ${n}: a whole number from 0 to ${this.capacity}, the count it was made for`);
    this._count = n;
  }
  get count() { return this._count; }

  set castShadow(on) { if (this.impostor) for (const o of [this.impostor, ...this.meshes]) o.castShadow = on; }
  get castShadow() { return this.impostor?.castShadow ?? false; }

  setMatrixAt(i, matrix) { this.slot(i); this.matrices[i].copy(matrix); }
  setFrameAt(i, frame) { this.slot(i); this.frames[i] = frame; }
  slot(i) {
    if (!(Number.isInteger(i) && i >= 0 && i < this.capacity)) throw new PortError(`instance ${i}: 0 to ${this.capacity - 1}`);
  }
  frameAt(t) { return this.impostor.frameAt(t); }

  // The bounding sphere's diameter on screen, pixels, for instance transform m.
  screenPixels(camera, m) {
    const height = this.renderer.getDrawingBufferSize(new THREE.Vector2()).y;
    const c = this.center.clone().applyMatrix4(m);
    const r = this.radius * new THREE.Vector3().setFromMatrixColumn(m, 0).length();
    if (camera.isOrthographicCamera) return 2 * r * camera.zoom / (camera.top - camera.bottom) * height;
    const d = c.distanceTo(camera.getWorldPosition(new THREE.Vector3()));
    if (d <= r) return Infinity;
    return height * Math.tan(Math.asin(r / d)) / Math.tan(camera.fov * Math.PI / 360);
  }

  // Splits the instances between the impostor and the mesh for `camera` (each at its share, 0 to 1).
  update(camera) {
    camera.updateMatrixWorld();
    const [lo, hi] = this.fadePixels, imp = this.impostor;
    let k = 0, j = 0;
    for (let i = 0; i < this.count; ++i) {
      const px = this.screenPixels(camera, this.matrices[i]);
      const share = hi > lo ? Math.min(Math.max((hi - px) / (hi - lo), 0), 1) : px > hi ? 0 : 1;
      this.shares[i] = share;
      if (share > 0) {
        imp.setMatrixAt(k, this.matrices[i]);
        imp.geometry.attributes.aFrame.array[k] = Math.min(Math.max(Math.round(this.frames[i]), 0), imp.frameCount - 1);
        imp.geometry.attributes.aFade.array[k] = share;
        ++k;
      }
      if (share < 1) {
        for (const mesh of this.meshes) {
          mesh.setMatrixAt(j, this.matrices[i]);
          mesh.geometry.attributes.instanceFade.array[j] = share;
        }
        ++j;
      }
    }
    imp.count = k;
    imp.instanceMatrix.needsUpdate = imp.geometry.attributes.aFrame.needsUpdate = imp.geometry.attributes.aFade.needsUpdate = true;
    for (const mesh of this.meshes) {
      mesh.count = j;
      mesh.instanceMatrix.needsUpdate = mesh.geometry.attributes.instanceFade.needsUpdate = true;
    }
    return { impostors: k, meshes: j };
  }
}
