// libtrace: every crossing, exactly once, also where rays run through shared edges and vertices.
#include <gtest/gtest.h>

#include <random>

#include "analytic.h"
#include "libtrace/scene.h"

using libtrace::Hit;
using libtrace::Ray;
using libtrace::Scene;

namespace {

Ray ray(glm::vec3 o, glm::vec3 d) {
    Ray r;
    r.origin = o;
    r.dir = glm::normalize(d);
    r.tnear = 0.0f;
    r.tfar = 100.0f;
    return r;
}

}  // namespace

TEST(Trace, CubeRaysThroughEdgesAndVerticesCountTwice) {
    // Faces are 4 x 4 quad grids: rays at multiples of 0.25 run exactly through grid vertices, grid edges
    // and quad diagonals, where two or more triangles report the same crossing.
    libtrace::Mesh m = analytic::cube(glm::dvec3(0.0), 1.0, 4);
    Scene scene(m);
    std::vector<Hit> hits;
    int inside_rays = 0, rim_rays = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (int i = -4; i <= 4; ++i)
            for (int j = -4; j <= 4; ++j) {
                glm::vec3 o(0.0f), d(0.0f);
                o[(axis + 1) % 3] = 0.25f * float(i);
                o[(axis + 2) % 3] = 0.25f * float(j);
                o[axis] = -3.0f;
                d[axis] = 1.0f;
                scene.allHits(ray(o, d), hits);
                const bool rim = std::abs(i) == 4 || std::abs(j) == 4;
                if (rim) {
                    // On the cube's own edges the ray grazes the silhouette: in and out, or nothing.
                    EXPECT_TRUE(hits.size() == 0 || hits.size() == 2)
                        << "axis " << axis << " at " << i << "," << j;
                    ++rim_rays;
                    continue;
                }
                ++inside_rays;
                ASSERT_EQ(hits.size(), 2u) << "axis " << axis << " at " << i << "," << j;
                EXPECT_TRUE(hits[0].front);
                EXPECT_FALSE(hits[1].front);
                EXPECT_NEAR(hits[0].t, 2.0f, 1e-5f);
                EXPECT_NEAR(hits[1].t, 4.0f, 1e-5f);
            }
    EXPECT_EQ(inside_rays, 3 * 49);
    EXPECT_EQ(rim_rays, 3 * 32);
}

TEST(Trace, ObliqueRaysThroughCubeVertices) {
    libtrace::Mesh m = analytic::cube(glm::dvec3(0.0), 1.0, 4);
    Scene scene(m);
    std::vector<Hit> hits;
    const glm::vec3 dirs[] = {
        {0.3f, 0.2f, 1.0f}, {-0.5f, 0.25f, 1.0f}, {0.0f, 0.5f, 1.0f}, {0.5f, 0.5f, 1.0f}};
    for (glm::vec3 d : dirs)
        for (int i = -3; i <= 3; ++i)
            for (int j = -3; j <= 3; ++j) {
                glm::vec3 p(0.25f * float(i), 0.25f * float(j), -1.0f);  // a grid point on the z = -1 face
                glm::vec3 dn = glm::normalize(d);
                scene.allHits(ray(p - dn * 4.0f, dn), hits);
                ASSERT_EQ(hits.size(), 2u) << "through " << i << "," << j;
                EXPECT_TRUE(hits[0].front);
                EXPECT_FALSE(hits[1].front);
                EXPECT_NEAR(hits[0].t, 4.0f, 1e-5f);
            }
}

TEST(Trace, ClosedSphereAlwaysGivesEvenCounts) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 3);
    Scene scene(m);
    std::vector<Hit> hits;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int odd = 0, through = 0;
    for (int k = 0; k < 20000; ++k) {
        glm::vec3 d = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f));
        glm::vec3 side = glm::normalize(glm::cross(d, glm::vec3(0.3f, 0.5f, 0.8f)));
        glm::vec3 side2 = glm::cross(d, side);
        float a = u(rng), b = u(rng);
        glm::vec3 o = side * a + side2 * b - d * 3.0f;
        scene.allHits(ray(o, d), hits);
        if (hits.size() % 2) ++odd;
        if (a * a + b * b < 0.95f * 0.95f) {
            ++through;
            EXPECT_EQ(hits.size(), 2u);
        }
    }
    EXPECT_EQ(odd, 0);
    EXPECT_GT(through, 10000);
}

