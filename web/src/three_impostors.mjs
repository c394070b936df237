// Impostors in a three.js scene: after `renderer.render(scene, camera)`, `impostors.render(camera)` draws
// every instance as one camera-facing quad into the same framebuffer, testing and writing its depth, so the
// impostors intersect the scene's geometry (and hide behind it) as meshes would. Lit by the scene's first
// directional light (its direction; the ambient term as the preview's, 0.25). Uses three's WebGL2 context
// and hands its state back (renderer.resetState()).
import * as THREE from 'three';
import { ImpostorRenderer } from './impostor_gl.mjs';

export class ThreeImpostors {
  // `atlas`: loadAtlas's result; `sources`: the GLSL ES shaders ({ vert, frag }).
  constructor(renderer, atlas, sources) {
    this.renderer = renderer;
    this.port = new ImpostorRenderer(renderer.getContext(), atlas, sources);
    renderer.resetState();
    this.atlas = atlas;
    this.instances = [];
  }

  get frameCount() { return this.atlas.manifest.frames.count ?? 1; }
  // The clip's frame at time t (seconds, wrapping around the period), as impostor preview --time.
  frameAt(t) {
    const list = this.atlas.manifest.frames.list ?? [];
    const times = list.map((f) => f.time ?? 0);
    if (times.length < 2) return 0;
    const period = this.atlas.manifest.frames.clip?.period ?? (times[times.length - 1] - times[0] + (times[1] - times[0]));
    const u = times[0] + ((((t - times[0]) % period) + period) % period);
    let k = 0;
    while (k + 1 < times.length && times[k + 1] <= u) ++k;
    return k;
  }

  // [{ matrix: THREE.Matrix4 (object to world), frame }]
  setInstances(list) { this.instances = list.map((i) => ({ model: i.matrix.elements.slice(), frame: i.frame ?? 0 })); }

  render(camera, scene = null) {
    camera.updateMatrixWorld();
    const eye = camera.getWorldPosition(new THREE.Vector3());
    // Camera-relative (the eye at the origin), as the shader expects: projection x view x translate(eye).
    const vp = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse)
      .multiply(new THREE.Matrix4().makeTranslation(eye.x, eye.y, eye.z));
    let light;
    scene?.traverse((o) => {
      if (!light && o.isDirectionalLight) light = o.position.clone().sub(o.target.position).normalize().toArray();
    });
    const gl = this.renderer.getContext();
    const size = this.renderer.getDrawingBufferSize(new THREE.Vector2());
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, size.x, size.y);
    this.port.draw({ viewProj: vp.elements, forward: camera.getWorldDirection(new THREE.Vector3()).toArray(), eye: eye.toArray(),
      near: camera.near, far: camera.far, ortho: !!camera.isOrthographicCamera, light }, this.instances);
    this.renderer.resetState();
  }
}
