// The reference picture: the real mesh seen by a camera, first hit per pixel (coverage, distance,
// shading normal facing the viewer, albedo) and the same Lambert + ambient shading the preview uses.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "libtrace/camera.h"
#include "libtrace/scene.h"

namespace libtrace {

// An equirectangular environment (linear RGB, row 0 looking straight up): direction d maps to
// u = 0.5 + atan2(d.x, -d.z) / 2pi, v = acos(d.y) / pi, sampled bilinearly (u wraps, v clamps) exactly as
// the preview's shader samples its texture.
struct EnvironmentMap {
    int width = 0, height = 0;
    std::vector<glm::vec3> texels;
    glm::vec3 sample(glm::vec3 dir) const;
};

// How a surface is drawn, in both renderers (the impostor shader's IMPOSTOR_MODE has the same values).
enum class ShadingMode {
    Opaque = 0,      // Lambert + ambient
    Reflective = 1,  // mirror tinted by albedo: one reflected ray, Lambert at what it hits, else the sky
    Translucent = 2  // refraction through every boundary (see Lighting)
};
const char* shadingModeName(ShadingMode mode);            // "opaque", "reflective", "translucent"
bool parseShadingMode(const std::string& name, ShadingMode& mode);

struct Lighting {
    glm::vec3 light_dir{0.4f, 0.8f, 0.45f};  // towards the light, world space (normalised when used)
    float ambient = 0.25f;
    ShadingMode mode = ShadingMode::Opaque;
    bool shadows = false;  // shadow rays towards the light: shadowed surfaces get the ambient term only
                           // (opaque and reflective; the translucent mode lights nothing)
    bool fresnel = false;  // reflective: Schlick blend (F0 0.04) with the lit surface instead
    // Translucent: the ray refracts (Snell) at every surface it crosses, reflects totally where Snell has
    // no solution, and leaves for the environment after at most `max_bounces` surface events; the
    // light is tinted once by the albedo where it first enters and attenuated by exp(-absorption * d)
    // over the distance d travelled inside. Inside means an odd number of crossings, the rule the
    // atlas's layers follow.
    float ior = 1.5f;
    int max_bounces = 8;
    glm::vec3 absorption{0.0f};  // per world unit, per channel
    // Null: the procedural sky and checker floor (environment()).
    std::shared_ptr<const EnvironmentMap> environment_map;
};

// Where a translucent path ends: its direction leaving the volume (world, unit) and the distance it
// travelled inside (world units).
struct TranslucentPath {
    glm::vec3 exit_dir{0.0f};
    float inside = 0.0f;
    int events = 0;  // refractions and total internal reflections
};

// The colour the translucent mode computes from a path (both renderers): tint * exp(-absorption * d) *
// environment(exit_dir).
glm::vec3 translucentColor(const glm::vec3& tint, const TranslucentPath& path, const Lighting& lighting);
// The environment in direction `dir` under `lighting` (its map, else the procedural one).
glm::vec3 environment(const glm::vec3& dir, const Lighting& lighting);

// The environment both renderers reflect: a sky above the horizon, a checker below (direction only).
glm::vec3 environment(glm::vec3 dir);

// Linear RGB of a surface under `lighting` (what both renderers compute per pixel).
glm::vec3 shade(const glm::vec3& albedo, const glm::vec3& normal, const Lighting& lighting);

// A geometry buffer: what each pixel of a render saw (coverage, distance, normal, albedo, colour, shadow,
// the translucent path), row 0 at the top. Both renderers fill one, so verify compares them pixel by pixel.
struct GBuffer {
    int width = 0, height = 0;
    std::vector<uint8_t> covered;     // 1 where the surface is hit
    std::vector<float> distance;      // world distance from the ray origin to the hit
    std::vector<glm::vec3> normal;    // world, unit, facing the viewer
    std::vector<glm::vec4> albedo;    // linear RGBA
    std::vector<glm::vec3> color;     // linear RGB, shaded; background 0
    std::vector<uint8_t> shadowed;    // 1 where a surface facing the light is in shadow (Lighting::shadows)
    std::vector<glm::vec3> exit_dir;  // translucent: direction leaving the volume (world, unit)
    std::vector<float> inside;        // translucent: distance travelled inside (world units)

    void resize(int w, int h);
    size_t size() const { return size_t(width) * size_t(height); }
};

// `scene` must be built with a placement; rays are mapped into its local frame for tracing. In the
// translucent mode pixels the mesh does not cover show the environment (their colour; `covered` stays 0).
GBuffer renderReference(const Scene& scene, const Camera& camera, const Lighting& lighting);

// The translucent path of one world-space ray (origin o, unit direction d) through the real mesh; false
// when it misses.
bool traceTranslucent(const Scene& scene, const glm::dvec3& o, const glm::dvec3& d, const Lighting& lighting,
                      TranslucentPath& path);

}  // namespace libtrace
