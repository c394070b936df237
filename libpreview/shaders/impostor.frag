#version 450 core
// True Impostors fragment shader (Risser 2007, section 3, cells E-H), the reference to port. One source for
// the GPU, several to read: the `// @include` lines below are replaced by the files they name when the
// library is built (libpreview/embed_shaders.cmake; an engine can paste them in the same order):
// impostor_uniforms.glsl (the uniform blocks and texture units, mirrored in C++), shading.glsl
// (libtrace/include/libtrace: Lambert, Schlick, the environments, shared with the C++ reference renderer),
// impostor_sampling.glsl (the frame's tile, filtered reads, the inside test, the boundary normal),
// impostor_pyramid.glsl (the hierarchical march's walk), impostor_traversal.glsl (clipping, the segment
// search, bisection, solving a crossing), impostor_axes.glsl (multi-axis atlases), impostor_modes.glsl
// (shadows, the mirror's bounce, refraction).
//
// The renderer #defines ahead of this file: IMPOSTOR_MODE (0 opaque, 1 reflective, 2 translucent),
// IMPOSTOR_SHADOWS, IMPOSTOR_SMOOTH (the smooth filter), IMPOSTOR_AXES (1 to 3), IMPOSTOR_MARCH (1 the
// hierarchical march, the default; 0 the paper's linear one) and IMPOSTOR_INSTRUMENT (1 in the preview: the
// fetch counts' report and the outputs verify compares; a port compiles 0: one colour output and the depth;
// every variant is compiled by glslangValidator in the tests, tests/shaders).
//
// The atlas: depth layers in increasing w, four per RGBA slice of uDepth, unused ones 1.0. A point
// (u, v, w) is inside the solid iff an odd number of layers at (u, v) are below w.
//
// The ray is clipped to the bounding sphere, to the frame's box (with the box proxy) and, hierarchically,
// to the cube. The default march walks the occupancy pyramid top-down, skips empty blocks whole and hands
// each voxel that may hold solid to the exact column test; the linear march cuts the ray into uLinearSteps
// equal segments instead. Either way, where the paper point-samples the inside test (and so misses anything
// thinner than a step: cards, leaves, thin shells), each segment is tested against the texel column under
// its midpoint as a whole: it hits if it starts inside or a layer lies within the w range it spans, or if
// it ends inside. A segment that ends inside is bisected uBinarySteps times on the inside test; the entry
// is then solved exactly on the layer it crosses (as parallax occlusion mapping intersects its height
// samples). An entry through a column's side rather than a layer (a wall parallel to w, which no layer
// stores) takes its normal from the enclosing interval's normals or the inside test's gradient across
// neighbours. Multi-axis atlases (IMPOSTOR_AXES 2 or 3) march and shade as impostor_axes.glsl describes,
// every axis's layers in the same texture arrays.

in vec3 vOrigin;
in vec3 vDir;
flat in mat4 vModel;
flat in int vFrame;
flat in vec3 vBoxLo, vBoxHi;  // the frame's box in texture space (impostor.vert)
flat in vec4 vDopLoA, vDopHiA, vDopLoB, vDopHiB, vDopC;  // its 26-DOP's other slabs (impostor.vert)
#ifdef IMPOSTOR_DITHER
flat in float vFade;  // a port's fade to and from the mesh: this instance's share, 0 to 1 (impostor.vert's aFade)
#endif

// @include impostor_uniforms.glsl

// Specialisations, #defined by the renderer ahead of this file (each variant compiles only its own code).
const bool uShadows = IMPOSTOR_SHADOWS != 0;  // self-shadowing: march from the hit towards the light (paper, section 3)
const int uMode = IMPOSTOR_MODE;              // 0 opaque, 1 reflective (mirror tinted by albedo, one bounce in
                                              // the volume), 2 translucent (refraction through every layer crossed)

