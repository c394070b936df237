#version 450 core
// The occlusion pre-pass (RenderOptions::occlusion): each instance's occluder ball (a ball inside its
// frame's solid, libbake::innerBall, the third texel of uBounds' row) drawn as a quad on the ball's front,
// sized as impostor.vert sizes the bounding sphere's. occluder.frag writes the ball's front depth; the
// impostor shader then skips the march wherever such a depth is nearer than its own quad.

layout(location = 0) in vec2 aCorner;         // (-1,-1) .. (1,1)
layout(location = 1) in mat4 aModel;          // instance transform (object -> world), locations 1-4
layout(location = 5) in float aFrame;         // animation frame

// @include impostor_uniforms.glsl

out vec3 vWorld;                              // the quad's point, world (eye-relative)
flat out vec4 vBall;                          // the ball: centre (world), radius

void main() {
    vec4 ball = texelFetch(uBounds, ivec2(2, int(aFrame + 0.5)), 0);
    vec3 centre = (aModel * vec4(ball.xyz, 1.0)).xyz;
    float scale = length(aModel[0].xyz);
    float r = ball.w * scale;
    // An instance drawn by a linear march (the far variant, at least 4 steps through the sphere, or
    // --march linear's uLinearSteps) finds its solid only where the ray's chord through it is at least a step:
    // the ball shrinks until every ray through it crosses at least that much of the solid (whose ball has
    // the inside radius); none where even its centre ray would not.
    float steps = gl_InstanceID >= uOccluderFarFirst ? float(kFarMinSteps) : uOccluderLinear ? float(uLinearSteps) : 0.0;
    if (steps > 0.0) {
        float inside = texelFetch(uBounds, ivec2(0, int(aFrame + 0.5)), 0).w * scale;
        float halfStep = uRadius * scale / steps;  // a step is at most the sphere's diameter over the steps
        r = min(r, sqrt(max(inside * inside - halfStep * halfStep, 0.0)));
    }
    vBall = vec4(centre, r);
    vec3 n = uOrtho ? -uViewDir : uEye - centre;
    float d = length(n);
    n /= d;
    // No ball, or the eye against it: nothing drawn (all four corners at one point outside the view).
    if (r <= 0.0 || (!uOrtho && d - r < 4.0 * uNearPlane)) {
        vWorld = centre;
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        return;
    }
    float lift = r, halfSize = r * 1.02;  // a little margin for the pixels' coverage
    if (!uOrtho) {
        float sine = r / d;
        halfSize = (d - r) * sine / sqrt(1.0 - sine * sine) * 1.02;
    }
    float s = n.z >= 0.0 ? 1.0 : -1.0;  // Duff et al.'s basis, as impostor.vert
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 t2 = vec3(b, s + n.y * n.y * a, -n.y);
    vec3 corner = centre + n * lift + (t1 * aCorner.x + t2 * aCorner.y) * halfSize;
    vWorld = corner;
    gl_Position = uViewProj * vec4(corner, 1.0);
}
