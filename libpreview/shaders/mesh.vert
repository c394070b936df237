#version 450 core
// The real mesh as instanced triangles, for the same scene drawn as impostors (impostor.vert): the
// baseline a game would draw instead. Positions relative to the mesh's bounding-sphere centre and each
// instance's transform relative to the eye, so the floats stay small (as for the impostors).

layout(location = 0) in vec3 aPosition;       // object space, relative to the centre
layout(location = 1) in vec3 aNormal;         // object space
layout(location = 2) in vec4 aColor;          // linear RGBA: base colour factor x vertex colour
layout(location = 3) in mat4 aModel;          // instance transform (object -> world, eye at the origin)

uniform mat4 uViewProj;

out vec3 vWorld;
out vec3 vNormal;
out vec4 vColor;

void main() {
    vec4 world = aModel * vec4(aPosition, 1.0);
    vWorld = world.xyz;
    vNormal = transpose(inverse(mat3(aModel))) * aNormal;
    vColor = aColor;
    gl_Position = uViewProj * world;
}
