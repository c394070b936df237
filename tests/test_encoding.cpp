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

TEST(Encoding, NormalMipLevelsAverageOnlyTheSurface) {
    // 4 x 4, one layer: the left half faces +x, the right half +z, the top-right quarter has no surface.
    libbake::LayerStack st;
    st.resolution = st.width = st.height = 4;
    st.layers = 1;
    st.depth.assign(16, 0.5f);
    st.normal.resize(16);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            glm::vec3 n = x < 2 ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
            if (x >= 2 && y >= 2) n = glm::vec3(0.0f);
            st.normal[size_t(y * 4 + x)] = libbake::packNormalOct16(n);
        }
    const auto mips = libbake::normalMipLevels(st, 6);
    ASSERT_EQ(mips.size(), 2u);  // 2 x 2, then 1 x 1
    ASSERT_EQ(mips[0].size(), 4u);
    auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-3f; };
    EXPECT_TRUE(near(mips[0][0], glm::vec3(1, 0, 0)));  // a uniform block stays exact
    EXPECT_TRUE(near(mips[0][1], glm::vec3(0, 0, 1)));
    EXPECT_TRUE(near(mips[0][2], glm::vec3(1, 0, 0)));
    EXPECT_TRUE(near(mips[0][3], glm::vec3(0.0f)));  // no surface stays none
    // Three surface blocks, two +x and one +z: the renormalised mean, not shortened by the empty one.
    EXPECT_TRUE(near(mips[1][0], glm::normalize(glm::vec3(2, 0, 1))));
}

TEST(Encoding, SmoothFootprintsKeepSilhouettesStepsAndShellsSharp) {
    // 8 x 8, two layers, resolution 8 (a texel is 1/8): a slab over the left 6 columns whose entry depth
    // tilts by 0.08 texel per column, one texel holding a shell 0.4 texel thick; then a 4-texel step.
    libbake::LayerStack st;
    st.resolution = st.width = st.height = 8;
    st.layers = 2;
    st.depth.assign(2 * 64, 1.0f);
    auto set = [&](int x, int y, float d0, float d1) {
        st.depth[st.index(0, x, y)] = d0;
        st.depth[st.index(1, x, y)] = d1;
    };
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 6; ++x) set(x, y, 0.1f + 0.01f * float(x), 0.9f);  // solid, gently sloped
    set(1, 6, 0.40f, 0.45f);  // a thin interval (0.4 texel): a shell
    const std::vector<uint16_t> m = libbake::smoothFootprints(st, 2.0f, 2.5f);
    auto smooth = [&](int x, int y) { return (m[size_t(y * 8 + x)] & 1u) != 0; };
    EXPECT_TRUE(smooth(0, 0));   // four solid texels, depths within 0.01
    EXPECT_TRUE(smooth(6, 0));   // four empty texels: nothing to blend, nothing wrong
    EXPECT_FALSE(smooth(5, 0));  // the silhouette: solid beside empty
    EXPECT_FALSE(smooth(0, 5));  // touches the shell's footprint ...
    EXPECT_FALSE(smooth(1, 6));  // ... from every side
    EXPECT_TRUE(smooth(3, 5));
    // A step steeper than the spread: not blended.
    for (int x = 0; x < 6; ++x) set(x, 2, 0.1f + 0.5f, 0.9f);
    const std::vector<uint16_t> m2 = libbake::smoothFootprints(st, 2.0f, 2.5f);
    EXPECT_FALSE((m2[size_t(1 * 8 + 2)] & 1u) != 0);
    EXPECT_TRUE((m2[size_t(4 * 8 + 3)] & 1u) != 0);
}
