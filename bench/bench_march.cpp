// The hierarchical march against the paper's linear one at the settings the model tests bound (64 linear
// + 8 bisection steps), at defaults otherwise: every shared model and generated shapes baked at r^2
// (default 256), verified from the 28 default views at 128^2 in one run. Per model and march: the worst
// view's IoU, depth p95, normal median and albedo PSNR, and the texture fetches per pixel (mean over the
// views; most in any pixel).
// Usage: bench_march [r (256)] [models...] (default: generated shapes and every shared model).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "analytic.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/frames.h"
#include "libbake/load_mesh.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/verify_atlas.h"

namespace fs = std::filesystem;

namespace {

struct Row {
    double iou = 1, p95 = 0, normal = 0, albedo = 100, fetches = 0;
    uint32_t most = 0;
};

Row verify(libpreview::ImpostorRenderer& renderer, const libbake::LoadedMesh& lm, libpreview::March march) {
    libpreview::VerifyOptions vo;
    vo.rig.width = vo.rig.height = 128;
    vo.render.march = march;
    vo.render.linear_steps = 64;
    vo.render.filter = libpreview::defaultFilter(vo.render.lighting.mode, int(renderer.atlas().bakes.size()));
    libbake::LoadedMesh copy = lm;
    Row row;
    const libpreview::VerifyResult v = libpreview::verifyAtlas(renderer, libbake::staticFrames(std::move(copy)), vo);
    for (const libbake::ViewMetrics& m : v.views) {
        row.iou = std::min(row.iou, m.iou);
        row.p95 = std::max(row.p95, m.depth_error_p95);
        row.normal = std::max(row.normal, m.normal_error_median_deg);
        row.albedo = std::min(row.albedo, m.albedo_psnr_db);
        row.fetches += m.fetches_mean / double(v.views.size());
        row.most = std::max(row.most, m.fetches_max);
    }
    return row;
}

void compare(const std::string& name, const libbake::LoadedMesh& lm, int res, const libbake::Sphere* sphere = nullptr) {
    libbake::BakeSettings s;
    s.resolution = res;
    if (sphere) s.sphere = *sphere;
    const libbake::BakeResult r = libbake::bake(lm.mesh, s);
    libbake::SourceInfo src;
    src.path = name;
    src.format = "bench";
    const fs::path dir = fs::temp_directory_path() / ("impostor-bench-march-" + std::to_string(getpid()));
    libbake::writeAtlas(dir.string(), r, s, src);
    {
        libpreview::GlContext gl(64, 64);
        libpreview::ImpostorRenderer renderer(dir.string());
        const Row lin = verify(renderer, lm, libpreview::March::Linear);
        const Row hier = verify(renderer, lm, libpreview::March::Hierarchical);
        auto mark = [](bool worse, double v, const char* fmt) {
            char b[64];
            std::snprintf(b, sizeof b, fmt, v);
            return worse ? "**" + std::string(b) + "**" : std::string(b);
        };
        std::printf("| %s | %zu | %.4f / %s | %.4f / %s | %.2f / %s | %.1f / %s | %.0f / %.0f (%u / %u) |\n",
                    name.c_str(), r.axes.size(), lin.iou, mark(hier.iou < lin.iou - 5e-4, hier.iou, "%.4f").c_str(),
                    lin.p95, mark(hier.p95 > lin.p95 + 5e-4, hier.p95, "%.4f").c_str(), lin.normal,
                    mark(hier.normal > lin.normal + 0.05, hier.normal, "%.2f").c_str(), lin.albedo,
                    mark(hier.albedo < lin.albedo - 0.1, hier.albedo, "%.1f").c_str(), lin.fetches, hier.fetches,
                    lin.most, hier.most);
        std::fflush(stdout);
    }
    fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
    const int res = argc > 1 ? std::atoi(argv[1]) : 256;
    std::vector<std::string> models;
    for (int k = 2; k < argc; ++k) models.push_back(argv[k]);
    std::printf("bench_march: baked at %d^2 (defaults), the worst of the 28 default views at 128^2, default filter; "
                "linear 64 + 8 / hierarchical (bold: hierarchical worse)\n\n", res);
    std::printf("| model | axes | IoU min | depth p95 max (R) | normal median max (deg) | albedo PSNR min (dB) "
                "| fetches per pixel, mean (most) |\n|---|---|---|---|---|---|---|\n");
    if (models.empty()) {
        libbake::LoadedMesh cube;
        cube.mesh = analytic::colouredCube(glm::dvec3(0.0), 1.0, 4);
        compare("six-colour cube", cube, res);
        libbake::LoadedMesh torus;
        torus.mesh = analytic::torus(glm::dvec3(0.0), 0.7, 0.15, 96, 48);
        compare("torus", torus, res);
        libbake::LoadedMesh thin;
        const double texel = 2.0 / (1.0 - 4.0 / res) / res;
        thin.mesh = analytic::thinParts(texel);
        libbake::Sphere sphere;
        sphere.radius = 1.0;
        compare("thin parts (rods 1 texel, boards 0.5 texel)", thin, res, &sphere);
        const std::string dir = IMPOSTOR_MODELS_DIR;
        for (const char* f : {"Box.glb", "Duck.glb", "bunny_closed.off", "bun_zipper.ply", "spot/spot_triangulated.obj",
                              "MorphPrimitivesTest/MorphPrimitivesTest.gltf", "FlightHelmet/FlightHelmet.gltf",
                              "kenney/grass-trees-tall.glb", "kenney/grass-small.glb", "AlphaBlendModeTest.glb",
                              "Fox.glb", "RiggedFigure.glb", "AnimatedMorphCube.glb", "BoxAnimated.glb"})
            if (fs::exists(dir + "/" + f)) models.push_back(dir + "/" + f);
    }
    for (const std::string& path : models) compare(fs::path(path).filename().string(), libbake::loadMesh(path), res);
    return 0;
}