layout(location = 0) out vec4 outColor;     // sRGB-encoded shaded colour, alpha 1
// The depth written is the hit's, never nearer than the quad's (impostor.vert puts the quad on the bounding
// sphere's front): a GPU may then test depth before the shader runs (llvmpipe does not: it tests after any
// shader that writes depth). GLSL ES 3.00 has no such qualifier (WebGL2 then tests depth after the shader).
#ifndef GL_ES
layout(depth_greater) out float gl_FragDepth;
#endif
#if IMPOSTOR_INSTRUMENT
// The preview's own outputs, what verify compares with the reference renderer (a port leaves them out).
layout(location = 1) out vec4 outSurface;   // world distance from the eye, world normal
layout(location = 2) out vec4 outAlbedo;    // linear albedo
layout(location = 3) out vec4 outFlags;     // r: 1 where self-shadowed; g: the march's level (lodLevel); b: 1 where the
                                            // fetch budget cut it; a: 2 where the depth is nearer than the quad's
layout(location = 4) out vec4 outPath;      // translucent: world direction leaving the volume, distance inside
#endif

// @include shading.glsl
// @include impostor_sampling.glsl
#if IMPOSTOR_MARCH == 1
// @include impostor_pyramid.glsl
#endif
// @include impostor_traversal.glsl
// @include impostor_axes.glsl
// @include impostor_modes.glsl

vec3 linearToSrgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// The view ray's linear steps: uLinearSteps, or with IMPOSTOR_FAR (the renderer's variant for impostors at
// most RenderOptions::lod_linear_pixels across) farSteps().
int gViewSteps = 16;

#if IMPOSTOR_FAR
// Two steps per pixel of the bounding sphere's diameter on screen, 4 to 64 (texels per pixel from the quad's
// derivatives): rays a few pixels long cross few columns, and a fixed loop costs less than the walk's
// set-up and block reads (one step per pixel steps over parts a texel thick that the pixel's centre ray
// meets: the thin parts at 12 px, 5 pixels off the mesh's silhouette against the walk's 1; two: 1 and 1).
// Uniform control flow (derivatives).
int farSteps() {
    float texelsPerPixel = uTileSize * max(length(dFdx(vOrigin)), length(dFdy(vOrigin)));
    return clamp(int(ceil(4.0 * uSphereRadius * uTileSize / max(texelsPerPixel, 1e-6))), kFarMinSteps, 64);
}
#endif

// The first hit of the view ray and the surface there: p (texture space), the object-space normal
// (zero where none is stored) and the albedo. False when the ray misses.
bool viewHit(vec3 d, out vec3 p, out vec3 nObj, out vec4 albedo) {
    float t0, t1;
    if (!clipToSphere(vOrigin, d, t0, t1) || !clipToFrameBox(vOrigin, d, t0, t1)) return false;
    // The 26-DOP: the walk starts and ends within it; a linear march keeps the box's steps and skips those
    // outside it (gSpan), so the segments it tests are the ones it tested before.
    float s0 = t0, s1 = t1;
    if (uHasDop && !clipToDop(vOrigin, d, s0, s1)) return false;
#if IMPOSTOR_MARCH == 1
    t0 = s0;
    t1 = s1;
#else
    gSpan = vec2(s0, s1);
#endif
#if IMPOSTOR_AXES > 1
    float tin;
    if (!marchAxes(vOrigin, d, t0, t1, gViewSteps, false, uBinarySteps, tin)) return false;
    p = vOrigin + d * tin;
#if IMPOSTOR_FAR
    farSurface(d, nObj, albedo);
#else
    surfaceAxes(p, d, nObj, albedo);
#endif
#else
    // Linear search through the bounding sphere: the first segment that meets the solid. (t is measured
    // from the quad corner, so it is negative in front of the quad.)
    float ta, tb;
    if (!firstSolidSegment(vOrigin, d, t0, t1, gViewSteps, ta, tb)) return false;
    float tin;
    vec3 nPoint;  // where the normal is read
    bool sideWall = false;
    if (inside(vOrigin + d * tb)) {
        // The segment ends inside: bisect and solve the entry (with nearest depths the normal is read at
        // the entry itself).
        tin = solveCrossing(vOrigin, d, false, ta, tb, sideWall, nPoint);
        if (!uSmooth) nPoint = vOrigin + d * tin;
    } else {
        // In and out again within one segment (something thinner than a step): the crossing in the
        // column under the segment's midpoint.
        vec3 pa = vOrigin + d * ta, pb = vOrigin + d * tb;
        float f = firstCrossing(pa, pb);
        tin = f < 0.0 ? 0.5 * (ta + tb) : mix(ta, tb, f);
        nPoint = vOrigin + d * tin;
    }
    p = vOrigin + d * tin;
    int layer;
    nObj = boundaryNormal(nPoint, sideWall, layer);
    albedo = uHasAlbedo ? albedoAt(p.xy, layer) : vec4(1.0);
#endif
    return true;
}

