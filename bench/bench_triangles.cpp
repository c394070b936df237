// Impostors against triangles: the same scene — N instances scattered with random orientation and scale
// (libpreview::scatterInstances, as `preview --instances`), one camera framing them all at 1024 x 768,
// the same opaque lighting — drawn as True Impostors (the atlas baked with the defaults, drawn with the
// default march and filter) and as the real mesh's indexed triangles, instanced (libpreview::MeshRenderer),
// for asteroids of about 10k, 100k and 1M triangles and N = 1, 100, 10 000, 250 000. Frame time is the
// GL driver's (llvmpipe here: a CPU rasteriser; compare rows with each other, not with a GPU), the
// median of three draws after a warm-up; a triangle draw whose estimate (from the measured triangle rate at
// the largest N drawn so far) exceeds the cap (BENCH_CAP_S, 30 s) is not drawn and the estimate is printed
// with "~". Both leave out the instances the impostors' instance culling leaves out (its time counted in
// both). The crossover: between the last N of the list where triangles draw faster and the first where
// impostors do.
// Usage: bench_triangles [N list, e.g. 1,100,10000,250000] [resolution (512)]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <type_traits>

#include "asteroid.h"
#include "bench_model.h"
#include "libpreview/gl_context.h"
#include "libpreview/mesh_renderer.h"
#include "libpreview/scene.h"

namespace {

std::vector<int> parseList(const char* text) {
    std::vector<int> out;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) out.push_back(std::atoi(item.c_str()));
    return out;
}

// The median of three draws after a warm-up; the triangles (`culled_like`) less the instances the impostors'
// culling leaves out (MeshRenderer::render with the impostors).
template <typename Renderer>
double medianMs(Renderer& r, const libtrace::Camera& cam, const std::vector<libpreview::Instance>& in,
                const libpreview::RenderOptions& o, const libpreview::ImpostorRenderer* culled_like = nullptr) {
    auto draw = [&] {
        if constexpr (std::is_same_v<Renderer, libpreview::MeshRenderer>)
            if (culled_like) return r.render(cam, in, o, *culled_like);
        return r.render(cam, in, o);
    };
    draw();  // warm-up
    std::vector<double> t;
    for (int k = 0; k < 3; ++k) t.push_back(draw().seconds);
    std::sort(t.begin(), t.end());
    return t[1] * 1e3;
}

}  // namespace

int main(int argc, char** argv) {
    const std::vector<int> counts = parseList(argc > 1 ? argv[1] : "1,100,10000,250000");
    const int res = argc > 2 ? std::atoi(argv[2]) : 512;
    const double cap_s = std::getenv("BENCH_CAP_S") ? std::atof(std::getenv("BENCH_CAP_S")) : 30.0;
    libpreview::GlContext gl(16, 16);
    std::printf("renderer: %s; 1024 x 768; triangle draws capped at %.0f s (estimates marked ~)\n\n",
                gl.renderer().c_str(), cap_s);
    std::printf("| mesh | triangles | atlas | N | left out (both) | impostors ms | triangles ms | triangles / impostors |\n"
                "|---|---|---|---|---|---|---|---|\n");
    for (int rings : {50, 158, 500}) {
        BenchModel model(lumpyAsteroid(rings, 7), "asteroid-" + std::to_string(rings), res, "auto", "triangles");
        libpreview::ImpostorRenderer impostors(model.dir.string());
        libpreview::MeshRenderer triangles(model.loaded.mesh, impostors.center());
        libpreview::RenderOptions o;
        o.filter = libpreview::defaultFilter(libtrace::ShadingMode::Opaque, model.axes);
        o.colour_only = true;  // both drawn as a game draws them: the colour and the depth

        double ns_per_triangle = 0.0;  // measured at the largest N drawn so far
        int crossover = -1, before = -1;  // the first N of the list where impostors win, and the one before
        for (int n : counts) {
            double extent = 0.0;
            const std::vector<libpreview::Instance> in =
                libpreview::scatterInstances(n, 1, impostors.center(), impostors.radius(), extent);
            libtrace::Camera cam =
                libtrace::Camera::orbit(n > 1 ? glm::dvec3(0.0) : impostors.center(), 30.0, 35.0, 3.0 * extent);
            cam.width = 1024;
            cam.height = 768;
            const double imp = medianMs(impostors, cam, in, o);
            // The triangles leave out the instances the impostors' culling leaves out (instance_culling: off
            // screen, or hidden behind nearer instances' balls, which lie inside the mesh's solid too), its time
            // counted: both drawn as an engine culling them alike.
            libpreview::PreviewFrame culling;  // (the count, for the estimate; each draw culls again)
            const size_t drawn = impostors.drawnInstances(cam, in, o, &culling).size();
            const double work = double(drawn) * double(triangles.triangles());
            double tri = 0.0;
            bool estimated = false;
            if (ns_per_triangle > 0.0 && work * ns_per_triangle * 1e-9 > cap_s) {
                tri = work * ns_per_triangle * 1e-6 + culling.cull_seconds * 1e3;
                estimated = true;
            } else {
                tri = medianMs(triangles, cam, in, o, &impostors);
                ns_per_triangle = (tri - culling.cull_seconds * 1e3) * 1e6 / std::max(work, 1.0);
            }
            if (crossover < 0 && imp < tri) crossover = n;
            if (crossover < 0) before = n;
            std::printf("| %s | %zu | %d² × %d axes | %d | %zu | %.1f | %s%.1f | %s%.2f |\n", model.name().c_str(),
                        triangles.triangles(), model.resolution, model.axes, n,
                        culling.culled_hidden + culling.culled_off_screen, imp, estimated ? "~" : "", tri,
                        estimated ? "~" : "", tri / imp);
            std::fflush(stdout);
        }
        const std::string where = crossover < 0    ? "none in the list"
                                  : before < 0     ? "at or below N = " + std::to_string(crossover)
                                                   : "between N = " + std::to_string(before) + " and " +
                                                         std::to_string(crossover);
        std::printf("| %s: crossover | | | %s | | | | |\n", model.name().c_str(), where.c_str());
    }
    return 0;
}
