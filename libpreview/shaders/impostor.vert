#version 450 core
// True Impostors billboard (Risser 2007, section 3, cells A-D), the reference vertex shader to port.
//
// One quad per instance faces the eye and covers the projected bounding sphere, also close up:
// half-size R / sqrt(1 - (R/d)^2) at eye distance d (R when orthographic). Its basis is built from the
// view direction with Duff et al.'s branchless orthonormal basis (2017), defined for every direction,
// unlike the paper's normalize(float2(-z, x)), which breaks looking straight up or down.
// Each corner carries the ray into texture space: origin = the corner, direction = corner - eye (or the
// view direction when orthographic), both through the inverse instance transform and the atlas's cube
// map. Both are affine in the corner, so interpolating them across the quad is exact.

layout(location = 0) in vec2 aCorner;         // (-1,-1) .. (1,1)
layout(location = 1) in mat4 aModel;          // instance transform (object -> world), locations 1-4
layout(location = 5) in float aFrame;         // animation frame: which tile of the atlas

// @include impostor_uniforms.glsl

out vec3 vOrigin;                             // texture space
out vec3 vDir;                                // texture space
flat out mat4 vModel;
flat out int vFrame;

vec3 toTexture(vec3 objectPoint) { return uToUvw * ((objectPoint - uCenter) / (2.0 * uHalfSize) + 0.5); }

void main() {
    vec3 centre = (aModel * vec4(uCenter, 1.0)).xyz;
    float scale = length(aModel[0].xyz);      // uniform scale
    float R = uRadius * scale * 1.02;         // a little margin for the quad's pixel coverage
    vec3 n = uOrtho ? -uViewDir : uEye - centre;
    float d = length(n);
    n /= d;
    float halfSize = uOrtho ? R : R / sqrt(max(1.0 - (R / d) * (R / d), 1e-4));
    // Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin: "Building an Orthonormal Basis, Revisited".
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 t2 = vec3(b, s + n.y * n.y * a, -n.y);
    vec3 corner = centre + (t1 * aCorner.x + t2 * aCorner.y) * halfSize;

    mat4 inv = inverse(aModel);
    vec3 objCorner = (inv * vec4(corner, 1.0)).xyz;
    vec3 objDir = uOrtho ? mat3(inv) * uViewDir : objCorner - (inv * vec4(uEye, 1.0)).xyz;
    vOrigin = toTexture(objCorner);
    vDir = uToUvw * (objDir / (2.0 * uHalfSize));
    vModel = aModel;
    vFrame = int(aFrame + 0.5);
    gl_Position = uViewProj * vec4(corner, 1.0);
}
