// libbake::topologyOf against shapes whose topology is known exactly: closed and open surfaces, pieces,
// a flipped triangle, a Mobius strip, non-manifold edges and vertices, degenerate and duplicated triangles,
// and vertices split at seams.
#include <gtest/gtest.h>

#include <algorithm>

#include "analytic.h"
#include "libbake/topology.h"

namespace {

using libbake::Topology;
using libbake::topologyOf;
using libbake::TrianglePieces;
using libbake::trianglePieces;

// The side wall of analytic::cylinderY without its caps: a tube open at both ends.
libtrace::Mesh openTube(int sides) {
    libtrace::Mesh m = analytic::cylinderY(glm::dvec3(0.0), 0.5, 1.0, sides);
    m.triangles.resize(size_t(2 * sides));
    return m;
}

TEST(Topology, AClosedSphereHasNoBoundary) {
    const Topology t = topologyOf(analytic::sphere(glm::dvec3(0.0), 1.0, 3));
    EXPECT_EQ(t.triangles, 20u * 64u);
    EXPECT_EQ(t.vertices, 642u);           // 10 * 4^3 + 2
    EXPECT_EQ(t.edges, 30u * 64u);         // Euler: V - E + F = 2
    EXPECT_EQ(t.boundary_edges, 0u);
    EXPECT_EQ(t.boundary_loops, 0u);
    EXPECT_EQ(t.components, 1u);
    EXPECT_EQ(t.open_components, 0u);
    EXPECT_EQ(t.non_manifold_edges + t.non_manifold_vertices + t.inconsistent_edges, 0u);
    EXPECT_EQ(t.faces_not_in_half_edges, 0u);
    EXPECT_TRUE(t.closed());
    EXPECT_TRUE(t.consistent());
}

TEST(Topology, SeamsSplitVerticesButNotTheSurface) {
    // analytic::cube gives each face its own vertices, cylinderY its wall and caps: welded by position, closed.
    for (const libtrace::Mesh& m : {analytic::cube(glm::dvec3(0.0), 1.0, 3), analytic::cylinderY(glm::dvec3(0.0), 0.5, 1.0, 16)}) {
        const Topology t = topologyOf(m);
        EXPECT_LT(t.vertices, m.positions.size());
        EXPECT_EQ(t.boundary_edges, 0u);
        EXPECT_EQ(t.components, 1u);
        EXPECT_TRUE(t.closed() && t.consistent());
    }
    const Topology cube = topologyOf(analytic::cube(glm::dvec3(0.0), 1.0, 3));
    EXPECT_EQ(cube.vertices, 6u * 2u * 2u + 12u * 2u + 8u);  // n = 3: 4 inner points a face, 2 an edge, 8 corners
}

TEST(Topology, AnOpenTubeHasTwoBoundaryLoops) {
    const Topology t = topologyOf(openTube(24));
    EXPECT_EQ(t.boundary_edges, 48u);
    EXPECT_EQ(t.boundary_loops, 2u);
    EXPECT_EQ(t.components, 1u);
    EXPECT_EQ(t.open_components, 1u);
    EXPECT_FALSE(t.closed());
    EXPECT_TRUE(t.consistent());
}

TEST(Topology, PiecesAreCountedAndOpenOnesNamed) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 1);
    m.appendGeometry(analytic::transformed(openTube(8), 1.0, glm::dvec3(5, 0, 0)));
    m.appendGeometry(analytic::sphere(glm::dvec3(0.0), 0.5, 1, true));  // nested, facing inward: a hollow shell
    const Topology t = topologyOf(m);
    EXPECT_EQ(t.components, 3u);
    EXPECT_EQ(t.open_components, 1u);
    EXPECT_EQ(t.boundary_loops, 2u);
    EXPECT_TRUE(t.consistent());  // each piece agrees with itself; the inward shell is not a flip
}

TEST(Topology, AFlippedTriangleFlipsItsThreeEdges) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 2);
    std::swap(m.triangles[7].y, m.triangles[7].z);
    const Topology t = topologyOf(m);
    EXPECT_EQ(t.inconsistent_edges, 3u);
    EXPECT_FALSE(t.consistent());
    EXPECT_EQ(t.boundary_edges, 0u);
    EXPECT_GE(t.faces_not_in_half_edges, 1u);  // the half-edge structure cannot hold a flipped neighbour
}

TEST(Topology, AMobiusStripHasOneBoundaryAndNoConsistentOrientation) {
    const Topology t = topologyOf(analytic::mobius(40));
    EXPECT_EQ(t.boundary_edges, 80u);
    EXPECT_EQ(t.components, 1u);
    EXPECT_GE(t.inconsistent_edges, 1u);
    EXPECT_EQ(t.non_manifold_edges, 0u);
}

