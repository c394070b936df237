// Animation samplers with exact answers: linear, step, cubic spline and rotation samplers built in the test.
#include <gtest/gtest.h>

#include <cmath>

#include "libbake/gltf_asset.h"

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
