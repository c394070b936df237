#version 450 core
// The octahedral baseline's fragments (bench/octahedral.h): per frame of the three, the ray meets the
// frame's plane (through the centre, facing its camera), reads the height stored there and moves along
// the ray to that height once (the depth-parallax offset), then reads albedo, normal and height at the
// moved point. The three are blended by their weights (and coverage); coverage under 0.5 is discarded.
// Outputs as the impostor shader: sRGB shaded colour, distance and world normal, linear albedo, and
// gl_FragDepth from the blended hit.

in vec3 vWorld;
flat in mat4 vModel;
flat in mat4 vInverse;
flat in ivec3 vFrames;
flat in vec3 vWeights;

uniform sampler2D uAlbedo;       // sRGB8_ALPHA8: albedo, alpha = coverage
uniform sampler2D uNormalDepth;  // RGBA8: object normal * 0.5 + 0.5, height / R * 0.5 + 0.5
uniform sampler2D uBasis;        // RGBA32F, 3 x N^2: right, up, direction to the camera per frame
uniform int uGrid;
uniform int uFramePx;
uniform vec3 uCenter;
uniform float uRadius;
uniform mat4 uViewProj;
uniform vec3 uViewDir;
uniform bool uOrtho;
uniform vec3 uLight;
uniform float uAmbient;

layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outSurface;
layout(location = 2) out vec4 outAlbedo;

// @include shading.glsl

vec3 linearToSrgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// Frame `k`'s texture coordinate of object point p (u right, v down from the frame's top row), or false
// outside the frame.
bool frameUv(int k, vec3 p, out vec2 st) {
    vec3 r = texelFetch(uBasis, ivec2(0, k), 0).xyz, u = texelFetch(uBasis, ivec2(1, k), 0).xyz;
    vec2 uv = vec2(0.5 + dot(p - uCenter, r) / (2.0 * uRadius), 0.5 - dot(p - uCenter, u) / (2.0 * uRadius));
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return false;
    float half_texel = 0.5 / float(uFramePx);  // no bleeding into the next frame
    uv = clamp(uv, vec2(half_texel), vec2(1.0 - half_texel));
    st = (vec2(k % uGrid, k / uGrid) + uv) / float(uGrid);
    return true;
}

void main() {
    vec3 o = (vInverse * vec4(uOrtho ? vWorld : vec3(0.0), 1.0)).xyz;
    vec3 dir = normalize(mat3(vInverse) * (uOrtho ? uViewDir : vWorld));
    float wsum = 0.0, cover = 0.0, tsum = 0.0;
    vec3 albedo = vec3(0.0), normal = vec3(0.0);
    for (int i = 0; i < 3; ++i) {
        int k = vFrames[i];
        float w = vWeights[i];
        if (w <= 0.0) continue;
        vec3 d = texelFetch(uBasis, ivec2(2, k), 0).xyz;
        float dd = dot(dir, d);
        if (abs(dd) < 1e-3) continue;
        wsum += w;  // a frame the ray misses counts as uncovered
        float t0 = dot(uCenter - o, d) / dd;  // the ray on the frame's plane
        vec2 st;
        if (!frameUv(k, o + dir * t0, st)) continue;
        float h = (texture(uNormalDepth, st).a * 2.0 - 1.0) * uRadius;
        float t1 = t0 + clamp(h / dd, -2.0 * uRadius, 2.0 * uRadius);  // once, to the height read there
        if (!frameUv(k, o + dir * t1, st)) continue;
        vec4 a = texture(uAlbedo, st);
        vec4 nd = texture(uNormalDepth, st);
        float t = t0 + clamp((nd.a * 2.0 - 1.0) * uRadius / dd, -2.0 * uRadius, 2.0 * uRadius);
        float wa = w * a.a;
        cover += wa;
        albedo += wa * a.rgb;
        normal += wa * (nd.xyz * 2.0 - 1.0);
        tsum += wa * t;
    }
    if (cover < 0.5 * max(wsum, 1e-6) || cover <= 0.0) discard;
    albedo /= cover;
    float t = tsum / cover;
    vec3 hit = (vModel * vec4(o + dir * t, 1.0)).xyz;  // world, eye at the origin
    vec3 n = normalize(mat3(vModel) * (length(normal) > 1e-6 ? normal : -dir));
    vec3 viewRay = uOrtho ? uViewDir : normalize(hit);
    if (dot(n, viewRay) > 0.0) n = -n;
    vec4 clip = uViewProj * vec4(hit, 1.0);
    gl_FragDepth = clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
    outColor = vec4(linearToSrgb(lambert(albedo, n, uLight, uAmbient)), 1.0);
    outSurface = vec4(uOrtho ? dot(hit, uViewDir) : length(hit), n);
    outAlbedo = vec4(albedo, 1.0);
}