#if IMPOSTOR_INSTRUMENT
// With uCountFetches every fragment adds its texture reads to its pixel (rays that miss included).
layout(binding = 0, r32ui) uniform uimage2D uFetchImage;
layout(binding = 1, r32ui) uniform uimage2D uFragmentImage;  // fragments that ran here: the proxy's overdraw
void countFetches() {
    if (uCountFetches) {
        imageAtomicAdd(uFetchImage, ivec2(gl_FragCoord.xy), uint(gFetches));
        imageAtomicAdd(uFragmentImage, ivec2(gl_FragCoord.xy), 1u);
    }
}
#else
void countFetches() {}
#endif

#ifdef IMPOSTOR_DITHER
// A port's dithered fade between an impostor and the mesh it stands for (engines' LOD cross-fade, defined by a
// port only): a fragment is drawn where its 4 x 4 ordered-dither threshold is below the instance's share, and
// the mesh is drawn where it is not (web/src/impostor_mesh.mjs applies the same thresholds to the mesh's
// material), so at every share each pixel shows one of the two, and neither is blended.
float ditherThreshold(vec2 fragCoord) {
    const int bayer[16] = int[16](0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5);
    ivec2 i = ivec2(fragCoord) & 3;
    return (float(bayer[i.y * 4 + i.x]) + 0.5) / 16.0;
}
#endif
#ifdef IMPOSTOR_SCENE_LIGHTS
// A port's scene lights (defined by a port only; three.js: web/src/impostor_mesh.mjs): the key light's colour and
// the ambient light's, in the engine's units, so that an impostor is lit as the engine lights a diffuse mesh
// beside it: albedo * (uAmbientLight + uKeyLight * max(n . l, 0)) instead of the preview's Lambert.
uniform vec3 uKeyLight;
uniform vec3 uAmbientLight;
#endif
#ifdef IMPOSTOR_DEPTH_ONLY
// A depth-only variant (a port's shadow-map pass, defined by a port only): the colour written is depthColor of
// the hit's window depth, a function the port appends after this file (three.js: its RGBA depth packing).
vec4 depthColor(float depth);
#endif

