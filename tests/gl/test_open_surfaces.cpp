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

// `mesh` baked at the defaults but `res` and `rule`, verified from `views` (empty: the 28 defaults) at 128².
Worst bakeAndVerify(const libtrace::Mesh& mesh, OpenSurfaces rule, int res,
                    const std::vector<ViewDirection>& views = {}) {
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
    vo.rig.width = vo.rig.height = 128;
    LoadedMesh lm;
    lm.mesh = mesh;
    Worst w;
    for (const ViewMetrics& m : libpreview::verifyAtlas(renderer, staticFrames(std::move(lm)), vo).views) {
        w.iou = std::min(w.iou, m.iou);
        w.p95 = std::max(w.p95, m.depth_error_p95);
    }
    fs::remove_all(dir);
    return w;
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
