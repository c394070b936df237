// Pose evaluation with exact answers: samplers built in the test, and the shared SimpleSkin,
// AnimatedMorphCube and BoxAnimated at times on, between, before and after their keyframes.
#include <gtest/gtest.h>

#include <cmath>

#include "libbake/error.h"
#include "libbake/gltf_asset.h"
#include "models.h"

using namespace libbake;

TEST(Sampler, LinearStepAndClamping) {
    AnimationSampler s;
    s.times = {1.0f, 2.0f, 4.0f};
    s.values = {0.0f, 10.0f, 30.0f};
    s.components = 1;
    EXPECT_DOUBLE_EQ(sampleAnimation(s, 0.0, false)[0], 0.0);  // before the first key
    EXPECT_DOUBLE_EQ(sampleAnimation(s, 1.0, false)[0], 0.0);  // on a key
    EXPECT_DOUBLE_EQ(sampleAnimation(s, 1.5, false)[0], 5.0);  // between
    EXPECT_DOUBLE_EQ(sampleAnimation(s, 3.0, false)[0], 20.0);
    EXPECT_DOUBLE_EQ(sampleAnimation(s, 9.0, false)[0], 30.0);  // after the last
    s.interpolation = Interpolation::Step;
    EXPECT_DOUBLE_EQ(sampleAnimation(s, 1.99, false)[0], 0.0);
    EXPECT_DOUBLE_EQ(sampleAnimation(s, 2.0, false)[0], 10.0);
    EXPECT_DOUBLE_EQ(sampleAnimation(s, 3.9, false)[0], 10.0);
}

TEST(Sampler, CubicSplineUsesTheTangents) {
    // Keys (t=0, v=0) and (t=2, v=2): in-tangent, value, out-tangent per key.
    AnimationSampler s;
    s.interpolation = Interpolation::CubicSpline;
    s.times = {0.0f, 2.0f};
    s.components = 1;
    // Tangents 1 (per second) at both ends: the Hermite curve is the straight line v = t.
    s.values = {0.0f, 0.0f, 1.0f, 1.0f, 2.0f, 0.0f};
    for (double t : {0.0, 0.5, 1.0, 1.5, 2.0}) EXPECT_NEAR(sampleAnimation(s, t, false)[0], t, 1e-12) << t;
    // Zero tangents: smoothstep, 2 * (3u^2 - 2u^3).
    s.values = {0.0f, 0.0f, 0.0f, 0.0f, 2.0f, 0.0f};
    for (double u : {0.25, 0.5, 0.75})
        EXPECT_NEAR(sampleAnimation(s, 2.0 * u, false)[0], 2.0 * (3 * u * u - 2 * u * u * u), 1e-12);
    // The out-tangent of the last key and in-tangent of the first are never used.
    s.values = {99.0f, 0.0f, 0.0f, 0.0f, 2.0f, -99.0f};
    EXPECT_NEAR(sampleAnimation(s, 1.0, false)[0], 1.0, 1e-12);
}

TEST(Sampler, RotationTakesTheShortestArc) {
    AnimationSampler s;
    s.times = {0.0f, 1.0f};
    s.components = 4;
    const float h = float(std::sqrt(0.5));
    // Identity to 90 degrees about z, the second written as the negated (equivalent) quaternion.
    s.values = {0, 0, 0, 1, 0, 0, -h, -h};
    std::vector<double> q = sampleAnimation(s, 0.5, true);
    // 45 degrees about z: (0, 0, sin 22.5, cos 22.5) up to sign.
    double sign = q[3] < 0 ? -1.0 : 1.0;
    EXPECT_NEAR(sign * q[2], std::sin(M_PI / 8), 1e-7);  // keys are floats
    EXPECT_NEAR(sign * q[3], std::cos(M_PI / 8), 1e-7);
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12);
}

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