void main() {
#ifdef IMPOSTOR_DITHER
    if (ditherThreshold(gl_FragCoord.xy) >= vFade) discard;  // the mesh's pixel: before any fetch
#endif
#if IMPOSTOR_MODE != 2
    // Occlusion culling (opaque and reflective): another instance's occluder ball is nearer here than this
    // quad, so is its solid, and nothing of this impostor can show; one fetch instead of the march. Compared
    // as view-axis depths (the pre-pass stores depth / uOccluderFar), not window depths: far away those
    // differ by a few float steps between an instance's quad and its own ball (measured: 3 pixels of a
    // 20 000-fox ring culled by their own balls), linear ones by far more than the tolerance here.
    vec3 quadWorld = (vModel * vec4(uCenter + (transpose(uToUvw) * vOrigin - 0.5) * (2.0 * uHalfSize), 1.0)).xyz;
    float quadDepth = dot(quadWorld - uEye, uViewDir);
    if (uOcclusion && texelFetch(uOccluder, ivec2(gl_FragCoord.xy), 0).r * uOccluderFar <
                          quadDepth * (1.0 - 1e-5) - 1e-6 * uOccluderFar) {
        gFetches = 1;
        countFetches();
        discard;
    }
#endif
    vec3 d = vDir;
    vec3 p, n;
    vec4 albedo;
    gViewSteps = uLinearSteps;
    int level = 0;  // the pyramid level the view ray's walk stops at (level of detail)
#if IMPOSTOR_MARCH == 1
    level = gStopLevel = lodLevel();
    gBudgeted = true;
#elif IMPOSTOR_FAR
    gViewSteps = farSteps();
    level = 99;  // drawn by the far march (PreviewFrame::levels says kLinearLevel)
#endif
    bool hit = viewHit(d, p, n, albedo);
    gSpan = vec2(-1e30, 1e30);  // every later march (shadows, the mirror's bounce, refraction) takes all its steps
    bool cut = false;  // the fetch budget ended the march
#if IMPOSTOR_MARCH == 1
    gStopLevel = 0;  // every later march (shadows, the mirror's bounce, refraction) walks down to voxels
    gBudgeted = gBudgetHit = false;
    cut = gBudgetCut;
#endif
    if (!hit) {
        countFetches();
        discard;
    }

    vec3 objPoint = uCenter + (transpose(uToUvw) * p - 0.5) * (2.0 * uHalfSize);
    vec3 world = (vModel * vec4(objPoint, 1.0)).xyz;
    mat3 normalMatrix = transpose(inverse(mat3(vModel)));
    n = dot(n, n) > 0.25 ? normalize(normalMatrix * n) : vec3(0.0);
    vec3 viewRay = uOrtho ? uViewDir : normalize(world - uEye);
    if (!uHasNormal || dot(n, n) == 0.0) n = -viewRay;  // no stored normal: face the viewer
    if (dot(n, viewRay) > 0.0) n = -n;                   // face the viewer
    // (translucent: nothing lit to shadow)
    bool shadowed = uShadows && uMode != 2 && dot(n, uLight) > 0.0 && inShadow(p, n);
    vec3 lit = shadowed ? albedo.rgb * uAmbient : lambert(albedo.rgb, n, uLight, uAmbient);
#ifdef IMPOSTOR_SCENE_LIGHTS
    lit = albedo.rgb * (uAmbientLight + (shadowed ? vec3(0.0) : uKeyLight * max(dot(n, uLight), 0.0)));
#endif
    if (uMode == 1) {
        vec3 reflected = reflectedColor(p, n, viewRay, normalMatrix);
        lit = uFresnel ? mix(lit, reflected, schlick(dot(n, -viewRay))) : albedo.rgb * reflected;
    }
    vec4 path = vec4(0.0);
    if (uMode == 2) lit = refractedColor(p, d, n, albedo.rgb, path);

    outColor = vec4(linearToSrgb(lit), 1.0);
    float dist = uOrtho ? dot(world - uEye, uViewDir) : length(world - uEye);
#ifdef IMPOSTOR_OUTPUT
    // A port's check against the real mesh (defined by a port only; web/render.mjs --verify, for impostor verify
    // --draw-command): what the preview's instrumented outputs give verify, one buffer a draw, into a float target.
    if (IMPOSTOR_OUTPUT == 1) outColor = vec4(dist, n);  // the distance from the eye, the world normal
    if (IMPOSTOR_OUTPUT == 2) outColor = albedo;         // linear albedo
#endif
#if IMPOSTOR_INSTRUMENT
    outPath = path;
    outSurface = vec4(dist, n);
    outAlbedo = albedo;
#endif
    vec4 clip = uViewProj * vec4(world, 1.0);
    gl_FragDepth = clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
#ifdef IMPOSTOR_DEPTH_ONLY
    outColor = depthColor(gl_FragDepth);
#endif
#if IMPOSTOR_INSTRUMENT
    // a: 2 where the depth written is nearer than the quad's (depth_greater broken; tests count them)
    outFlags = vec4(shadowed ? 1.0 : 0.0, float(level), cut ? 1.0 : 0.0, gl_FragDepth < gl_FragCoord.z ? 2.0 : 1.0);
#endif
    countFetches();
}
