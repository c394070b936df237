// Pose evaluation with exact answers: the shared SimpleSkin, AnimatedMorphCube and BoxAnimated at times on,
// between, before and after their keyframes.
#include <gtest/gtest.h>

#include <cmath>

#include "libbake/error.h"
#include "libbake/gltf_asset.h"
#include "models.h"

using namespace libbake;

TEST(Pose, SimpleSkinBendsItsTopJoint) {
    REQUIRE_MODELS();
    auto a = GltfAsset::open(modelPath("SimpleSkin.gltf"));
    ASSERT_EQ(a->clips().size(), 1u);
    EXPECT_NEAR(a->clips()[0].end, 5.5, 1e-6);
    // Joint 2 (at y = 1) rotates about z: 0 at t = 0, 90 degrees at t = 1 (keyframes of the file, exact:
    // (0, 0, .707, .707)); 45 at t = 0.5 and, by slerp, 22.5 at 0.25 (the file rounds those keys to three
    // decimals: 0.06 degrees). The top vertex (0.5, 2), skinned fully to it, turns about (0, 1).
    for (const auto& [t, angle] :
         {std::pair<double, double>{0.0, 0.0}, {1.0, 90.0}, {0.5, 45.0}, {0.25, 22.5}, {-1.0, 0.0}}) {
        const double tol = (t == 0.5 || t == 0.25) ? 2e-3 : 1e-5;
        Pose p = a->pose(0, t);
        LoadedMesh m = a->mesh(&p);
        const glm::dvec3 top = m.mesh.positions.back();
        const double r = glm::radians(angle);
        EXPECT_NEAR(top.x, 0.5 * std::cos(r) - 1.0 * std::sin(r), tol) << t;
        EXPECT_NEAR(top.y, 1.0 + 0.5 * std::sin(r) + 1.0 * std::cos(r), tol) << t;
        EXPECT_NEAR(m.mesh.positions.front().y, 0.0, 1e-9);  // the bottom row stays with joint 1
    }
    // After the last key (5.5 s) the pose holds the last key's value.
    Pose last = a->pose(0, 5.5), after = a->pose(0, 60.0);
    EXPECT_EQ(last.begin()->second.rotation, after.begin()->second.rotation);
}

TEST(Pose, AnimatedMorphCubeFollowsItsWeights) {
    REQUIRE_MODELS();
    auto a = GltfAsset::open(modelPath("AnimatedMorphCube.glb"));
    ASSERT_EQ(a->findClip("Square"), 0);
    LoadedMesh rest = a->mesh(nullptr);
    // Displacement of every vertex is linear in the weights: d(w) = w0 D0 + w1 D1. Recover D0 and D1 from
    // two poses, predict a third.
    auto at = [&](double t, std::vector<double>& w) {
        Pose p = a->pose(0, t);
        w = p.begin()->second.weights;
        return a->mesh(&p);
    };
    std::vector<double> w1, w2, w3;
    LoadedMesh m1 = at(1.0, w1), m2 = at(2.5, w2), m3 = at(3.3, w3);
    ASSERT_EQ(w1.size(), 2u);
    const double det = w1[0] * w2[1] - w1[1] * w2[0];
    ASSERT_GT(std::fabs(det), 1e-3);
    double moved = 0.0;
    for (size_t v = 0; v < rest.mesh.positions.size(); ++v) {
        glm::dvec3 d1 = m1.mesh.positions[v] - rest.mesh.positions[v],
                   d2 = m2.mesh.positions[v] - rest.mesh.positions[v];
        glm::dvec3 D0 = (d1 * w2[1] - d2 * w1[1]) / det, D1 = (d2 * w1[0] - d1 * w2[0]) / det;
        glm::dvec3 predicted = rest.mesh.positions[v] + D0 * w3[0] + D1 * w3[1];
        EXPECT_NEAR(glm::length(predicted - m3.mesh.positions[v]), 0.0, 1e-5);
        moved = std::max(moved, glm::length(m3.mesh.positions[v] - rest.mesh.positions[v]));
    }
    EXPECT_GT(moved, 0.1);
}

TEST(Pose, BoxAnimatedMovesItsInnerBox) {
    REQUIRE_MODELS();
    auto a = GltfAsset::open(modelPath("BoxAnimated.glb"));
    LoadedMesh rest = a->mesh(nullptr);
    // Node 0 translates along y (LINEAR): the translation at a time equals the sampled value, and the
    // inner box's vertices move by exactly that much relative to t = 0.
    Pose p0 = a->pose(0, 0.0), p1 = a->pose(0, 0.5);
    ASSERT_TRUE(p1.count(0) && p1[0].has_translation);
    const double dy = p1[0].translation.y - p0[0].translation.y;
    EXPECT_GT(dy, 0.5);
    LoadedMesh m0 = a->mesh(&p0), m1 = a->mesh(&p1);
    const glm::dvec3 last0 = m0.mesh.positions.back(), last1 = m1.mesh.positions.back();
    EXPECT_NEAR(last1.y - last0.y, dy, 1e-6);
    EXPECT_NEAR(last1.x, last0.x, 1e-9);
    EXPECT_EQ(m1.mesh.triangles, rest.mesh.triangles);  // topology never changes
}

TEST(Pose, UnknownClipListsTheClips) {
    REQUIRE_MODELS();
    auto a = GltfAsset::open(modelPath("Fox.glb"));
    ASSERT_EQ(a->clips().size(), 3u);
    EXPECT_EQ(a->findClip("Walk"), 1);
    EXPECT_EQ(a->findClip("2"), 2);
    try {
        a->findClip("Dance");
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::Usage);
        EXPECT_NE(std::string(e.what()).find("Survey"), std::string::npos) << e.what();
    }
}
