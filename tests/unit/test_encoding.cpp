// Encodings: measured round-trip error of each, and the sentinel that must never be reached.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "libbake/bake.h"
#include "libbake/encoding.h"

using namespace libbake;

TEST(Encoding, OctahedralRoundTripIsExactInFloatAndFineIn16Bit) {
    std::mt19937 rng(3);
    std::normal_distribution<float> g;
    double worst_float = 0.0, worst16 = 0.0, worst8 = 0.0;
    for (int i = 0; i < 100000; ++i) {
        glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
        glm::vec3 r = octDecode(octEncode(n));
        worst_float = std::max(worst_float, double(std::acos(std::min(1.0f, glm::dot(n, r)))));
        glm::vec2 e = octEncode(n) * 0.5f + 0.5f;
        glm::vec2 q(float(toUnorm16(e.x)) / 65535.0f, float(toUnorm16(e.y)) / 65535.0f);
        glm::vec3 r16 = octDecode(q * 2.0f - 1.0f);
        worst16 = std::max(worst16, double(std::acos(std::min(1.0f, glm::dot(n, r16)))));
        glm::vec3 x8(float(toUnorm8(n.x * 0.5f + 0.5f)), float(toUnorm8(n.y * 0.5f + 0.5f)),
                     float(toUnorm8(n.z * 0.5f + 0.5f)));
        glm::vec3 r8 = glm::normalize(x8 / 255.0f * 2.0f - 1.0f);
        worst8 = std::max(worst8, double(std::acos(std::min(1.0f, glm::dot(n, r8)))));
    }
    const double deg = 180.0 / 3.14159265358979;
    EXPECT_LT(worst_float * deg, 0.05);
    EXPECT_LT(worst16 * deg, 0.05);  // oct16: measured 0.040 degrees
    EXPECT_LT(worst8 * deg, 0.5);    // xyz8: measured 0.375 degrees
    EXPECT_GT(worst8, worst16);
    std::printf("worst angular error: float oct %.5f deg, oct16 %.4f deg, xyz8 %.4f deg\n", worst_float * deg,
                worst16 * deg, worst8 * deg);
}

TEST(Encoding, DepthQuantumBoundsTheRoundTripError) {
    for (DepthFormat f : {DepthFormat::U8, DepthFormat::U16, DepthFormat::F16, DepthFormat::F32}) {
        double worst = 0.0;
        for (int i = 0; i <= 100000; ++i) {
            float d = float(i) / 100000.0f;
            worst = std::max(worst, double(std::fabs(quantizeDepth(d, f) - d)));
        }
        EXPECT_LE(worst, depthQuantum(f) * 0.5 + 1e-7) << depthFormatName(f);
    }
}

TEST(Encoding, LayersBelowTheSentinelStayBelowIt) {
    // The baker clamps real layers to 1 - quantum: after storage they must still read as < 1.
    for (DepthFormat f : {DepthFormat::U8, DepthFormat::U16, DepthFormat::F16, DepthFormat::F32}) {
        float d = 1.0f - float(depthQuantum(f));
        EXPECT_LT(quantizeDepth(d, f), 1.0f) << depthFormatName(f);
    }
}

TEST(Encoding, SrgbRoundTrip) {
    for (int i = 0; i < 256; ++i) {
        float c = float(i) / 255.0f;
        EXPECT_EQ(toUnorm8(linearToSrgb(srgbToLinear(c))), i);
    }
}
