#version 450 core
// True Impostors billboard (Risser 2007, section 3, cells A-D), the reference vertex shader to port.
//
// One quad per instance faces the eye and covers the projected bounding sphere, also close up; it lies on
// the sphere's front (the plane touching it on the eye's side: half-size (d - R) tan(asin(R/d)) at eye
// distance d, R when orthographic), so no hit is nearer than the quad. Where the atlas gives each frame's
// box (uHasBounds), the quad is instead the smallest of four rectangles around the box's projection onto
// that plane (aligned with the plane's basis or with one of the box's three edges as seen): fewer
// fragments that miss. Every pixel the atlas can show is still covered (the box
// holds every surface, widened by the shell and one texel at the bake; tests check it against the real
// mesh's silhouette from 200 directions). Its basis is built from the
// view direction with Duff et al.'s branchless orthonormal basis (2017), defined for every direction,
// unlike the paper's normalize(float2(-z, x)), which breaks looking straight up or down.
// Each corner carries the ray into texture space: origin = the corner, direction = corner - eye (or the
// view direction when orthographic), both through the inverse instance transform and the atlas's cube
// map. Both are affine in the corner, so interpolating them across the quad is exact.

layout(location = 0) in vec2 aCorner;         // (-1,-1) .. (1,1)
layout(location = 1) in mat4 aModel;          // instance transform (object -> world), locations 1-4
layout(location = 5) in float aFrame;         // animation frame: which tile of the atlas
// The rectangle (normalised device coordinates: x0, y0, x1, y1) outside which every fragment of this
// instance would be discarded, as a miss or behind the occlusion pre-pass (the CPU's instance culling finds
// it): the quad is clipped to it, so those fragments are never set up. A side beyond +-2 does not cut; an
// empty rectangle (x0 >= x1 or y0 >= y1: a port that binds no such attribute reads (0, 0, 0, 1)) cuts
// nothing. Not in GLSL ES 3.00, which has no clip distances (EXT_clip_cull_distance adds them).
#ifndef GL_ES
layout(location = 7) in vec4 aClip;
#endif
#ifdef IMPOSTOR_DITHER
layout(location = 6) in float aFade;          // a port's fade to and from the mesh (impostor.frag): the share
flat out float vFade;
#endif

// @include impostor_uniforms.glsl

out vec3 vOrigin;                             // texture space
out vec3 vDir;                                // texture space
flat out mat4 vModel;
flat out int vFrame;
flat out vec3 vBoxLo, vBoxHi;                 // texture space: the frame's box (uBounds), else the cube
// Texture space: the frame's 26-DOP less its box (uBounds' texels 3-7 with uHasDop; else slabs that cut
// nothing): the lows and highs of p.x + p.y, p.x - p.y, p.x + p.z, p.x - p.z (A), p.y + p.z, p.y - p.z,
// p.x + p.y + p.z, p.x + p.y - p.z (B), and the lows then highs of p.x - p.y + p.z, -p.x + p.y + p.z (C).
flat out vec4 vDopLoA, vDopHiA, vDopLoB, vDopHiB, vDopC;

vec3 toTexture(vec3 objectPoint) { return uToUvw * ((objectPoint - uCenter) / (2.0 * uHalfSize) + 0.5); }

