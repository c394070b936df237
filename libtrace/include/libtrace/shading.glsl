// The shading both renderers share, in one source: included by the impostor shader (GLSL 4.5, at build
// time, see libpreview/embed_shaders.cmake) and by libtrace (C++, through glm, whose functions carry GLSL's
// names; see libtrace/shading.h). Keep to what both languages read the same way: float, int, vec2, vec3;
// literals with an f suffix; functions whose names GLSL and glm share; no in/out parameters, no swizzles
// beyond .x .y .z, no texture reads. tests/test_shading.cpp evaluates both over a grid of directions.

const float kShadingPi = 3.14159265f;

// Lambert with an ambient floor: what a lit surface gets (light: unit, towards the light).
vec3 lambert(vec3 albedo, vec3 n, vec3 light, float ambient) {
    return albedo * (ambient + (1.0f - ambient) * max(0.0f, dot(n, light)));
}

// Schlick's approximation for a dielectric (F0 = 0.04); cos_view: the normal against the direction to
// the eye.
float schlick(float cos_view) {
    return 0.04f + 0.96f * pow(1.0f - max(0.0f, cos_view), 5.0f);
}

// The equirectangular mapping of a direction: u = 0.5 + atan2(d.x, -d.z) / 2 pi (the centre column looks
// towards -z), v = acos(d.y) / pi (row 0 looks straight up).
vec2 equirectUv(vec3 d) {
    vec3 n = normalize(d);
    return vec2(0.5f + atan(n.x, -n.z) / (2.0f * kShadingPi), acos(clamp(n.y, -1.0f, 1.0f)) / kShadingPi);
}

// The built-in environment, a function of direction only: a sky above the horizon, a checker of 8 x 8
// cells per quadrant below. Linear RGB.
vec3 proceduralEnvironment(vec3 d) {
    vec3 n = normalize(d);
    if (n.y >= 0.0f) return mix(vec3(0.80f, 0.85f, 0.90f), vec3(0.20f, 0.40f, 0.80f), sqrt(n.y));
    float az = atan(n.x, n.z);
    float el = asin(clamp(n.y, -1.0f, 1.0f));
    int cell = int(floor(az * 8.0f / kShadingPi)) + int(floor(el * 8.0f / kShadingPi));
    return (cell & 1) == 0 ? vec3(0.60f) : vec3(0.15f);
}
