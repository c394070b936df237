#version 450 core
// The occlusion pre-pass: the front of the instance's occluder ball along the pixel's ray, as depth.

// @include impostor_uniforms.glsl

in vec3 vWorld;
flat in vec4 vBall;

void main() {
    vec3 dir = uOrtho ? uViewDir : normalize(vWorld - uEye);
    vec3 origin = uOrtho ? vWorld : uEye;
    vec3 oc = origin - vBall.xyz;
    float b = dot(oc, dir);
    float disc = b * b - (dot(oc, oc) - vBall.w * vBall.w);
    if (disc < 0.0) discard;
    float t = -b - sqrt(disc);
    // The view-axis depth over uOccluderFar (linear, so the impostors compare it at an even precision).
    gl_FragDepth = clamp(dot(origin + dir * t - uEye, uViewDir) / uOccluderFar, 0.0, 1.0);
}