// The quad's corner where the frame's box (uBounds) gives a rectangle smaller than the sphere's square on the
// plane through centre + along * lift (eye distance d, the square's half-size halfSize, basis t1, t2): the
// smallest of four rectangles around the projections (from the eye, or along the plane's normal when
// orthographic) of the box's corners onto that plane, in the plane's basis or aligned with one of the box's
// three edges as seen. Each corner is the box's first plus some of its three edges, so its coordinates are
// sums of the edges' (a dot product each per direction, not per corner), and its perspective scale
// front / depth is the same in every orientation (once per corner).
vec3 boxQuadCorner(vec3 centre, vec3 along, float lift, float d, float halfSize, vec3 t1, vec3 t2) {
    vec3 lo = texelFetch(uBounds, ivec2(0, int(aFrame + 0.5)), 0).xyz;  // the box, stored less uCenter
    vec3 hi = texelFetch(uBounds, ivec2(1, int(aFrame + 0.5)), 0).xyz;
    vec3 planeCentre = centre + along * lift;
    float front = uOrtho ? 1.0 : d - lift;
    vec3 q0 = (aModel * vec4(uCenter + lo, 1.0)).xyz - (uOrtho ? planeCentre : uEye);
    mat3 edges = mat3(aModel[0].xyz * (hi.x - lo.x), aModel[1].xyz * (hi.y - lo.y), aModel[2].xyz * (hi.z - lo.z));
    // Per corner (bit k: edge k added), its scale onto the plane: front over its depth along the plane's axis.
    float scale[8];
    float s0 = -dot(q0, along);
    vec3 se = -(along * edges);  // each edge's dot with along
    for (int i = 0; i < 8; ++i) {
        scale[i] = 1.0;
        if (uOrtho) continue;
        float s = s0 + dot(vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1), se);
        // A corner too near the eye's plane: no rectangle in any orientation; the sphere's square.
        if (s < 0.01 * front) return planeCentre + (t1 * aCorner.x + t2 * aCorner.y) * halfSize;
        scale[i] = front / s;
    }
    // On the same plane as the sphere's square (moving it back to the box's nearest point was tried: 3
    // pixels of a 20 000-fox ring then differed with occlusion culling on, not understood; see
    // docs/shader.md), the square and the box's rectangle in four orientations: keep the smallest.
    float best = 4.0 * halfSize * halfSize;
    vec3 bestU = t1, bestV = t2;
    vec2 bestLo = vec2(-halfSize), bestHi = vec2(halfSize);
    for (int k = 0; k < 4; ++k) {
        vec3 u = t1;
        if (k > 0) {
            vec3 e = mat3(aModel)[k - 1];
            vec3 a = e - along * dot(e, along);
            if (dot(a, a) < 0.01 * dot(e, e)) continue;  // the edge seen end-on: no orientation
            u = normalize(a);
        }
        vec3 v = cross(along, u);
        vec2 xy0 = vec2(dot(q0, u), dot(q0, v));
        vec3 xe = u * edges, ye = v * edges;  // each edge's coordinates
        vec2 rlo = vec2(1e30), rhi = vec2(-1e30);
        for (int i = 0; i < 8; ++i) {
            vec3 bits = vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
            vec2 xy = (xy0 + vec2(dot(bits, xe), dot(bits, ye))) * scale[i];
            rlo = min(rlo, xy);
            rhi = max(rhi, xy);
        }
        vec2 size = rhi - rlo;
        if (size.x * size.y < best) {
            best = size.x * size.y;
            bestU = u;
            bestV = v;
            bestLo = rlo;
            bestHi = rhi;
        }
    }
    vec2 f = aCorner * 0.5 + 0.5;
    return planeCentre + bestU * mix(bestLo.x, bestHi.x, f.x) + bestV * mix(bestLo.y, bestHi.y, f.y);
}

