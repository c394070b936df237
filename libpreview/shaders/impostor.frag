#version 450 core
// True Impostors fragment shader (Risser 2007, section 3, cells E-H), the reference to port.
//
// The atlas: depth layers in increasing w, four per RGBA slice of uDepth, unused ones 1.0. A point
// (u, v, w) is inside the solid iff an odd number of layers at (u, v) are below w.
//
// The ray is clipped to the bounding sphere and cut into uLinearSteps equal segments. Where the paper
// point-samples the inside test at each step (and so misses anything thinner than a step: cards,
// leaves, thin shells), each segment here is tested against the texel column under its midpoint as a
// whole: it hits if it starts inside or a layer lies within the w range it spans, or if it ends inside
// (two column reads per step where the paper makes one). If the first such segment ends inside, it is bisected uBinarySteps times on the inside test;
// either way the entry is then solved exactly on the layer it crosses (as parallax occlusion mapping
// intersects its height samples). An entry through a column's side rather than a layer (a wall parallel
// to w, which no layer stores) takes its normal from the inside test's gradient across neighbours.

in vec3 vOrigin;
in vec3 vDir;
flat in mat4 vModel;
flat in int vFrame;

uniform sampler2DArray uDepth;     // ceil(L / 4) slices, RGBA = 4 layers
uniform sampler2DArray uNormal;    // L slices, RGB = object-space unit normal
uniform sampler2DArray uAlbedo;    // L slices, RGBA = linear albedo
uniform int uLayers;               // L
uniform bool uHasNormal;
uniform bool uHasAlbedo;
uniform int uLinearSteps;
uniform int uBinarySteps;
uniform float uSphereRadius;       // bounding sphere radius in texture units, centred at 0.5
uniform mat3 uToUvw;               // world axes -> (u, v, w); its transpose maps back
uniform vec3 uCenter;
uniform float uHalfSize;
uniform mat4 uViewProj;
uniform vec3 uEye;
uniform vec3 uViewDir;
uniform bool uOrtho;
uniform vec3 uLight;               // towards the light, world, unit
uniform float uAmbient;
// Specialisations, #defined by the renderer ahead of this file (each variant compiles only its own code).
const bool uShadows = IMPOSTOR_SHADOWS != 0;  // self-shadowing: march from the hit towards the light (paper, section 3)
const int uMode = IMPOSTOR_MODE;              // 0 opaque, 1 reflective (mirror tinted by albedo, one bounce in
                                              // the volume), 2 translucent (refraction through every layer crossed)
uniform bool uFresnel;             // reflective: Schlick blend between the lit surface and the reflection
uniform int uShadowSteps;
uniform float uIor;                // translucent: index of refraction inside the solid
uniform int uMaxBounces;           // translucent: surface events (refractions, total reflections) at most
uniform vec3 uAbsorption;          // translucent: Beer-Lambert coefficient per world unit, per channel
uniform bool uHasEnvMap;           // an equirectangular environment image instead of the procedural one
uniform sampler2D uEnvMap;

layout(location = 0) out vec4 outColor;     // sRGB-encoded shaded colour, alpha 1
layout(location = 1) out vec4 outSurface;   // world distance from the eye, world normal
layout(location = 2) out vec4 outAlbedo;    // linear albedo
layout(location = 3) out vec4 outFlags;     // r: 1 where self-shadowed
layout(location = 4) out vec4 outPath;      // translucent: world direction leaving the volume, distance inside

uniform float uTexel;              // one texel in texture units (1 / resolution)
uniform float uTileSize;           // texels per side of a frame's tile
uniform float uGutter;             // empty texels around each tile
uniform int uGridCols;             // tiles per atlas row
uniform vec2 uAtlasSize;           // atlas width, height in texels

// Animation frames are tiles of one atlas: map the cube's (u, v) into this instance's frame and clamp to
// the tile's texel centres, so neither filtering nor the side-wall taps read a neighbouring frame.
vec2 atlasUv(vec2 uv) {
    vec2 origin = vec2(float(vFrame % uGridCols), float(vFrame / uGridCols)) * (uTileSize + 2.0 * uGutter) + uGutter;
    return (origin + clamp(uv * uTileSize, vec2(0.5), vec2(uTileSize - 0.5))) / uAtlasSize;
}

