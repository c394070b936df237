// The filters a renderer computes over a layer stack at load time (libbake/layer_filters.h).
#include <gtest/gtest.h>

#include "libbake/layer_filters.h"

using namespace libbake;

TEST(LayerFilters, NormalMipLevelsAverageOnlyTheSurface) {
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

TEST(LayerFilters, SmoothFootprintsKeepSilhouettesStepsAndShellsSharp) {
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
