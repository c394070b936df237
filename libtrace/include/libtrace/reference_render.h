// The reference picture: the real mesh seen by a camera, first hit per pixel (coverage, distance,
// shading normal facing the viewer, albedo) and the same Lambert + ambient shading the preview uses.
#pragma once

#include <vector>

#include "libtrace/camera.h"
#include "libtrace/scene.h"

namespace libtrace {

struct Lighting {
    glm::vec3 light_dir{0.4f, 0.8f, 0.45f};  // towards the light, world space (normalised when used)
    float ambient = 0.25f;
    bool shadows = false;  // shadow rays towards the light: shadowed surfaces get the ambient term only
    bool reflective =
        false;  // mirror tinted by albedo: one reflected ray, Lambert at what it hits, else the sky
    bool fresnel = false;  // reflective: Schlick blend (F0 0.04) with the lit surface instead
};

// The environment both renderers reflect: a sky above the horizon, a checker below (direction only).
glm::vec3 environment(glm::vec3 dir);

// Linear RGB of a surface under `lighting` (what both renderers compute per pixel).
glm::vec3 shade(const glm::vec3& albedo, const glm::vec3& normal, const Lighting& lighting);

// Per-pixel buffers, row 0 at the top.
struct Frame {
    int width = 0, height = 0;
    std::vector<uint8_t> covered;   // 1 where the surface is hit
    std::vector<float> distance;    // world distance from the ray origin to the hit
    std::vector<glm::vec3> normal;  // world, unit, facing the viewer
    std::vector<glm::vec4> albedo;  // linear RGBA
    std::vector<glm::vec3> color;   // linear RGB, shaded; background 0
    std::vector<uint8_t> shadowed;  // 1 where a surface facing the light is in shadow (Lighting::shadows)

    void resize(int w, int h);
    size_t size() const { return size_t(width) * size_t(height); }
};

// `scene` must be built with a placement; rays are mapped into its local frame for tracing.
Frame renderReference(const Scene& scene, const Camera& camera, const Lighting& lighting);

}  // namespace libtrace