const bool uSmooth = IMPOSTOR_SMOOTH != 0;  // topology-aware bilinear depths and normals (see depthSlice)

// The 2 x 2 texels around uv for bilinear filtering: the lower-left one and the weights.
void footprint(vec2 uv, out ivec2 i0, out vec2 f) {
    vec2 x = atlasUv(uv) * uAtlasSize - 0.5;
    i0 = ivec2(floor(x));
    f = x - floor(x);
}

uniform usampler2D uSmoothMask;        // bit s: the footprint at this texel agrees on slice s's layers
uniform sampler2DArray uDepthLinear;   // uDepth and uNormal through a bilinear sampler
uniform sampler2DArray uNormalLinear;

// Whether the four texels around uv agree on slice s's topology: the same layers present, each within
// 32 texels of depth across them (precomputed per footprint when the atlas is loaded).
bool smoothAt(vec2 uv, int s) {
    ivec2 i0;
    vec2 f;
    footprint(uv, i0, f);
    uint m = texelFetch(uSmoothMask, clamp(i0, ivec2(0), ivec2(uAtlasSize) - 1), 0).r;
    return s < 16 && (m & (1u << uint(s))) != 0u;
}

// Depths of slice s at uv. Nearest texel, or with uSmooth bilinear where the four texels around uv agree
// on the solid's topology: the staircase of nearest depths becomes the continuous surface it samples,
// while silhouettes and depth discontinuities stay sharp.
vec4 depthSlice(vec2 uv, int s) {
    if (uSmooth && smoothAt(uv, s)) return textureLod(uDepthLinear, vec3(atlasUv(uv), float(s)), 0.0);
    return textureLod(uDepth, vec3(atlasUv(uv), float(s)), 0.0);
}

uniform float uNormalLod;  // the normals' mip level (0: as baked; k: each texel the mean of 2^k x 2^k)

// Layer `layer`'s normal at uv (object space, not normalised), filtered as depthSlice filters depths.
vec3 normalAt(vec2 uv, int layer) {
    if (uSmooth && smoothAt(uv, layer / 4))
        return textureLod(uNormalLinear, vec3(atlasUv(uv), float(layer)), uNormalLod).xyz;
    return textureLod(uNormal, vec3(atlasUv(uv), float(layer)), uNormalLod).xyz;
}

int layersBelow(vec2 uv, float w) {
    int n = 0;
    int slices = (uLayers + 3) / 4;
    for (int s = 0; s < slices; ++s) {
        vec4 d = depthSlice(uv, s);
        n += int(d.x < w) + int(d.y < w) + int(d.z < w) + int(d.w < w);
    }
    return n;
}

bool inside(vec3 p) { return (layersBelow(p.xy, p.z) & 1) == 1; }

float layerDepth(vec2 uv, int layer) {
    vec4 d = depthSlice(uv, layer / 4);
    int c = layer % 4;
    return c == 0 ? d.x : (c == 1 ? d.y : (c == 2 ? d.z : d.w));
}

// Does the segment a-b meet the solid in the column under its midpoint?
bool segmentHits(vec3 a, vec3 b) {
    vec2 uv = 0.5 * (a.xy + b.xy);
    float lo = min(a.z, b.z), hi = max(a.z, b.z);
    int below = 0;
    bool between = false;
    int slices = (uLayers + 3) / 4;
    for (int s = 0; s < slices; ++s) {
        vec4 d = depthSlice(uv, s);
        below += int(d.x < lo) + int(d.y < lo) + int(d.z < lo) + int(d.w < lo);
        between = between || any(bvec4(vec4(greaterThan(d, vec4(lo))) * vec4(lessThan(d, vec4(hi)))));
    }
    return (below & 1) == 1 || between;
}

