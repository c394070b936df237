// Multi-axis atlases against one axis at equal texture memory: every model baked along 3 axes at r^2 and
// along 1 axis at the resolution whose texture bytes (manifest `bytes.texture`) match, both verified
// from the 28 default views with the default march and filter in one run: worst-view IoU, depth p95, normal median,
// albedo PSNR, and the llvmpipe frame time of one 1024 x 768 view at equal steps.
// Usage: bench_axes [r (256)] [models...] (default: generated shapes and every shared model).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "analytic.h"
#include "bench_model.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/bake_options.h"
#include "libbake/frames.h"
#include "libbake/load_mesh.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/verify_atlas.h"

namespace fs = std::filesystem;

namespace {

struct Row {
    int resolution = 0, axes = 0;
    uint64_t bytes = 0;
    double iou = 1, p95 = 0, normal = 0, albedo = 100, ms = 0, ms_nearest = 0;
};

fs::path tmpDir(const std::string& tag) {
    return fs::temp_directory_path() / ("impostor-bench-axes-" + std::to_string(getpid()) + "-" + tag);
}

// Bakes with `axes` ("1" or "3") at `res`, verifies from the default views, times one view.
Row measure(const libbake::LoadedMesh& lm, const std::string& source, int res, const std::string& axes) {
    libbake::BakeSettings s;
    s.resolution = res;
    libbake::parseAxes(axes, s);
    const libbake::BakeResult r = libbake::bake(lm.mesh, s);
    libbake::SourceInfo src;
    src.path = source;
    src.format = "bench";
    const fs::path dir = tmpDir(axes);
    const nlohmann::json m = libbake::writeAtlas(dir.string(), r, s, src);
    Row row;
    row.resolution = res;
    row.axes = int(r.axes.size());
    row.bytes = m["bytes"]["texture"].get<uint64_t>();
    {
        libpreview::GlContext gl(64, 64);
        libpreview::ImpostorRenderer renderer(dir.string());
        libpreview::VerifyOptions vo;
        vo.rig.width = vo.rig.height = 160;
        // What users get: --filter auto (smooth on multi-axis atlases, nearest on one axis).
        vo.render.filter = libpreview::defaultFilter(vo.render.lighting.mode, row.axes);
        libbake::LoadedMesh copy = lm;
        const libpreview::VerifyResult v = libpreview::verifyAtlas(renderer, libbake::staticFrames(std::move(copy)), vo);
        for (const libbake::ViewMetrics& vm : v.views) {
            row.iou = std::min(row.iou, vm.iou);
            row.p95 = std::max(row.p95, vm.depth_error_p95);
            row.normal = std::max(row.normal, vm.normal_error_median_deg);
            row.albedo = std::min(row.albedo, vm.albedo_psnr_db);
        }
        libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), 30.0, 20.0, 2.6 * renderer.radius());
        cam.width = 1024;
        cam.height = 768;
        timedRender(renderer, cam, vo.render, row.ms);
        timedRender(renderer, cam, libpreview::RenderOptions{}, row.ms_nearest);
    }
    fs::remove_all(dir);
    return row;
}

void print(const std::string& name, const Row& r) {
    std::printf("| %s | %d | %d | %.2f | %.4f | %.4f | %.2f | %.1f | %.1f | %.1f |\n", name.c_str(), r.axes,
                r.resolution, double(r.bytes) / (1 << 20), r.iou, r.p95, r.normal, r.albedo, r.ms, r.ms_nearest);
    std::fflush(stdout);
}

// 1 axis at the resolution whose texture bytes match the 3-axis bake's (bytes grow with r^2 at a fixed
// layer count; one probe bake finds the count).
void compare(const std::string& name, const libbake::LoadedMesh& lm, int res) {
    const Row three = measure(lm, name, res, "3");
    const Row probe = measure(lm, name, res, "1");
    const int r1 = std::min(16384, int(std::lround(res * std::sqrt(double(three.bytes) / double(probe.bytes)))));
    const Row one = measure(lm, name, r1, "1");
    print(name, one);
    print(name, three);
}

}  // namespace

int main(int argc, char** argv) {
    const int res = argc > 1 ? std::atoi(argv[1]) : 256;
    std::vector<std::string> models;
    for (int k = 2; k < argc; ++k) models.push_back(argv[k]);
    std::printf("bench_axes: 3 axes at %d^2 against 1 axis at equal texture bytes; worst of the 28 default views "
                "at 160^2, the default march and filter; frame time of one 1024x768 view (default filter, and "
                "nearest)\n\n", res);
    std::printf("| model | axes | resolution | texture MiB | IoU min | depth p95 max (R) | normal median max (deg) "
                "| albedo PSNR min (dB) | frame ms | frame ms, nearest |\n|---|---|---|---|---|---|---|---|---|---|\n");
    if (models.empty()) {
        libbake::LoadedMesh cube;
        cube.mesh = analytic::colouredCube(glm::dvec3(0.0), 1.0, 4);
        compare("six-colour cube", cube, res);
        libbake::LoadedMesh rods;
        rods.mesh = analytic::cylinderY(glm::dvec3(0.0), 0.02, 0.9, 12);
        rods.mesh.appendGeometry(analytic::cylinderY(glm::dvec3(0.0, -0.9, 0.0), 0.9, 0.004, 48));
        compare("rod on a thin disc", rods, res);
        const std::string dir = IMPOSTOR_MODELS_DIR;
        for (const char* f : {"Box.glb", "BoxAnimated.glb", "Duck.glb", "Fox.glb", "bunny_closed.off",
                              "spot/spot_triangulated.obj", "FlightHelmet/FlightHelmet.gltf",
                              "kenney/grass-trees-tall.glb", "AlphaBlendModeTest.glb", "RiggedFigure.glb"})
            if (fs::exists(dir + "/" + f)) models.push_back(dir + "/" + f);
    }
    for (const std::string& path : models) compare(fs::path(path).filename().string(), libbake::loadMesh(path), res);
    return 0;
}
