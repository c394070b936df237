// The march's trade: the paper's linear search (16, 64 and 128 steps, then 8 of bisection) against the
// hierarchical march (the default), on the shipped duck and on generated thin parts (rods one texel in
// radius, boards half a texel thick), one view at 1024 x 768 each, measured in one run on the same
// machine: frame time, texture fetches per pixel (mean over the pixels the impostor's quad covers, and the
// most), IoU, depth p95 and normal median against libtrace's reference. Frame time is llvmpipe's (a CPU
// rasteriser) unless the GL driver is a GPU's: compare rows with each other, not with a game's budget.
// Usage: bench_preview [mesh] [resolution (512)] [axes (auto)]; without a mesh, the duck and the thin parts.
// With BENCH_PICTURES=DIR in the environment each table's pictures are written there too, side by side
// (linear 16 + 8 | hierarchical).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "analytic.h"
#include "bench_model.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/load_mesh.h"
#include "libbake/pictures.h"
#include "libbake/verify.h"
#include "libtrace/reference_render.h"

namespace fs = std::filesystem;

namespace {

void table(const BenchModel& model, double elevation, const std::string& picture = "") {
    libpreview::ImpostorRenderer renderer(model.dir.string());
    libtrace::Scene scene(model.loaded.mesh,
                          libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
    libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), 30.0, elevation, 2.6 * renderer.radius());
    cam.width = 1024;
    cam.height = 768;
    const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, libpreview::RenderOptions{}.lighting);
    const libpreview::TextureFilter filter = libpreview::defaultFilter(libtrace::ShadingMode::Opaque, model.axes);
    std::printf("%s baked at %d^2 along %d axes (%d layers on the primary), view 30,%.0f, filter %s (auto)\n\n",
                model.name().c_str(), model.resolution, model.axes, model.layers, elevation,
                libpreview::filterName(filter));
    std::printf("| march | frame ms | fetches / pixel (mean, max) | IoU | depth p95 (R) | normal median (deg) |\n"
                "|---|---|---|---|---|---|\n");
    struct Setting {
        libpreview::March march;
        int linear;
    };
    const Setting settings[] = {{libpreview::March::Linear, 16},
                                {libpreview::March::Linear, 64},
                                {libpreview::March::Linear, 128},
                                {libpreview::March::Hierarchical, 16}};
    std::vector<uint8_t> pair(size_t(cam.width) * 2 * size_t(cam.height) * 3, 0);
    for (const Setting& st : settings) {
        libpreview::RenderOptions o;
        o.march = st.march;
        o.linear_steps = st.linear;
        o.filter = filter;
        double ms = 0.0;
        timedRender(renderer, cam, o, ms);  // timed without the counter (an atomic add per fragment)
        o.count_fetches = true;
        const libpreview::PreviewFrame f = renderer.render(cam, {libpreview::Instance{}}, o);
        double sum = 0.0;
        uint32_t most = 0;
        size_t pixels = 0;
        for (uint32_t n : f.fetches)
            if (n > 0) sum += n, most = std::max(most, n), ++pixels;
        const libbake::ViewMetrics m = libbake::compareFrames(ref, f.frame, renderer.radius());
        const std::string name = st.march == libpreview::March::Hierarchical
                                     ? std::string("hierarchical (default)")
                                     : "linear " + std::to_string(st.linear) + " + 8";
        const int slot = st.march == libpreview::March::Hierarchical ? 1 : st.linear == 16 ? 0 : -1;
        for (int y = 0; slot >= 0 && y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x)
                for (int c = 0; c < 3; ++c)
                    pair[(size_t(y) * size_t(2 * cam.width) + size_t(slot * cam.width + x)) * 3 + size_t(c)] =
                        f.rgba[(size_t(y) * size_t(cam.width) + size_t(x)) * 4 + size_t(c)];
        std::printf("| %s | %.1f | %.1f, %u | %.4f | %.4f | %.2f |\n", name.c_str(), ms,
                    pixels ? sum / double(pixels) : 0.0, most, m.iou, m.depth_error_p95, m.normal_error_median_deg);
        std::fflush(stdout);
    }
    std::printf("\n");
    const char* dir = std::getenv("BENCH_PICTURES");
    if (dir && !picture.empty())
        libbake::writePicture((fs::path(dir) / picture).string(), 2 * cam.width, cam.height, 3, pair);
}

}  // namespace

int main(int argc, char** argv) {
    libpreview::GlContext gl(64, 64);
    std::printf("bench_preview: %s\n\n", gl.renderer().c_str());
    if (argc > 1) {
        const BenchModel model(argc, argv, "bench-preview");
        table(model, 20.0);
        return 0;
    }
    table(BenchModel(argc, argv, "bench-preview"), 20.0, "march_duck.png");
    // Thin parts at 256^2 in the unit sphere: a texel is 2 / 256 / (1 - 2 padding texels) world units.
    const int res = 256;
    const double texel = 2.0 / (1.0 - 4.0 / res) / res;
    libbake::LoadedMesh thin;
    thin.mesh = analytic::thinParts(texel);
    libbake::Sphere sphere;
    sphere.radius = 1.0;
    const BenchModel parts(std::move(thin), "thin parts (4 rods 1 texel in radius, 3 boards 0.5 texel thick)",
                           res, "auto", "bench-preview", &sphere);
    table(parts, 20.0, "march_thin_parts.png");
    table(parts, 60.0);
    return 0;
}
