#version 450 core
// The octahedral baseline's billboard (bench/octahedral.h): the impostor renderer's quad (facing the eye,
// covering the projected bounding sphere; see libpreview/shaders/impostor.vert) and, once per instance,
// the three frames nearest the view direction and their weights, as the octahedral bakers' shaders pick
// them: the view direction's point on the grid, the grid cell's triangle it falls in, barycentric weights.

layout(location = 0) in vec2 aCorner;   // (-1,-1) .. (1,1)
layout(location = 1) in mat4 aModel;    // instance transform (object -> world, eye at the origin), 1-4

uniform mat4 uViewProj;
uniform vec3 uViewDir;                  // world, unit: the camera's forward
uniform bool uOrtho;
uniform vec3 uCenter;                   // bounding sphere, object space
uniform float uRadius;
uniform int uGrid;                      // N
uniform bool uHemi;

out vec3 vWorld;                        // the quad's point, world (eye at the origin)
flat out mat4 vModel;
flat out mat4 vInverse;
flat out ivec3 vFrames;                 // frame index j * N + i
flat out vec3 vWeights;

vec2 encodeDir(vec3 d) {
    if (uHemi) {
        if (d.y < 0.0) {
            d.y = 0.0;
            if (abs(d.x) + abs(d.z) < 1e-9) d = vec3(0.0, 0.0, 1.0);
        }
        vec3 p = d / (abs(d.x) + abs(d.y) + abs(d.z));
        return vec2(p.x + p.z, p.x - p.z);
    }
    vec3 p = d / (abs(d.x) + abs(d.y) + abs(d.z));
    vec2 g = p.xz;
    if (p.y < 0.0) {
        vec2 s = vec2(p.x >= 0.0 ? 1.0 : -1.0, p.z >= 0.0 ? 1.0 : -1.0);
        g = (1.0 - abs(p.zx)) * s;
    }
    return g;
}

void main() {
    vec3 centre = (aModel * vec4(uCenter, 1.0)).xyz;
    float scale = length(aModel[0].xyz);
    float R = uRadius * scale * 1.02;
    vec3 n = uOrtho ? -uViewDir : -centre;  // towards the eye
    float d = length(n);
    n /= d;
    float halfSize = uOrtho ? R : R / sqrt(max(1.0 - (R / d) * (R / d), 1e-4));
    float s = n.z >= 0.0 ? 1.0 : -1.0;       // Duff et al.'s orthonormal basis, as impostor.vert
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 t2 = vec3(b, s + n.y * n.y * a, -n.y);
    vec3 corner = centre + (t1 * aCorner.x + t2 * aCorner.y) * halfSize;

    mat4 inv = inverse(aModel);
    vec3 view = normalize(uOrtho ? -(mat3(inv) * uViewDir) : (inv * vec4(0.0, 0.0, 0.0, 1.0)).xyz - uCenter);
    vec2 gc = (encodeDir(view) * 0.5 + 0.5) * float(uGrid - 1);
    vec2 base = clamp(floor(gc), vec2(0.0), vec2(float(uGrid - 2)));
    vec2 f = clamp(gc - base, 0.0, 1.0);
    ivec2 b0 = ivec2(base);
    ivec2 c0, c1 = b0 + ivec2(1, 0), c2 = b0 + ivec2(0, 1);
    if (f.x + f.y <= 1.0) {
        c0 = b0;
        vWeights = vec3(1.0 - f.x - f.y, f.x, f.y);
    } else {
        c0 = b0 + ivec2(1, 1);
        vWeights = vec3(f.x + f.y - 1.0, 1.0 - f.y, 1.0 - f.x);
    }
    vFrames = ivec3(c0.y * uGrid + c0.x, c1.y * uGrid + c1.x, c2.y * uGrid + c2.x);
    vWorld = corner;
    vModel = aModel;
    vInverse = inv;
    gl_Position = uViewProj * vec4(corner, 1.0);
}
