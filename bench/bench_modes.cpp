// Frame time of each rendering mode against opaque, in the paper's two settings (800x600 with 20 linear
// steps, its ray-tracing setting; 1024x768 with 10 linear + 8 bisection steps, its ray-casting one),
// measured in one run, with each picture's error against the reference tracer's same optics. Frame time is
// llvmpipe's (a CPU rasteriser) unless the GL driver is a GPU's: compare rows with each other.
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

namespace {

struct Mode {
    const char* name;
    bool shadows, reflective, fresnel, translucent;
    bool nearest = false;  // instead of the smooth filter --filter auto picks for bouncing modes
    bool smooth = false;   // the smooth filter for opaque too
};

libpreview::RenderOptions options(const Mode& m, int linear, int binary) {
    libpreview::RenderOptions o;
    o.linear_steps = linear;
    o.binary_steps = binary;
    o.lighting.shadows = m.shadows;
    o.lighting.fresnel = m.fresnel;
    o.lighting.mode = m.translucent  ? libtrace::ShadingMode::Translucent
                      : m.reflective ? libtrace::ShadingMode::Reflective
                                     : libtrace::ShadingMode::Opaque;
    o.filter = m.nearest  ? libpreview::TextureFilter::Nearest
               : m.smooth ? libpreview::TextureFilter::Smooth
                          : libpreview::defaultFilter(o.lighting.mode);  // --filter auto, or not
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    const BenchModel model(argc, argv, "bench-modes");
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer(model.dir.string());
    libtrace::Scene scene(model.loaded.mesh,
                          libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
    std::printf("bench_modes: %s baked at %d^2 (%d layers), one view, %s\n\n", model.name().c_str(),
                model.resolution, model.layers, gl.renderer().c_str());
    const Mode modes[] = {{"opaque", false, false, false, false},
                          {"opaque, smooth filter", false, false, false, false, false, true},
                          {"opaque + shadows", true, false, false, false},
                          {"reflective", false, true, false, false},
                          {"reflective, nearest filter", false, true, false, false, true},
                          {"reflective + Fresnel", false, true, true, false},
                          {"translucent (IOR 1.5)", false, false, false, true},
                          {"translucent, nearest filter", false, false, false, true, true}};
    struct Setting {
        int w, h, linear, binary;
        const char* label;
    };
    for (const Setting& st :
         {Setting{800, 600, 20, 0, "800x600, 20 linear steps (the paper's ray tracing)"},
          Setting{1024, 768, 10, 8, "1024x768, 10 + 8 steps (the paper's ray casting)"}}) {
        libtrace::Camera cam =
            libtrace::Camera::orbit(renderer.center(), 30.0, 20.0, 2.6 * renderer.radius());
        cam.width = st.w;
        cam.height = st.h;
        std::printf(
            "%s\n\n| mode | frame ms | vs opaque | IoU | colour PSNR (dB) | picture PSNR (dB) |\n"
            "|---|---|---|---|---|---|\n",
            st.label);
        double opaque_ms = 0.0;
        for (const Mode& m : modes) {
            const libpreview::RenderOptions o = options(m, st.linear, st.binary);
            double ms = 0.0;
            const libpreview::PreviewFrame f = timedRender(renderer, cam, o, ms);
            if (opaque_ms == 0.0) opaque_ms = ms;
            const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, o.lighting);
            const libbake::ViewMetrics e = libbake::compareFrames(ref, f.frame, renderer.radius());
            std::printf("| %s | %.1f | %.2fx | %.4f | %.1f | %.1f |\n", m.name, ms, ms / opaque_ms, e.iou,
                        e.color_psnr_db, e.image_psnr_db);
            std::fflush(stdout);
        }
        std::printf("\n");
    }
    return 0;
}
