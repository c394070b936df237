// The topology of a triangle mesh, as the manifest's `topology` and `impostor info` report it: where the
// surface is open, where it is not a manifold, how many pieces it has and whether they are oriented
// consistently. Built on OpenMesh's half-edge structure (OpenMesh::TriMesh_ArrayKernelT) after our own
// readers, on vertices welded by position (glTF and OBJ split a vertex at every UV or normal seam; the
// surface is what the positions join).
#pragma once

#include <cstdint>
#include <vector>
#include <nlohmann/json.hpp>

#include "libtrace/mesh.h"

namespace libbake {

struct Topology {
    uint64_t vertices = 0;   // distinct positions used by a triangle
    uint64_t triangles = 0;  // as read
    uint64_t edges = 0;      // distinct undirected edges of the non-degenerate triangles
    uint64_t boundary_edges = 0;      // edges with one triangle: where the surface is open
    uint64_t boundary_loops = 0;      // closed walks along boundary half-edges (a hole, a rim); two loops that
                                      // touch at a vertex are one walk, as OpenMesh links them
    uint64_t non_manifold_edges = 0;  // edges with three or more triangles
    uint64_t non_manifold_vertices = 0;  // vertices whose triangles do not form one fan (OpenMesh is_manifold)
    uint64_t inconsistent_edges = 0;  // edges whose two triangles run them the same way: orientation flips there
    uint64_t degenerate_triangles = 0;   // two or three corners at one position
    uint64_t duplicate_triangles = 0;    // the same three positions as an earlier triangle, either orientation
    uint64_t components = 0;             // pieces connected through edges
    uint64_t open_components = 0;        // of which have a boundary edge
    uint64_t faces_not_in_half_edges = 0;  // triangles OpenMesh could not add (complex edge or vertex)
    double signed_volume = 0.0;            // enclosed by the triangles as oriented (divergence theorem)
    uint64_t inward_components = 0;  // closed pieces enclosing a negative volume: the inner wall of a hollow
                                     // shell, or a piece whose winding is reversed
    uint64_t inside_out_components = 0;  // of which (consistently oriented) lie inside no other piece: wound
                                         // the wrong way round (trianglePieces says which)
    bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
    bool consistent() const { return inconsistent_edges == 0; }
    // A property of the mesh, not a guess from rays: closed, consistently oriented, and what it encloses is
    // negative (every triangle wound clockwise seen from outside).
    bool insideOut() const { return closed() && consistent() && signed_volume < 0.0; }
    nlohmann::json toJson() const;
};

// The topology of `mesh` (its positions and triangles; everything else ignored).
Topology topologyOf(const libtrace::Mesh& mesh);

// Per triangle of `mesh`: 1 where the piece it belongs to (triangles joined through edges, on vertices
// welded by position, as topologyOf counts them) has a boundary edge, so its surface does not enclose a
// volume. Degenerate triangles get 0; a duplicate gets its first copy's answer. What the bake gives a
// shell per crossing instead of pairing crossings (BakeSettings::open_surfaces).
std::vector<uint8_t> openTriangles(const libtrace::Mesh& mesh);

// Per triangle of `mesh`: `open` as openTriangles, and `inside_out`: 1 where its piece is closed,
// consistently oriented, encloses a negative volume and lies inside no other piece (its generalized
// winding number about a point just inside it, over the other closed pieces, is 0), so the piece is wound
// the wrong way round; the inner wall of a hollow shell lies inside its outer wall and gets 0. What the
// bake counts with its facing reversed (ShellRule::inside_out_triangles). One pass for both.
struct TrianglePieces {
    std::vector<uint8_t> open, inside_out;
};
TrianglePieces trianglePieces(const libtrace::Mesh& mesh);

}  // namespace libbake