TEST(Trace, AlphaMaskLetsRaysThrough) {
    libtrace::Mesh m = analytic::quad(glm::dvec3(0.0), 1.0);
    m.uv0 = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    libtrace::Texture tex;
    tex.width = 2;
    tex.height = 1;
    tex.rgba = {255, 255, 255, 0, 255, 255, 255, 255};  // left texel transparent, right opaque
    tex.nearest = true;
    m.textures.push_back(tex);
    libtrace::Material mat;
    mat.base_color_texture = 0;
    mat.alpha_mode = libtrace::AlphaMode::Mask;
    mat.alpha_cutoff = 0.5f;
    m.materials.push_back(mat);
    Scene scene(m);
    std::vector<Hit> hits;
    Hit first;
    for (float x : {-0.8f, -0.3f}) {
        scene.allHits(ray({x, 0.0f, -1.0f}, {0, 0, 1}), hits);
        EXPECT_TRUE(hits.empty()) << x;
        EXPECT_FALSE(scene.firstHit(ray({x, 0.0f, -1.0f}, {0, 0, 1}), first));
    }
    for (float x : {0.3f, 0.8f}) {
        scene.allHits(ray({x, 0.0f, -1.0f}, {0, 0, 1}), hits);
        EXPECT_EQ(hits.size(), 1u) << x;
        EXPECT_TRUE(scene.firstHit(ray({x, 0.0f, -1.0f}, {0, 0, 1}), first));
    }
    // Without the mask the whole quad is hit.
    m.materials[0].alpha_mode = libtrace::AlphaMode::Opaque;
    Scene opaque(m);
    opaque.allHits(ray({-0.8f, 0.0f, -1.0f}, {0, 0, 1}), hits);
    EXPECT_EQ(hits.size(), 1u);
}

TEST(Trace, DegenerateTrianglesAreIgnored) {
    libtrace::Mesh m = analytic::cube(glm::dvec3(0.0), 1.0, 1);
    const uint32_t n = uint32_t(m.positions.size());
    m.positions.push_back({0.1, 0.1, 0.0});
    m.positions.push_back({0.2, 0.2, 0.0});
    m.triangles.push_back({n, n, n + 1});  // repeated vertex
    m.triangles.push_back({n, n + 1, n + 1});
    m.positions.push_back({0.3, 0.3, 0.0});
    m.triangles.push_back({n, n + 1, n + 2});  // collinear
    Scene scene(m);
    EXPECT_EQ(scene.stats().degenerate_triangles, 3u);
    std::vector<Hit> hits;
    scene.allHits(ray({0.2f, 0.2f, -3.0f}, {0, 0, 1}), hits);
    EXPECT_EQ(hits.size(), 2u);
}

TEST(Trace, FirstHitAndSurfaceOfASphere) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 4);
    Scene scene(m);
    Hit h;
    Ray r = ray({0.0f, 0.0f, -5.0f}, {0, 0, 1});
    ASSERT_TRUE(scene.firstHit(r, h));
    EXPECT_NEAR(h.t, 4.0f, 2e-3f);
    EXPECT_TRUE(h.front);
    libtrace::SurfacePoint s = scene.surface(r, h);
    EXPECT_GT(glm::dot(s.normal, glm::vec3(0, 0, -1)), 0.999f);
    EXPECT_FALSE(scene.firstHit(ray({0.0f, 2.0f, -5.0f}, {0, 0, 1}), h));
}

TEST(Trace, MergeKeepsOppositeFacingsAtOneSpot) {
    // Two coincident opposite faces (a two-sided card) are two crossings, ordered front first.
    std::vector<Hit> hits(4);
    hits[0].t = 0.5f;
    hits[0].front = false;
    hits[1].t = 0.5f + 1e-7f;
    hits[1].front = true;
    hits[2].t = 0.5f + 2e-7f;
    hits[2].front = false;  // same crossing as hits[0], other triangle of the edge
    hits[3].t = 0.5f;
    hits[3].front = true;  // same crossing as hits[1]
    libtrace::sortAndMergeHits(hits, 1e-5f);
    ASSERT_EQ(hits.size(), 2u);
    EXPECT_TRUE(hits[0].front);
    EXPECT_FALSE(hits[1].front);
}