// Where the ray from a to b (in the column under their midpoint) first crosses a layer, as a fraction of
// the segment in [0, 1]; -1 when it crosses none (it entered through the column's side, or starts inside).
float firstCrossing(vec3 a, vec3 b) {
    vec2 uv = 0.5 * (a.xy + b.xy);
    float best = -1.0;
    for (int l = 0; l < uLayers; ++l) {
        float d = layerDepth(uv, l);
        if (d >= 1.0) break;
        float f = (d - a.z) / (b.z - a.z);
        if (f >= 0.0 && f <= 1.0 && (best < 0.0 || f < best)) best = f;
    }
    return best;
}

// The environment, a function of direction only (so the reference tracer computes exactly the same):
// a sky above the horizon, an 8 x 8-per-quadrant checker below. Linear RGB. Ported verbatim to
// libtrace/src/reference_render.cpp.
vec3 environment(vec3 d) {
    d = normalize(d);
    if (d.y >= 0.0) return mix(vec3(0.80, 0.85, 0.90), vec3(0.20, 0.40, 0.80), sqrt(d.y));
    float az = atan(d.x, d.z), el = asin(clamp(d.y, -1.0, 1.0));
    int cell = int(floor(az * 8.0 / 3.14159265)) + int(floor(el * 8.0 / 3.14159265));
    return (cell & 1) == 0 ? vec3(0.60) : vec3(0.15);
}

// The first point where the ray q + t l (texture space, l unit) meets the solid before leaving the bounding
// sphere; false when it does not.
bool marchTo(vec3 q, vec3 l, int steps, out vec3 hit) {
    vec3 qc = q - 0.5;
    float bq = dot(qc, l), cq = dot(qc, qc) - uSphereRadius * uSphereRadius;
    float exitT = -bq + sqrt(max(bq * bq - cq, 0.0));
    if (exitT <= 0.0) return false;
    float stepS = exitT / float(steps);
    for (int i = 0; i < steps; ++i) {
        vec3 a0 = q + l * (stepS * float(i)), a1 = q + l * (stepS * float(i + 1));
        if (inside(a1) || segmentHits(a0, a1)) {
            float ta = stepS * float(i), tb = stepS * float(i + 1);
            if (inside(a1)) {
                for (int k = 0; k < 8; ++k) {
                    float tm = 0.5 * (ta + tb);
                    if (inside(q + l * tm)) tb = tm;
                    else ta = tm;
                }
            }
            hit = q + l * tb;
            return true;
        }
    }
    return false;
}

// The environment used for everything that leaves the volume: the image when one is bound (equirectangular,
// row 0 straight up; the mapping libtrace::EnvironmentMap::sample uses), else the procedural one.
vec3 envColor(vec3 d) {
    if (!uHasEnvMap) return environment(d);
    d = normalize(d);
    vec2 uv = vec2(0.5 + atan(d.x, -d.z) / 6.28318531, acos(clamp(d.y, -1.0, 1.0)) / 3.14159265);
    return textureLod(uEnvMap, uv, 0.0).rgb;
}

