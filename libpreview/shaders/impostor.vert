#version 450 core
// True Impostors billboard (Risser 2007, section 3, cells A-D), the reference vertex shader to port.
//
// One quad per instance faces the eye and covers the projected bounding sphere, also close up; it lies on
// the sphere's front (the plane touching it on the eye's side: half-size (d - R) tan(asin(R/d)) at eye
// distance d, R when orthographic), so no hit is nearer than the quad. Its basis is built from the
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

    mat4 inv = inverse(aModel);
    vec3 objCorner = (inv * vec4(corner, 1.0)).xyz;
    vec3 objDir = uOrtho ? mat3(inv) * uViewDir : objCorner - (inv * vec4(uEye, 1.0)).xyz;
    vOrigin = toTexture(objCorner);
    vDir = uToUvw * (objDir / (2.0 * uHalfSize));
    vModel = aModel;
    vFrame = int(aFrame + 0.5);
    gl_Position = uViewProj * vec4(corner, 1.0);
}
