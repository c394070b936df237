// Decimated meshes for a level-of-detail chain, by OpenMesh's decimater (OpenMesh::Decimater::DecimaterT):
// half-edge collapses ordered by quadric error (Garland & Heckbert), each refused where it would turn a
// face's normal by more than `max_normal_deviation_deg` or move the surface by more than `max_hausdorff`
// (OpenMesh's ModNormalDeviationT and ModHausdorffT). A collapse keeps one of the edge's two vertices as
// it is, so normals, texture coordinates and colours stay those of the source's vertices, and materials
// and textures are the source's.
//
// What it cannot collapse it keeps and counts: triangles the half-edge structure refuses (an edge of three
// triangles, a second fan at a vertex, a flipped neighbour) are copied unchanged; vertices on an attribute
// seam (one position, two vertices: a UV or normal split) are locked, so the two sides of a seam never
// part and the texture does not tear.
#pragma once

#include <cstdint>
#include <string>

#include "libtrace/mesh.h"

namespace libbake {

struct DecimateOptions {
    double target_ratio = 0.5;              // of the source's triangles to keep, (0, 1]
    double max_normal_deviation_deg = 30.0;  // per collapse, 0: unbounded
    double max_hausdorff = 0.0;             // world units per collapse, 0: unbounded
};

struct DecimateResult {
    libtrace::Mesh mesh;
    uint64_t source_triangles = 0;
    uint64_t triangles = 0;            // of `mesh`
    uint64_t collapses = 0;
    uint64_t kept_unstructured = 0;    // triangles the half-edge structure refused, copied as they are
    uint64_t locked_seam_vertices = 0;  // vertices on attribute seams, never moved
    bool reached_target = false;       // false: the bounds or the locks stopped it first
    std::string note;                  // one line saying what was skipped and why (empty when nothing)
};

// Error Usage for a ratio outside (0, 1] or negative bounds.
DecimateResult decimate(const libtrace::Mesh& mesh, const DecimateOptions& options);

}  // namespace libbake
