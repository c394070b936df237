// The first trade users make: linear and bisection steps against frame time and accuracy, one view at
// 1024x768, measured in one run on the same machine. Frame time is llvmpipe's (a CPU rasteriser) unless
// the GL driver is a GPU's: compare rows with each other, not with a game's budget.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "bench_model.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/load_mesh.h"
#include "libbake/verify.h"
#include "libtrace/reference_render.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
    const BenchModel model(argc, argv, "bench-preview");
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer(model.dir.string());
    libtrace::Scene scene(model.loaded.mesh,
                          libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
    libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), 30.0, 20.0, 2.6 * renderer.radius());
    cam.width = 1024;
    cam.height = 768;
    const libtrace::Frame ref = libtrace::renderReference(scene, cam, libpreview::RenderOptions{}.lighting);
    std::printf("bench_preview: %s baked at %d^2 along %d axes (%d layers on the primary), one view at 1024x768, "
                "filter %s (--filter auto), %s\n\n",
                model.name().c_str(), model.resolution, model.axes, model.layers,
                libpreview::filterName(libpreview::defaultFilter(libtrace::ShadingMode::Opaque, model.axes)),
                gl.renderer().c_str());
    std::printf(
        "| linear steps | binary steps | frame ms | IoU | depth p95 (R) | normal median (deg) "
        "|\n|---|---|---|---|---|---|\n");
    for (int linear : {4, 8, 16, 32, 64})
        for (int binary : {0, 4, 8}) {
            libpreview::RenderOptions o;
            o.linear_steps = linear;
            o.binary_steps = binary;
            o.filter = libpreview::defaultFilter(o.lighting.mode, model.axes);
            double ms = 0.0;
            const libpreview::PreviewFrame f = timedRender(renderer, cam, o, ms);
            libbake::ViewMetrics m = libbake::compareFrames(ref, f.frame, renderer.radius());
            std::printf("| %d | %d | %.1f | %.4f | %.4f | %.2f |\n", linear, binary, ms, m.iou,
                        m.depth_error_p95, m.normal_error_median_deg);
            std::fflush(stdout);
        }
    return 0;
}