TEST(Topology, ThreeTrianglesOnOneEdgeAndTwoFansAtOneVertex) {
    libtrace::Mesh fin;  // three triangles on the edge (0,0,0)-(1,0,0)
    fin.positions = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
    fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    Topology t = topologyOf(fin);
    EXPECT_EQ(t.non_manifold_edges, 1u);
    EXPECT_EQ(t.boundary_edges, 6u);
    EXPECT_FALSE(t.closed());
    libtrace::Mesh bowtie;  // two triangles that share only the vertex at the origin
    bowtie.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    bowtie.triangles = {{0, 1, 2}, {0, 3, 4}};
    t = topologyOf(bowtie);
    EXPECT_EQ(t.non_manifold_vertices, 1u);
    EXPECT_EQ(t.non_manifold_edges, 0u);
    EXPECT_EQ(t.components, 2u);  // pieces join through edges, not through a vertex
    EXPECT_EQ(t.boundary_loops, 1u);  // OpenMesh's boundary walk passes through the shared vertex: one figure eight
}

TEST(Topology, DegenerateAndDuplicatedTrianglesAreCountedAndLeftOut) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 1);
    const glm::uvec3 first = m.triangles[0];
    m.triangles.push_back(first);                                  // the same triangle again
    m.triangles.push_back({first.x, first.z, first.y});             // ... and facing the other way
    m.triangles.push_back({first.x, first.x, first.y});             // two corners at one vertex
    m.positions.push_back(m.positions[first.y]);                    // a copy of a vertex ...
    m.triangles.push_back({first.x, uint32_t(m.positions.size() - 1), first.z});  // ... welded: the first again
    const Topology t = topologyOf(m);
    EXPECT_EQ(t.duplicate_triangles, 3u);
    EXPECT_EQ(t.degenerate_triangles, 1u);
    EXPECT_TRUE(t.closed() && t.consistent());  // what is left is the sphere
    EXPECT_EQ(t.triangles, 80u + 4u);
}

TEST(Topology, TheEnclosedVolumeSaysWhetherAClosedMeshIsInsideOut) {
    // A unit cube (2h = 2): volume 8, whatever its grid and wherever it is.
    const Topology cube = topologyOf(analytic::cube(glm::dvec3(1000.0, -50.0, 3.0), 1.0, 3));
    EXPECT_NEAR(cube.signed_volume, 8.0, 1e-9);
    EXPECT_FALSE(cube.insideOut());
    libtrace::Mesh reversed = analytic::cube(glm::dvec3(0.0), 1.0, 3);
    for (auto& t : reversed.triangles) std::swap(t.y, t.z);
    const Topology r = topologyOf(reversed);
    EXPECT_NEAR(r.signed_volume, -8.0, 1e-9);
    EXPECT_EQ(r.inward_components, 1u);
    EXPECT_TRUE(r.insideOut());
    // A hollow shell: the inner wall faces inward (a negative piece), the whole encloses 8 - 1.
    libtrace::Mesh shell = analytic::cube(glm::dvec3(0.0), 1.0, 2);
    libtrace::Mesh inner = analytic::cube(glm::dvec3(0.0), 0.5, 2);
    for (auto& t : inner.triangles) std::swap(t.y, t.z);
    shell.appendGeometry(inner);
    const Topology s = topologyOf(shell);
    EXPECT_NEAR(s.signed_volume, 7.0, 1e-9);
    EXPECT_EQ(s.inward_components, 1u);
    EXPECT_FALSE(s.insideOut());
    // Open or flipped in places: no verdict.
    EXPECT_FALSE(topologyOf(openTube(8)).insideOut());
}

