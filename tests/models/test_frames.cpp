// Animated atlases: frames posed, tiled and verified; sequences equal static bakes; tiles stay in place.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "analytic.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/verify_atlas.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/error.h"
#include "libbake/frames.h"
#include "libbake/verify.h"
#include "models.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

fs::path tempDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("impostor-frames-" + std::to_string(getpid()) + "-" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

BakeResult bakeSet(const FrameSet& set, BakeSettings s) {
    return bakeFrames(set.first.mesh, int(set.times.size()), set.pose, set.times, s);
}

struct Worst {
    double iou = 1.0, p95 = 0.0, normal = 0.0;
};

// Bakes a clip, writes it, and verifies every frame against the posed mesh from the cube's 6 faces.
Worst verifyClip(const std::string& file, const std::string& clip, int frames, int res) {
    FrameRequest rq;
    rq.animation = clip;
    rq.frames = frames;
    FrameSet set = openGltfAnimation(modelPath(file), rq);
    BakeSettings s;
    s.resolution = res;
    BakeResult r = bakeSet(set, s);
    const fs::path dir = tempDir(fs::path(file).stem().string());
    SourceInfo src = describeSource(modelPath(file));
    src.clip = set.clip;
    writeAtlas((dir / "atlas").string(), r, s, src);
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer((dir / "atlas").string());
    EXPECT_EQ(renderer.atlas().frameCount(), frames);
    libpreview::VerifyOptions vo;
    vo.views = evenViews(6);
    vo.rig.width = vo.rig.height = 96;
    vo.render.filter = libpreview::defaultFilter(vo.render.lighting.mode, int(renderer.atlas().bakes.size()));
    Worst w;
    for (const ViewMetrics& m : libpreview::verifyAtlas(renderer, set, vo).views) {
        w.iou = std::min(w.iou, m.iou);
        w.p95 = std::max(w.p95, m.depth_error_p95);
        w.normal = std::max(w.normal, m.normal_error_median_deg);
    }
    fs::remove_all(dir);
    return w;
}

}  // namespace

TEST(Frames, FrameTimesLoopAndRate) {
    EXPECT_EQ(frameTimes(0.0, 1.0, 4, 0.0, true),
              (std::vector<double>{0.0, 0.25, 0.5, 0.75}));                                // [start, end)
    EXPECT_EQ(frameTimes(0.0, 1.0, 3, 0.0, false), (std::vector<double>{0.0, 0.5, 1.0}));  // both ends
    EXPECT_EQ(frameTimes(1.0, 2.0, 0, 4.0, true).size(), 4u);
    EXPECT_DOUBLE_EQ(frameTimes(1.0, 2.0, 0, 4.0, true)[3], 1.75);
    EXPECT_EQ(frameTimes(1.0, 2.0, 0, 4.0, false).size(), 5u);
    EXPECT_THROW(frameTimes(2.0, 1.0, 4, 0.0, true), Error);
    EXPECT_THROW(frameTimes(0.0, 1000.0, 0, 30.0, true), Error);  // 30000 frames
}

TEST(Frames, FoxWalksFrameByFrame) {
    REQUIRE_MODELS();
    Worst w = verifyClip("Fox.glb", "Walk", 6, 192);
    std::printf("Fox Walk, 6 frames x 6 views: IoU >= %.4f, depth p95 <= %.4f R, normal median <= %.2f deg\n",
                w.iou, w.p95, w.normal);
    // Low-poly (576 faceted triangles), legs a few texels thick at 192^2. Three axes (auto) see the facets
    // flat; their silhouettes and the legs at grazing views cost depth: measured IoU 0.942, depth p95
    // 0.047 R, normal 1.7 deg with the hierarchical march (linear at 64 steps: 0.947, 0.046 R, 1.8 deg;
    // one axis, --axes 1: 0.959, 0.022 R, 10.5 deg).
    EXPECT_GT(w.iou, 0.94);
    EXPECT_LT(w.p95, 0.05);
    EXPECT_LT(w.normal, 3.0);
}

TEST(Frames, FoxAllThreeClips) {
    REQUIRE_MODELS();
    for (const char* clip : {"Survey", "Run"}) {
        Worst w = verifyClip("Fox.glb", clip, 3, 160);
        std::printf(
            "Fox %s, 3 frames x 6 views: IoU >= %.4f, depth p95 <= %.4f R, normal median <= %.2f deg\n", clip,
            w.iou, w.p95, w.normal);
        // Measured with three axes and the hierarchical march: IoU 0.951 / 0.945, depth p95 0.017 / 0.055 R,
        // normal 1.7 / 3.3 deg (Survey / Run; the linear march at 64 steps: p95 0.015 / 0.051 R; one axis:
        // normal 12.4 / 16.5 deg, depth p95 below 0.04 R): faceted, 160^2, the legs at grazing views.
        EXPECT_GT(w.iou, 0.94) << clip;
        EXPECT_LT(w.p95, 0.06) << clip;
        EXPECT_LT(w.normal, 5.0) << clip;
    }
}