// The object-space normal of the boundary at p (zero where the atlas stores none) and the layer it lies
// on: of the layers just below and just above w, the nearer one. `sideWall`: p was reached through the
// side of a column, not through a layer.
vec3 boundaryNormal(vec3 p, bool sideWall, out int layer) {
    int below = layersBelow(p.xy, p.z);
    layer = below - 1;
    if (below < uLayers && (below == 0 || abs(layerDepth(p.xy, below) - p.z) < abs(layerDepth(p.xy, below - 1) - p.z)))
        layer = below;
    layer = clamp(layer, 0, uLayers - 1);
    vec3 n = vec3(0.0);
    if (uHasNormal) n = normalAt(p.xy, layer);
    if (sideWall && uHasNormal && (below & 1) == 1 && below < uLayers) {
        // Entered through the side of a column, inside the interval between layers below-1 and below. The
        // wall there runs from that interval's entry surface to its exit surface: interpolate their normals
        // by where p lies between them (a curved wall turns from one to the other). When both face along
        // w (a slab's top and bottom beside its flat side: no lateral part to interpolate), the normal
        // points from inside to outside across the texels around p instead (the inside test's gradient
        // on a ring of neighbours).
        vec3 e = normalAt(p.xy, below - 1);
        vec3 x = normalAt(p.xy, below);
        float d0 = layerDepth(p.xy, below - 1), d1 = layerDepth(p.xy, below);
        vec3 blend = mix(e, x, clamp((p.z - d0) / max(d1 - d0, 1e-6), 0.0, 1.0));
        bool slab = abs((uToUvw * e).z) > 0.9 && abs((uToUvw * x).z) > 0.9;
        if (!slab && dot(blend, blend) > 0.25) {
            n = blend;
        } else {
            // Sixteen taps on a ring of two texels: the solid side's directions summed, pointing away.
            vec2 g = vec2(0.0);
            for (int k = 0; k < 16; ++k) {
                vec2 dir = vec2(cos(0.3926991 * float(k)), sin(0.3926991 * float(k)));
                if (inside(p + vec3(dir * (2.0 * uTexel), 0.0))) g -= dir;
            }
            if (dot(g, g) > 0.0) n = transpose(uToUvw) * normalize(vec3(g, 0.0));
        }
    }
    return n;
}

// Does a layer lie strictly within the w range of the segment a-b, in the column under its midpoint?
bool layerWithin(vec3 a, vec3 b) {
    vec2 uv = 0.5 * (a.xy + b.xy);
    float lo = min(a.z, b.z), hi = max(a.z, b.z);
    int slices = (uLayers + 3) / 4;
    for (int s = 0; s < slices; ++s) {
        vec4 d = depthSlice(uv, s);
        if (any(bvec4(vec4(greaterThan(d, vec4(lo))) * vec4(lessThan(d, vec4(hi)))))) return true;
    }
    return false;
}

// With uSmooth the layers are continuous surfaces: intersect the ray from a to b with each layer's line
// between its depths under a and under b (the parallax-occlusion-mapping step); the smallest root in
// [0, 1] as a fraction of a-b, or -1 when none. (With nearest depths the two columns' layers are steps,
// and a line between them would put a sloped surface where a riser is.)
float pomCrossing(vec3 a, vec3 b) {
    float best = -1.0;
    for (int l = 0; l < uLayers; ++l) {
        float da = layerDepth(a.xy, l), db = layerDepth(b.xy, l);
        if (da >= 1.0 || db >= 1.0) break;
        float denom = (b.z - a.z) - (db - da);
        if (abs(denom) < 1e-9) continue;
        float f = (da - a.z) / denom;
        if (f >= 0.0 && f <= 1.0 && (best < 0.0 || f < best)) best = f;
    }
    return best;
}

