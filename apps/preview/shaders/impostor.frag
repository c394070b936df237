#version 450 core
// True Impostors fragment shader (Risser 2007, section 3, cells E-H), the reference to port.
//
// The atlas: depth layers in increasing w, four per RGBA slice of uDepth, unused ones 1.0. A point
// (u, v, w) is inside the solid iff an odd number of layers at (u, v) are below w. The ray is clipped to
// the bounding sphere (inside the unit cube), marched in uLinearSteps equal steps to the first inside
// sample, then refined by uBinarySteps bisections. The layer nearest the hit gives normal and albedo.

in vec3 vOrigin;
in vec3 vDir;
flat in mat4 vModel;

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

layout(location = 0) out vec4 outColor;     // sRGB-encoded shaded colour, alpha 1
layout(location = 1) out vec4 outSurface;   // world distance from the eye, world normal
layout(location = 2) out vec4 outAlbedo;    // linear albedo

int layersBelow(vec2 uv, float w) {
    int n = 0;
    int slices = (uLayers + 3) / 4;
    for (int s = 0; s < slices; ++s) {
        vec4 d = textureLod(uDepth, vec3(uv, float(s)), 0.0);
        n += int(d.x < w) + int(d.y < w) + int(d.z < w) + int(d.w < w);
    }
    return n;
}

bool inside(vec3 p) { return (layersBelow(p.xy, p.z) & 1) == 1; }

float layerDepth(vec2 uv, int layer) {
    vec4 d = textureLod(uDepth, vec3(uv, float(layer / 4)), 0.0);
    int c = layer % 4;
    return c == 0 ? d.x : (c == 1 ? d.y : (c == 2 ? d.z : d.w));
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

    // Linear search for the first sample inside the solid.
    float stepLen = (t1 - t0) / float(uLinearSteps);
    // (t is measured from the quad corner, so it is negative in front of the quad.)
    float tin = t0;
    bool found = false;
    for (int i = 1; i <= uLinearSteps && !found; ++i) {
        tin = t0 + stepLen * float(i);
        found = inside(vOrigin + d * tin);
    }
    if (!found) discard;
    // Bisection between the last outside sample and the first inside one.
    float tout = tin - stepLen;
    for (int i = 0; i < uBinarySteps; ++i) {
        float tm = 0.5 * (tin + tout);
        if (inside(vOrigin + d * tm)) tin = tm;
        else tout = tm;
    }
    vec3 p = vOrigin + d * tin;

    // The boundary crossed: of the layers just below and just above w, the nearer one.
    int below = layersBelow(p.xy, p.z);
    int layer = below - 1;
    if (below < uLayers && (below == 0 || abs(layerDepth(p.xy, below) - p.z) < abs(layerDepth(p.xy, below - 1) - p.z)))
        layer = below;

    vec3 objPoint = uCenter + (transpose(uToUvw) * p - 0.5) * (2.0 * uHalfSize);
    vec3 world = (vModel * vec4(objPoint, 1.0)).xyz;
    mat3 normalMatrix = transpose(inverse(mat3(vModel)));
    vec3 n = vec3(0.0, 0.0, 1.0);
    if (uHasNormal) n = textureLod(uNormal, vec3(p.xy, float(layer)), 0.0).xyz;
    n = normalize(normalMatrix * n);
    vec3 viewRay = uOrtho ? uViewDir : normalize(world - uEye);
    if (!uHasNormal || dot(n, viewRay) > 0.0) n = uHasNormal ? -n : -viewRay;  // face the viewer
    vec4 albedo = uHasAlbedo ? textureLod(uAlbedo, vec3(p.xy, float(layer)), 0.0) : vec4(1.0);
    vec3 lit = albedo.rgb * (uAmbient + (1.0 - uAmbient) * max(0.0, dot(n, uLight)));

    outColor = vec4(linearToSrgb(lit), 1.0);
    float dist = uOrtho ? dot(world - uEye, uViewDir) : length(world - uEye);
    outSurface = vec4(dist, n);
    outAlbedo = albedo;
    vec4 clip = uViewProj * vec4(world, 1.0);
    gl_FragDepth = clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
}