TEST(Topology, APieceWoundTheWrongWayRoundIsInsideOutAndAHollowsInnerWallIsNot) {
    auto reversed = [](libtrace::Mesh m) {
        for (auto& t : m.triangles) std::swap(t.y, t.z);
        return m;
    };
    // A cube and, beside it, a reversed one: the whole encloses 8 - 8 = 0, so no verdict on the mesh, but
    // the reversed piece is inside out, and only its triangles are marked.
    libtrace::Mesh pair = analytic::cube(glm::dvec3(0.0), 1.0, 2);
    const size_t first = pair.triangles.size();
    pair.appendGeometry(reversed(analytic::cube(glm::dvec3(3.0, 0.0, 0.0), 1.0, 2)));
    const Topology t = topologyOf(pair);
    EXPECT_NEAR(t.signed_volume, 0.0, 1e-9);
    EXPECT_FALSE(t.insideOut());
    EXPECT_EQ(t.inward_components, 1u);
    EXPECT_EQ(t.inside_out_components, 1u);
    const TrianglePieces p = trianglePieces(pair);
    for (size_t k = 0; k < pair.triangles.size(); ++k) EXPECT_EQ(p.inside_out[k], k >= first ? 1 : 0) << k;
    EXPECT_EQ(p.open, std::vector<uint8_t>(pair.triangles.size(), 0));
    // Wholly reversed: inside out, as a piece and as a mesh.
    EXPECT_EQ(topologyOf(reversed(analytic::cube(glm::dvec3(0.0), 1.0, 2))).inside_out_components, 1u);
    // A hollow cube's inner wall lies inside its outer wall: inward, not inside out.
    libtrace::Mesh hollow = analytic::cube(glm::dvec3(0.0), 1.0, 2);
    hollow.appendGeometry(reversed(analytic::cube(glm::dvec3(0.0), 0.5, 2)));
    const Topology h = topologyOf(hollow);
    EXPECT_EQ(h.inward_components, 1u);
    EXPECT_EQ(h.inside_out_components, 0u);
    const TrianglePieces hp = trianglePieces(hollow);
    EXPECT_EQ(std::count(hp.inside_out.begin(), hp.inside_out.end(), 1), 0);
    // A reversed copy coincident with the cube: its triangles are the cube's (the same corners), counted
    // once, so there is no second piece to judge; it stays a pair of coincident opposite faces.
    libtrace::Mesh doubled = analytic::cube(glm::dvec3(0.0), 1.0, 2);
    doubled.appendGeometry(reversed(analytic::cube(glm::dvec3(0.0), 1.0, 2)));
    const Topology d = topologyOf(doubled);
    EXPECT_EQ(d.duplicate_triangles, doubled.triangles.size() / 2);
    EXPECT_EQ(d.inside_out_components, 0u);
    const TrianglePieces dp = trianglePieces(doubled);
    EXPECT_EQ(std::count(dp.inside_out.begin(), dp.inside_out.end(), 1), 0);
    // A reversed sphere inside a hollow's cavity is inside the outer wall and the inner wall both: winding
    // 1 - 1 = 0 about it, so it is inside out.
    libtrace::Mesh nested = hollow;
    nested.appendGeometry(reversed(analytic::sphere(glm::dvec3(0.0), 0.25, 2)));
    EXPECT_EQ(topologyOf(nested).inside_out_components, 1u);
    // Open or flipped in places: not judged.
    libtrace::Mesh open = reversed(analytic::cube(glm::dvec3(0.0), 1.0, 2));
    open.triangles.pop_back();
    EXPECT_EQ(topologyOf(open).inside_out_components, 0u);
}

TEST(Topology, TheJsonHasTheKeysTheManifestPromises) {
    const nlohmann::json j = topologyOf(openTube(6)).toJson();
    for (const char* key : {"boundary_edges", "non_manifold_edges", "components", "boundary_loops",
                            "non_manifold_vertices", "inconsistent_edges", "open_components", "closed"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["boundary_edges"], 12);
}

}  // namespace

TEST(Topology, OpenTrianglesAreThoseOfPiecesWithABoundary) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 1);  // closed: 80 triangles
    const size_t sphere_tris = m.triangles.size();
    m.appendGeometry(analytic::transformed(openTube(8), 1.0, glm::dvec3(5, 0, 0)));  // open: 16
    m.triangles.push_back(m.triangles.back());                     // a duplicate of an open triangle
    m.triangles.push_back({m.triangles[0].x, m.triangles[0].y, m.triangles[0].y});  // degenerate, in the sphere
    const std::vector<uint8_t> open = libbake::openTriangles(m);
    ASSERT_EQ(open.size(), m.triangles.size());
    for (size_t k = 0; k < m.triangles.size(); ++k) {
        const bool expect = k >= sphere_tris && k + 1 < m.triangles.size();
        EXPECT_EQ(open[k], expect ? 1 : 0) << "triangle " << k;
    }
    // A pot and its lid: the pot open, the lid closed.
    const libtrace::Mesh pot = analytic::potWithLid(0.3, 0.0, 16);
    const std::vector<uint8_t> pot_open = libbake::openTriangles(pot);
    EXPECT_EQ(std::count(pot_open.begin(), pot_open.end(), uint8_t(1)), 3 * 16);
    EXPECT_EQ(topologyOf(pot).open_components, 1u);
}
