#version 450 core
// The real mesh's fragments: the impostor shader's opaque shading (shading.glsl's lambert, normals faced
// to the viewer) and the same outputs, so a frame of triangles reads back like a frame of impostors.

in vec3 vWorld;
in vec3 vNormal;
in vec4 vColor;

uniform vec3 uLight;      // world, unit, towards the light
uniform float uAmbient;
uniform vec3 uViewDir;    // world, unit (orthographic rays)
uniform bool uOrtho;

layout(location = 0) out vec4 outColor;    // sRGB
layout(location = 1) out vec4 outSurface;  // distance from the eye, world normal

// @include shading.glsl

vec3 linearToSrgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec3 viewRay = uOrtho ? uViewDir : normalize(vWorld);  // the eye is at the origin
    vec3 n = normalize(vNormal);
    if (dot(n, viewRay) > 0.0) n = -n;
    outColor = vec4(linearToSrgb(lambert(vColor.rgb, n, uLight, uAmbient)), 1.0);
    outSurface = vec4(uOrtho ? dot(vWorld, uViewDir) : length(vWorld), n);
}
