// An Embree scene over one mesh, and the two queries the baker and the verifier need: every crossing of
// a ray with the surface (one traversal, filter callback that records and rejects), and the first hit.
//
// The BVH is built from coordinates mapped into a local frame in double precision first
// (local = origin + (p - center) * scale), so meshes far from the world origin or of extreme size keep
// all the float precision Embree has.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <vector>

#include "libtrace/mesh.h"

namespace libtrace {

// Maps world coordinates into the scene's local frame: local = origin + (p - center) * scale.
struct Placement {
    glm::dvec3 center{0.0};
    double scale = 1.0;
    glm::dvec3 origin{0.0};

    glm::dvec3 toLocal(const glm::dvec3& p) const { return origin + (p - center) * scale; }
};

struct Ray {
    glm::vec3 origin{0.0f};
    glm::vec3 dir{0.0f, 0.0f, 1.0f};  // need not be unit length; t is measured in units of |dir|
    float tnear = 0.0f;
    float tfar = 1e30f;
};

// One crossing of a ray with a triangle.
struct Hit {
    float t = 0.0f;
    uint32_t triangle = 0;       // index into Mesh::triangles
    float b1 = 0.0f, b2 = 0.0f;  // barycentric weights of the triangle's vertices 1 and 2
    bool front = true;           // the ray meets the counter-clockwise (outward) side
};

// What the surface is at a hit.
struct SurfacePoint {
    glm::vec3 position{0.0f};  // local frame
    glm::vec3 normal{0.0f};    // shading normal, world orientation (placement is a uniform scale), unit
    glm::vec3 geometric_normal{0.0f};  // unit, counter-clockwise side
    glm::vec4 albedo{1.0f};            // linear base colour (texture x factor x vertex colour)
};

struct SceneStats {
    size_t triangles = 0;             // triangles given
    size_t degenerate_triangles = 0;  // zero area (or non-finite) in the local frame: never hit
};

class Scene {
  public:
    // Crossings closer than this (in local units) with equal facing are one crossing: the same point seen
    // by the two triangles of a shared edge, or by all triangles around a vertex.
    static constexpr float kDefaultMergeDistance = 1e-5f;

    // `dynamic`: the mesh will move (animation frames); its BVH is refitted by refit() instead of rebuilt,
    // and degenerate triangles stay in it (they may not be degenerate in another frame; they are never hit).
    // The scene keeps a reference to `mesh` (refit() reads its moved positions): the mesh must outlive
    // it, so a temporary is refused at compile time.
    explicit Scene(const Mesh& mesh, const Placement& placement = {}, bool dynamic = false);
    Scene(Mesh&&, const Placement& = {}, bool = false) = delete;
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    // Every crossing along the ray within [tnear, tfar], sorted by t, shared-edge and shared-vertex
    // duplicates merged. Alpha-masked texels let the ray pass. `hits` is cleared first.
    void allHits(const Ray& ray, std::vector<Hit>& hits) const;
    // allHits for up to 16 rays at once, traced as one Embree packet: faster for coherent rays (neighbouring
    // texels). hits[i] receives ray i's crossings.
    void allHits16(const Ray* rays, int count, std::vector<Hit>* hits) const;
    // The nearest crossing (alpha masks respected); false when the ray misses.
    bool firstHit(const Ray& ray, Hit& hit) const;
    // Shading attributes at a hit.
    SurfacePoint surface(const Ray& ray, const Hit& hit) const;

    // After the mesh's positions (and normals) changed in place, same topology: refit the BVH (dynamic
    // scenes; a static scene is rebuilt).
    void refit();

    const Mesh& mesh() const { return mesh_; }
    const Placement& placement() const { return placement_; }
    const SceneStats& stats() const { return stats_; }

    struct Impl;

  private:
    const Mesh& mesh_;
    Placement placement_;
    SceneStats stats_;
    bool dynamic_ = false;
    std::unique_ptr<Impl> impl_;
    void build();
};

// Sorts crossings by t and merges those closer than `merge_distance` with equal facing; a back/front pair
// closer than that is ordered front first (a zero-thickness sheet is entered before it is left).
void sortAndMergeHits(std::vector<Hit>& hits, float merge_distance);

}  // namespace libtrace
