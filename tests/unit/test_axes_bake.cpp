// Multi-axis bakes (a Layered Depth Cube) without GL: what `axes auto` chooses and why, over an animation's
// frames too, and how the axes setting is parsed from the command line and batch jobs.
#include <gtest/gtest.h>

#include <algorithm>

#include "analytic.h"
#include "libbake/bake.h"
#include "libbake/bake_options.h"
#include "libbake/batch.h"
#include "libbake/error.h"

using namespace libbake;

TEST(AxesBake, AutoAddsAnAxisOnlyWhereTheSurfaceNeedsIt) {
    // A flat square facing z: every normal is along z, one axis samples all of it at full density.
    BakeSettings s;
    s.resolution = 32;
    const BakeResult plate = bake(analytic::quad(glm::dvec3(0.0), 1.0), s);
    EXPECT_EQ(plate.axes.size(), 1u);
    EXPECT_EQ(plate.axes_choice.axes, std::vector<int>{2});
    EXPECT_NEAR(plate.axes_choice.low_share[1 << 2], 0.0, 1e-12);
    EXPECT_NEAR(plate.axes_choice.low_share[1 << 0], 1.0, 1e-12);  // x alone would see it edge-on

    // A cube: each axis alone, and each pair, sees some face edge-on, and that face is all a view across
    // it sees; three axes see every face straight on.
    const BakeResult cube = bake(analytic::cube(glm::dvec3(0.0), 1.0, 2), s);
    ASSERT_EQ(cube.axes.size(), 3u);
    const AxesChoice& c = cube.axes_choice;
    EXPECT_NEAR(c.area, 24.0, 1e-9);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(c.projected[a], 8.0, 1e-9) << a;  // two faces of 4
    for (int set = 1; set < 7; ++set) EXPECT_NEAR(c.low_share[set], 1.0, 1e-9) << set;
    EXPECT_NEAR(c.low_share[7], 0.0, 1e-12);

    // A sphere: one axis leaves its equator band, two the band between their poles; three nothing.
    const BakeResult ball = bake(analytic::sphere(glm::dvec3(0.0), 1.0, 4), s);
    EXPECT_EQ(ball.axes.size(), 3u);
    EXPECT_GT(ball.axes_choice.low_share[1 << 2], 0.3);
    EXPECT_TRUE(c.automatic);
    EXPECT_EQ(c.axes.front(), int(cube.volume.axis));

    // Asked for: a count takes the primary and the best others, a list exactly its axes in order.
    ASSERT_TRUE(parseAxes("2", s));
    EXPECT_EQ(bake(analytic::cube(glm::dvec3(0.0), 1.0, 2), s).axes.size(), 2u);
    ASSERT_TRUE(parseAxes("x,y", s));
    const BakeResult xy = bake(analytic::cube(glm::dvec3(0.0), 1.0, 2), s);
    EXPECT_EQ(xy.volume.axis, Axis::X);
    ASSERT_EQ(xy.axes.size(), 2u);
    EXPECT_EQ(xy.axes[1].axis, Axis::Y);
    EXPECT_EQ(xy.axes[1].frames.front().resolution, 32);
    // Every axis has its own layer count and statistics: the cube has 2 boundaries along each.
    EXPECT_EQ(xy.axes[1].frames.front().layers, 2);
    EXPECT_GT(xy.axes[1].stats.covered_texels, 0u);
}

TEST(AxesBake, AnAnimationIsJudgedOnEveryFrame) {
    // A square lying flat (facing y) that stands up (facing x) over the clip: its first frame needs one
    // axis, the clip two.
    libtrace::Mesh flat = analytic::quad(glm::dvec3(0.0), 1.0);
    for (auto& p : flat.positions) p = glm::dvec3(p.x, p.z, p.y);  // into the x-z plane
    flat.normals.assign(4, glm::vec3(0, 1, 0));
    const libtrace::Mesh rest = flat;
    auto pose = [&](int k, libtrace::Mesh& m) {
        const double a = 1.5707963267948966 * k / 3.0;  // 0 to 90 degrees about z
        for (size_t i = 0; i < m.positions.size(); ++i) {
            const glm::dvec3 p = rest.positions[i];
            m.positions[i] = glm::dvec3(p.x * std::cos(a) - p.y * std::sin(a), p.x * std::sin(a) + p.y * std::cos(a), p.z);
        }
    };
    BakeSettings s;
    s.resolution = 32;
    const BakeResult still = bake(flat, s);
    EXPECT_EQ(still.axes.size(), 1u);
    const BakeResult clip = bakeFrames(flat, 4, pose, {0.0, 0.1, 0.2, 0.3}, s);
    EXPECT_EQ(clip.axes_choice.frames_surveyed, 4);
    ASSERT_EQ(clip.axes.size(), 2u) << clip.axes_choice.reason;
    EXPECT_EQ(clip.axes[1].frames.size(), 4u);  // every frame along every axis
    // The primary axis too is judged on the clip: its trial bakes are summed over the frames, and the axis
    // that sees the square edge-on in its rest pose (x) sees it straight on at the end.
    ASSERT_EQ(clip.probes.size(), 3u);
    ASSERT_EQ(still.probes.size(), 3u);
    EXPECT_GT(clip.probes[0].covered_texels, still.probes[0].covered_texels);
    EXPECT_LT(still.probes[0].covered_texels, still.probes[1].covered_texels / 4);
}

TEST(AxesBake, AxesSettingsAreParsedAndChecked) {
    BakeSettings s;
    EXPECT_TRUE(parseAxes("auto", s));
    EXPECT_FALSE(s.axes_count.has_value());
    EXPECT_TRUE(parseAxes("3", s));
    EXPECT_EQ(s.axes_count, 3);
    EXPECT_TRUE(parseAxes("z,x", s));
    EXPECT_EQ(s.axes_list, (std::vector<int>{2, 0}));
    EXPECT_EQ(axesName(s), "z,x");
    for (const char* bad : {"", "0", "4", "w", "x,x", "x,,y", "x,y,z,x", "X", "x y", "1,2"})
        EXPECT_FALSE(parseAxes(bad, s)) << bad;
    ASSERT_TRUE(parseAxes("z,x", s));
    s.axis = 1;  // the primary must be the list's first
    EXPECT_THROW(validateSettings(s), Error);
    s.axis = 2;
    EXPECT_NO_THROW(validateSettings(s));
}

TEST(AxesBake, BatchJobsTakeAnAxesKey) {
    BatchEntry e;
    e.input = "a.obj";
    e.output = "a";
    BakeJob defaults;
    e.options = {{"axes", "x,z"}};
    EXPECT_EQ(batchJob(e, defaults, "out").settings.axes_list, (std::vector<int>{0, 2}));
    e.options = {{"axes", 2}};
    const BakeJob two = batchJob(e, defaults, "out");
    EXPECT_EQ(two.settings.axes_count, 2);
    EXPECT_TRUE(two.settings.axes_list.empty());
    e.options = {{"axes", "w"}};
    EXPECT_THROW(batchJob(e, defaults, "out"), Error);
}
