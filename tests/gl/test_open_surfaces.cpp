// Open surfaces drawn (issue 25): pieces the mesh's topology finds open get a shell per crossing, closed
// ones enclose volume. A pot with a lid, as the Utah teapot has them, against the real mesh: seen from
// above, the ring between lid and rim must show the pot's inside. Each case is also baked by the old rule (crossings paired by the
// winding counter, open or not), which fills the pot from wall to wall, so the tests can fail.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "analytic.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/frames.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/verify_atlas.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

struct Worst {
    double iou = 1.0, p95 = 0.0;
};

// `mesh` baked at the defaults but `res` and `rule`, verified from `views` (empty: the 28 defaults) at
// `size`².
Worst bakeAndVerify(const libtrace::Mesh& mesh, OpenSurfaces rule, int res,
                    const std::vector<ViewDirection>& views = {}, int size = 128,
                    const libpreview::RenderOptions& ro = {}) {
    const fs::path dir = fs::temp_directory_path() / ("impostor-open-" + std::to_string(getpid()));
    BakeSettings s;
    s.resolution = res;
    s.open_surfaces = rule;
    SourceInfo src;
    src.path = "pot";
    src.format = "generated";
    fs::remove_all(dir);
    writeAtlas(dir.string(), bake(mesh, s), s, src);
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer(dir.string());
    libpreview::VerifyOptions vo;
    vo.views = views;
    vo.rig.width = vo.rig.height = size;
    vo.render = ro;
    LoadedMesh lm;
    lm.mesh = mesh;
    const WorstCase c = worstCase(libpreview::verifyAtlas(renderer, staticFrames(std::move(lm)), vo).views);
    fs::remove_all(dir);
    return {c.iou_min, c.depth_error_p95_max};
}

}  // namespace

TEST(OpenSurfaces, ThePotsInsideShowsThroughTheRingAroundItsLid) {
    // The lid (radius 0.3) sits in the rim (radius 0.4): from above, a ring 0.1 wide shows the bottom and
    // the inner wall, 0.7 below the rim. Filled from wall to wall, the ring reads as a closed top.
    const libtrace::Mesh pot = analytic::potWithLid(0.3, 0.0);
    const std::vector<ViewDirection> above{{"above", 0.0, 90.0}, {"just off above", 30.0, 89.99}};
    const Worst topology = bakeAndVerify(pot, OpenSurfaces::Topology, 256, above);
    const Worst rays = bakeAndVerify(pot, OpenSurfaces::Rays, 256, above);
    std::printf("pot from above, 256^2 bake, 128^2 views: depth p95 %.4f R by topology, %.4f R by rays; "
                "IoU %.4f / %.4f\n", topology.p95, rays.p95, topology.iou, rays.iou);
    EXPECT_LE(topology.p95, 0.05);  // the bound for the teapot from above
    EXPECT_GT(rays.p95, 0.3);       // what the old rule gives: the ring closed at the rim
    EXPECT_GE(topology.iou, 0.98);
    // Every default view: the walls are shells a texel thick now, and a view ray finds them all.
    const Worst all = bakeAndVerify(pot, OpenSurfaces::Topology, 256);
    std::printf("pot, 28 views: IoU min %.4f, depth p95 max %.4f R\n", all.iou, all.p95);
    EXPECT_GE(all.iou, 0.98);
    EXPECT_LE(all.p95, 0.05);
}

TEST(OpenSurfaces, SmallOnScreenTheShellsAreStillFound) {
    // Far away the renderer's level-of-detail shortcuts (blocks tested whole, the linear far march) step
    // over 1-texel shells; an atlas whose open pieces are shells walks to voxels instead. The pot at 16 and
    // 32 px, 28 views, against the same atlas drawn with the shortcuts (lod_on_shells), so the test can fail.
    const libtrace::Mesh pot = analytic::potWithLid(0.3, 0.0);
    libpreview::RenderOptions shortcuts;
    shortcuts.lod_on_shells = true;
    for (int size : {16, 32}) {
        const Worst exact = bakeAndVerify(pot, OpenSurfaces::Topology, 256, {}, size);
        const Worst fast = bakeAndVerify(pot, OpenSurfaces::Topology, 256, {}, size, shortcuts);
        std::printf("pot at %d px, 28 views: IoU min %.4f, depth p95 max %.4f R walking to voxels; %.4f, %.4f R "
                    "with the shortcuts\n", size, exact.iou, exact.p95, fast.iou, fast.p95);
        EXPECT_GE(exact.iou, 0.97);  // measured 0.987 at 16 px, 0.996 at 32
        EXPECT_LE(exact.p95, 0.05);
        EXPECT_GT(fast.p95 + (1.0 - fast.iou), exact.p95 + (1.0 - exact.iou));
    }
}