TEST(Frames, RiggedFigureFrameByFrame) {
    REQUIRE_MODELS();
    Worst w = verifyClip("RiggedFigure.glb", "0", 5, 192);
    std::printf(
        "RiggedFigure, 5 frames x 6 views: IoU >= %.4f, depth p95 <= %.4f R, normal median <= %.2f deg\n",
        w.iou, w.p95, w.normal);
    // Limbs a texel or two thick at 192^2 seen end-on: depth p95 measured 0.064 R, IoU 0.963, normals 17.
    EXPECT_GT(w.iou, 0.95);
    EXPECT_LT(w.p95, 0.08);
    EXPECT_LT(w.normal, 20.0);
}

TEST(Frames, SequenceFramesEqualStaticBakesOfEachFile) {
    // Four OBJ files: a torus tumbling about its centre (same topology, moving vertices).
    const fs::path dir = tempDir("sequence");
    libtrace::Mesh torus = analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 48, 16);
    for (int k = 0; k < 4; ++k) {
        std::ofstream f(dir / ("tumble_" + std::to_string(k) + ".obj"));
        const double a = 0.35 * k;
        for (const auto& p : torus.positions)
            f << "v " << p.x << " " << p.y * std::cos(a) - p.z * std::sin(a) << " "
              << p.y * std::sin(a) + p.z * std::cos(a) << "\n";
        for (const auto& t : torus.triangles)
            f << "f " << t.x + 1 << " " << t.y + 1 << " " << t.z + 1 << "\n";
    }
    FrameSet set = openMeshSequence((dir / "tumble_%d.obj").string(), {});
    ASSERT_EQ(set.times.size(), 4u);
    BakeSettings s;
    s.resolution = 64;
    BakeResult r = bakeSet(set, s);
    ASSERT_EQ(r.primary().frames.size(), 4u);
    for (int k = 0; k < 4; ++k) {
        BakeSettings one = s;
        one.sphere = r.volume.sphere;
        one.axis = int(r.volume.axis);
        one.layers = r.stack().layers;
        BakeResult single = bake(loadMesh(set.files[size_t(k)]).mesh, one);
        const LayerStack &a = r.primary().frames[size_t(k)], &b = single.stack();
        ASSERT_EQ(a.depth.size(), b.depth.size());
        double worst = 0.0;
        for (size_t i = 0; i < a.depth.size(); ++i)
            worst = std::max(worst, double(std::fabs(a.depth[i] - b.depth[i])));
        EXPECT_LT(worst, 1e-6) << "frame " << k;
        EXPECT_EQ(a.normal, b.normal) << "frame " << k;
    }
    // Refit and rebuild give the same layers.
    s.refit = false;
    BakeResult rebuilt = bakeSet(set, s);
    for (size_t k = 0; k < 4; ++k) EXPECT_EQ(rebuilt.primary().frames[k].depth, r.primary().frames[k].depth) << k;
    fs::remove_all(dir);
}

TEST(Frames, TilesHoldTheirFramesAndGuttersHoldNothing) {
    REQUIRE_MODELS();
    FrameRequest rq;
    rq.animation = "Run";
    rq.frames = 5;
    FrameSet set = openGltfAnimation(modelPath("Fox.glb"), rq);
    BakeSettings s;
    s.resolution = 48;
    s.gutter = 3;
    BakeResult r = bakeSet(set, s);
    const fs::path dir = tempDir("tiles");
    writeAtlas((dir / "atlas").string(), r, s, describeSource(modelPath("Fox.glb")));
    const Atlas typed = readAtlas((dir / "atlas").string());
    const nlohmann::json& m = typed.document;
    LayerStack atlas = readAtlasLayers(typed);
    const AtlasLayout l = layoutFrames(5, 48, 3);
    EXPECT_EQ(atlas.width, l.width());
    EXPECT_EQ(m["frames"]["list"].size(), 5u);
    std::vector<int> owner(size_t(atlas.width) * size_t(atlas.height), -1);
    for (int k = 0; k < 5; ++k) {
        const glm::ivec2 o = l.origin(k);
        EXPECT_EQ(m["frames"]["list"][size_t(k)]["tile"][0].get<int>(), o.x);
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 48; ++x) owner[size_t(o.y + y) * size_t(atlas.width) + size_t(o.x + x)] = k;
    }
    uint64_t foreign = 0, mismatched = 0;
    for (int layer = 0; layer < atlas.layers; ++layer)
        for (int y = 0; y < atlas.height; ++y)
            for (int x = 0; x < atlas.width; ++x) {
                const int k = owner[size_t(y) * size_t(atlas.width) + size_t(x)];
                const float d = atlas.depth[atlas.index(layer, x, y)];
                if (k < 0) {
                    foreign += d < 1.0f || atlas.normal[atlas.index(layer, x, y)] != 0;
                } else {
                    const glm::ivec2 o = l.origin(k);
                    const float want =
                        r.primary().frames[size_t(k)].depth[r.primary().frames[size_t(k)].index(layer, x - o.x, y - o.y)];
                    mismatched += std::fabs(d - want) > 1.0f / 65535.0f;
                }
            }
    EXPECT_EQ(foreign, 0u) << "texels outside every tile must hold nothing";
    EXPECT_EQ(mismatched, 0u);
    fs::remove_all(dir);
}