// The next boundary along q + t l (texture space, l unit) before the ray leaves the bounding sphere,
// where the inside state `ins` at q changes: t, or -1 when there is none. `sideWall` as for
// boundaryNormal; `nPoint`: where to read the boundary's normal, in the column the crossing was solved in
// (on the solid's side: near a texel edge the ray's own point may lie in the neighbouring column).
float nextBoundary(vec3 q, vec3 l, bool ins, out bool sideWall, out vec3 nPoint) {
    sideWall = false;
    nPoint = q;
    vec3 qc = q - 0.5;
    float bq = dot(qc, l), cq = dot(qc, qc) - uSphereRadius * uSphereRadius;
    // A little past the sphere: where the solid touches it, nearest-texel depths may put the last
    // sample still inside.
    float exitT = -bq + sqrt(max(bq * bq - cq, 0.0)) + 4.0 * uTexel;
    if (exitT <= 0.0) return -1.0;
    float stepS = exitT / float(uLinearSteps);
    for (int i = 0; i < uLinearSteps; ++i) {
        float ta = stepS * float(i), tb = stepS * float(i + 1);
        vec3 a0 = q + l * ta, a1 = q + l * tb;
        bool flips = inside(a1) != ins;
        if (!flips && !layerWithin(a0, a1)) continue;
        if (flips) {
            // Bracket the change by bisection, then solve it on the layer the ray crosses in the column of
            // the bracket's solid end (parallax occlusion mapping's intersection with the layer between
            // two samples; the bracket is down to 1/2^uBinarySteps of a step). No layer crossed there:
            // the ray passed through the column's side (a wall parallel to w).
            for (int k = 0; k < uBinarySteps; ++k) {
                float tm = 0.5 * (ta + tb);
                if (inside(q + l * tm) != ins) tb = tm;
                else ta = tm;
            }
            vec3 pa = q + l * ta, pb = q + l * tb;
            vec3 solid = ins ? pa : pb;
            float f = uSmooth && smoothAt(pa.xy, 0) && smoothAt(pb.xy, 0) ? pomCrossing(pa, pb) : -1.0;
            if (f >= 0.0) {
                nPoint = mix(pa, pb, f);
                return mix(ta, tb, f);
            }
            f = ins ? firstCrossing(pa, vec3(pa.xy, pb.z)) : firstCrossing(vec3(pb.xy, pa.z), pb);
            sideWall = f < 0.0;
            nPoint = sideWall ? solid : vec3(solid.xy, mix(pa.z, pb.z, f));
            return sideWall ? tb : mix(ta, tb, f);
        }
        // In and out within one segment: the first crossing in the column under its midpoint.
        float f = firstCrossing(a0, a1);
        float tc = f < 0.0 ? 0.5 * (ta + tb) : mix(ta, tb, f);
        nPoint = vec3(0.5 * (a0.xy + a1.xy), q.z + l.z * tc);
        return tc;
    }
    return -1.0;
}