void main() {
    vec3 centre = (aModel * vec4(uCenter, 1.0)).xyz;
    float scale = length(aModel[0].xyz);      // uniform scale
    float R = uRadius * scale * 1.02;         // a little margin for the quad's pixel coverage
    vec3 n = uOrtho ? -uViewDir : uEye - centre;
    float d = length(n);
    n /= d;
    // The quad's plane touches the bounding sphere on the eye's side, so every hit the fragment shader finds
    // lies behind the quad along its ray and the depth it writes is never nearer than the quad's
    // (`layout(depth_greater)` in impostor.frag: a GPU may reject a hidden impostor's fragments by the
    // quad's depth before they march). Where that plane would be within 4 near-plane distances of the eye
    // (the eye inside or against the sphere), the quad faces the camera at 1.001 near planes instead, wide
    // enough for any field of view: everything visible lies behind it too.
    vec3 along = n;     // the quad's normal
    float lift = R;     // from the centre towards the eye, along `along`
    float halfSize = R;
    if (!uOrtho) {
        float front = d - R;  // the plane's distance from the eye
        if (front >= 4.0 * uNearPlane) {
            float sine = R / d;  // of the sphere's silhouette cone's half-angle
            halfSize = front * sine / sqrt(1.0 - sine * sine);
        } else {
            along = -uViewDir;
            lift = dot(centre - uEye, uViewDir) - 1.001 * uNearPlane;
            halfSize = 100.0 * 1.001 * uNearPlane;  // tan(89.4 deg): beyond any field of view up to 170 deg
        }
    } else if (dot(centre - uEye, uViewDir) - R < 1.001 * uNearPlane) {
        lift = dot(centre - uEye, uViewDir) - 1.001 * uNearPlane;
    }
    // Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin: "Building an Orthonormal Basis, Revisited".
    float s = along.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + along.z);
    float b = along.x * along.y * a;
    vec3 t1 = vec3(1.0 + s * along.x * along.x * a, s * b, -s * along.x);
    vec3 t2 = vec3(b, s + along.y * along.y * a, -along.y);
    vec3 corner = centre + along * lift + (t1 * aCorner.x + t2 * aCorner.y) * halfSize;
    bool tangent = uOrtho || d - R >= 4.0 * uNearPlane;  // the quad on the sphere's front (not the near fallback)
    if (uHasBounds && tangent) corner = boxQuadCorner(centre, along, lift, d, halfSize, t1, t2);

    mat4 inv = inverse(aModel);
    vec3 objCorner = (inv * vec4(corner, 1.0)).xyz;
    vec3 objDir = uOrtho ? mat3(inv) * uViewDir : objCorner - (inv * vec4(uEye, 1.0)).xyz;
    vOrigin = toTexture(objCorner);
    vDir = uToUvw * (objDir / (2.0 * uHalfSize));
    vModel = aModel;
    vFrame = int(aFrame + 0.5);
    // The view ray is clipped to the frame's box (impostor.frag's clipToFrameBox): read here once per corner.
    vBoxLo = vec3(0.0);
    vBoxHi = vec3(1.0);
    if (uHasBounds) {
        vec3 a = uToUvw * (texelFetch(uBounds, ivec2(0, vFrame), 0).xyz / (2.0 * uHalfSize) + 0.5);
        vec3 b = uToUvw * (texelFetch(uBounds, ivec2(1, vFrame), 0).xyz / (2.0 * uHalfSize) + 0.5);
        vBoxLo = min(a, b);
        vBoxHi = max(a, b);
    }
    vDopLoA = vDopLoB = vec4(-1e30);
    vDopHiA = vDopHiB = vec4(1e30);
    vDopC = vec4(-1e30, -1e30, 1e30, 1e30);
    if (uHasBounds && uHasDop) {
        vDopLoA = texelFetch(uBounds, ivec2(3, vFrame), 0);
        vDopHiA = texelFetch(uBounds, ivec2(4, vFrame), 0);
        vDopLoB = texelFetch(uBounds, ivec2(5, vFrame), 0);
        vDopHiB = texelFetch(uBounds, ivec2(6, vFrame), 0);
        vDopC = texelFetch(uBounds, ivec2(7, vFrame), 0);
    }
#ifdef IMPOSTOR_DITHER
    vFade = aFade;
#endif
    gl_Position = uViewProj * vec4(corner, 1.0);
#ifndef GL_ES
    vec4 p = gl_Position;
    bool clip = aClip.x < aClip.z && aClip.y < aClip.w;
    gl_ClipDistance[0] = clip && aClip.x > -2.0 ? p.x - aClip.x * p.w : 1.0;
    gl_ClipDistance[1] = clip && aClip.z < 2.0 ? aClip.z * p.w - p.x : 1.0;
    gl_ClipDistance[2] = clip && aClip.y > -2.0 ? p.y - aClip.y * p.w : 1.0;
    gl_ClipDistance[3] = clip && aClip.w < 2.0 ? aClip.w * p.w - p.y : 1.0;
#endif
}