vec3 linearToSrgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec3 d = vDir;
    // Clip to the bounding sphere: |o + t d - 0.5|^2 = r^2.
    vec3 oc = vOrigin - 0.5;
    float a = dot(d, d), b = dot(oc, d), c = dot(oc, oc) - uSphereRadius * uSphereRadius;
    float disc = b * b - a * c;
    if (disc <= 0.0) discard;
    float sq = sqrt(disc);
    float t0 = (-b - sq) / a, t1 = (-b + sq) / a;
    if (!uOrtho) t0 = max(t0, -1.0);  // do not start behind the eye: the corner is at t = 0, the eye at -1
    if (t1 <= t0) discard;

    // Linear search: the first segment that meets the solid. (t is measured from the quad corner, so it
    // is negative in front of the quad.)
    float stepLen = (t1 - t0) / float(uLinearSteps);
    float ta = t0, tb = t0;
    bool found = false;
    for (int i = 1; i <= uLinearSteps && !found; ++i) {
        ta = t0 + stepLen * float(i - 1);
        tb = t0 + stepLen * float(i);
        // Ending inside catches entries through a column's side that the midpoint column cannot see.
        found = inside(vOrigin + d * tb) || segmentHits(vOrigin + d * ta, vOrigin + d * tb);
    }
    if (!found) discard;
    vec3 pa = vOrigin + d * ta, pb = vOrigin + d * tb;
    float tin;
    vec3 nPoint;  // where the normal is read
    bool sideWall = false;
    if (inside(pb)) {
        // The segment ends inside: bisect on the inside test (monotone across the entry).
        for (int i = 0; i < uBinarySteps; ++i) {
            float tm = 0.5 * (ta + tb);
            if (inside(vOrigin + d * tm)) tb = tm;
            else ta = tm;
        }
        pa = vOrigin + d * ta;
        pb = vOrigin + d * tb;
        // Solve the entry on the layer crossed in the last interval, in the column the ray ends in; no
        // layer crossed means it came in through the column's side. (Smooth layers: the POM line first,
        // and the normal is read where the crossing was solved.)
        float f = uSmooth && smoothAt(pa.xy, 0) && smoothAt(pb.xy, 0) ? pomCrossing(pa, pb) : -1.0;
        if (f >= 0.0) {
            tin = mix(ta, tb, f);
            nPoint = mix(pa, pb, f);
        } else {
            f = firstCrossing(vec3(pb.xy, pa.z), pb);
            sideWall = f < 0.0;
            tin = sideWall ? tb : mix(ta, tb, f);
            nPoint = uSmooth ? (sideWall ? pb : vec3(pb.xy, mix(pa.z, pb.z, f))) : vOrigin + d * tin;
        }
    } else {
        // In and out again within one segment (something thinner than a step): the crossing in the
        // column under the segment's midpoint.
        float f = firstCrossing(pa, pb);
        tin = f < 0.0 ? 0.5 * (ta + tb) : mix(ta, tb, f);
        nPoint = vOrigin + d * tin;
    }
    vec3 p = vOrigin + d * tin;

    vec3 objPoint = uCenter + (transpose(uToUvw) * p - 0.5) * (2.0 * uHalfSize);
    vec3 world = (vModel * vec4(objPoint, 1.0)).xyz;
    mat3 normalMatrix = transpose(inverse(mat3(vModel)));
    int layer;
    vec3 n = boundaryNormal(nPoint, sideWall, layer);
    n = dot(n, n) > 0.25 ? normalize(normalMatrix * n) : vec3(0.0);
    vec3 viewRay = uOrtho ? uViewDir : normalize(world - uEye);
    if (!uHasNormal || dot(n, n) == 0.0) n = -viewRay;  // no stored normal: face the viewer
    if (dot(n, viewRay) > 0.0) n = -n;                   // face the viewer
    vec4 albedo = uHasAlbedo ? textureLod(uAlbedo, vec3(atlasUv(p.xy), float(layer)), 0.0) : vec4(1.0);
    float diffuse = max(0.0, dot(n, uLight));
    bool shadowed = false;
    if (uShadows && uMode != 2 && diffuse > 0.0) {  // (translucent: nothing lit to shadow)
        // Self-shadowing: march from just off the surface towards the light through the volume; the hit is
        // in shadow where that ray meets the solid again before leaving the bounding sphere.
        vec3 l = uToUvw * normalize(mat3(inverse(vModel)) * uLight);  // texture space, unit
        vec3 nt = uToUvw * normalize(mat3(inverse(vModel)) * n);
        vec3 q = p + nt * (2.0 * uTexel) + l * (1.0 * uTexel);
        vec3 qc = q - 0.5;
        float bq = dot(qc, l), cq = dot(qc, qc) - uSphereRadius * uSphereRadius;
        float exitT = -bq + sqrt(max(bq * bq - cq, 0.0));
        float stepS = exitT / float(uShadowSteps);
        for (int i = 0; i < uShadowSteps && exitT > 0.0; ++i) {
            vec3 a0 = q + l * (stepS * float(i)), a1 = q + l * (stepS * float(i + 1));
            if (inside(a1) || segmentHits(a0, a1)) {
                shadowed = true;
                break;
            }
        }
    }
    if (shadowed) diffuse = 0.0;
    outFlags = vec4(shadowed ? 1.0 : 0.0, 0.0, 0.0, 1.0);
    vec3 lit = albedo.rgb * (uAmbient + (1.0 - uAmbient) * diffuse);
    if (uMode == 1) {
        // Reflective: reflect at the hit and march again inside the volume (local interreflection, the
        // paper's Figure 8); what leaves samples the environment. One bounce, shaded without shadows.
        vec3 rw = reflect(viewRay, n);
        vec3 rt = normalize(uToUvw * (mat3(inverse(vModel)) * rw));
        vec3 nt = normalize(uToUvw * (mat3(inverse(vModel)) * n));
        vec3 h2;
        vec3 reflected = envColor(rw);
        if (marchTo(p + nt * (2.0 * uTexel) + rt * (3.0 * uTexel), rt, 32, h2)) {
            int b2 = layersBelow(h2.xy, h2.z);
            int l2 = clamp(b2 > 0 && (b2 >= uLayers || abs(layerDepth(h2.xy, b2 - 1) - h2.z) < abs(layerDepth(h2.xy, b2) - h2.z)) ? b2 - 1 : b2, 0, uLayers - 1);
            vec3 n2 = uHasNormal ? normalAt(h2.xy, l2) : -rw;
            n2 = dot(n2, n2) > 0.25 ? normalize(normalMatrix * n2) : -rw;
            if (dot(n2, rw) > 0.0) n2 = -n2;
            vec3 a2 = uHasAlbedo ? textureLod(uAlbedo, vec3(atlasUv(h2.xy), float(l2)), 0.0).rgb : vec3(1.0);
            reflected = a2 * (uAmbient + (1.0 - uAmbient) * max(0.0, dot(n2, uLight)));
        }
        if (uFresnel) {
            float f = 0.04 + 0.96 * pow(1.0 - max(0.0, dot(n, -viewRay)), 5.0);
            lit = mix(lit, reflected, f);
        } else {
            lit = albedo.rgb * reflected;
        }
    }

    outPath = vec4(0.0);
    if (uMode == 2) {
        // Translucent: refract at the entry, then march to each boundary the ray meets in turn (the state
        // change between two linear samples, bisected, solved on the layers), refract there by Snell's law
        // or reflect totally where it has no solution, until the ray leaves the bounding sphere or has
        // had uMaxBounces events. Light is tinted once by the entry's albedo and attenuated over the
        // distance travelled inside (Beer-Lambert); what leaves samples the environment.
        vec3 l = normalize(d);
        vec3 nt = normalize(uToUvw * normalize(mat3(inverse(vModel)) * n));
        vec3 pos = p;
        bool ins = false;
        float insideLen = 0.0;  // texture units
        int events = 0;
        for (int iter = 0; iter < 64; ++iter) {
            if (dot(nt, l) > 0.0) nt = -nt;
            vec3 r = refract(l, nt, ins ? uIor : 1.0 / uIor);
            if (dot(r, r) == 0.0) r = reflect(l, nt);
            else ins = !ins;
            l = normalize(r);
            if (++events >= uMaxBounces) break;
            // Step off the boundary until the atlas agrees with the side the ray is now on (near a texel
            // edge the nearest column may still say otherwise); where it never does within 8 texels (a
            // part thinner than that) the atlas's own state holds from there.
            vec3 q = pos + l * uTexel;
            for (int k = 0; k < 8 && inside(q) != ins; ++k) q += l * uTexel;
            ins = inside(q);
            bool side;
            vec3 np;
            float t = nextBoundary(q, l, ins, side, np);
            if (t < 0.0) {
                // No boundary found before the bounding sphere: the ray leaves there (still inside
                // means the march missed the exit; its distance counts up to the sphere).
                if (ins) {
                    vec3 qc = q - 0.5;
                    float bq = dot(qc, l), cq = dot(qc, qc) - uSphereRadius * uSphereRadius;
                    insideLen += 2.0 * uTexel + max(0.0, -bq + sqrt(max(bq * bq - cq, 0.0)));
                }
                break;
            }
            vec3 next = q + l * t;
            if (ins) insideLen += length(next - pos);
            int lay;
            vec3 no = boundaryNormal(np, side, lay);
            nt = dot(no, no) > 0.25 ? normalize(uToUvw * no) : -l;
            pos = next;
        }
        vec3 exitW = normalize(mat3(vModel) * (transpose(uToUvw) * l));
        float insideW = insideLen * 2.0 * uHalfSize * length(vModel[0].xyz);
        lit = albedo.rgb * exp(-uAbsorption * insideW) * envColor(exitW);
        outPath = vec4(exitW, insideW);
    }

    outColor = vec4(linearToSrgb(lit), 1.0);
    float dist = uOrtho ? dot(world - uEye, uViewDir) : length(world - uEye);
    outSurface = vec4(dist, n);
    outAlbedo = albedo;
    vec4 clip = uViewProj * vec4(world, 1.0);
    gl_FragDepth = clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
}
