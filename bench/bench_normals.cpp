// The paper's crease study (section 4, Figure 7): refraction normals read off the surface give "blatant
// artifacts"; mipmapped normals average them away but leave a crease where a volume's layers meet. Each
// normal choice (nearest, the smooth filter; mip level 0-3) against closed forms, in one run: a glass
// sphere's exit directions, the opaque sphere's normals in the band where its entry and exit layers meet
// (the crease: true normal within 12 degrees of perpendicular to the bake axis) and elsewhere, a glass
// cube's exits (real creases: its edges), and a mirror torus against the reference tracer.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "analytic.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/verify.h"
#include "libtrace/reference_render.h"

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

double angleDeg(glm::dvec3 a, glm::dvec3 b) {
    return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)) * 180.0 / kPi;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

fs::path bakeTo(const libtrace::Mesh& mesh, const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("impostor-bench-normals-" + std::to_string(getpid()) + name);
    libbake::BakeSettings s;
    s.resolution = 256;
    s.axis = 2;  // z: the crease band is where the normal is perpendicular to z
    libbake::BakeResult r = libbake::bake(mesh, s);
    libbake::SourceInfo src;
    src.path = name;
    src.format = "generated";
    libbake::writeAtlas(dir.string(), r, s, src);
    return dir;
}

// The glass sphere's exit directions against the closed form (impact below 0.9 R), and the opaque
// sphere's normals split into the crease band (within 12 deg of perpendicular to z) and the rest.
struct SphereErrors {
    std::vector<double> exit_err, crease, rest;
};

SphereErrors sphereErrors(libpreview::ImpostorRenderer& rs, const libpreview::RenderOptions& ro,
                          const libpreview::RenderOptions& glass) {
    libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 30.0, 20.0, 3.0);
    cam.width = cam.height = 160;
    const libpreview::PreviewFrame g = rs.render(cam, {libpreview::Instance{}}, glass);
    libtrace::Camera side = libtrace::Camera::orbit(glm::dvec3(0.0), 90.0, 0.0, 3.0);
    side.width = side.height = 160;
    const libpreview::PreviewFrame op = rs.render(side, {libpreview::Instance{}}, ro);
    SphereErrors e;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const size_t i = size_t(y) * size_t(cam.width) + size_t(x);
            glm::dvec3 o, d;
            cam.pixelRay(x, y, o, d);
            const glm::dvec3 closest = o + d * glm::dot(-o, d);
            const double b = glm::length(closest);
            if (b < 0.9 && g.frame.covered[i]) {
                const double ti = std::asin(b), tt = std::asin(b / 1.5), dev = 2.0 * (ti - tt);
                const glm::dvec3 out = b > 0.0 ? closest / b : glm::dvec3(0.0);
                e.exit_err.push_back(angleDeg(glm::dvec3(g.frame.exit_dir[i]), std::cos(dev) * d - std::sin(dev) * out));
            }
            side.pixelRay(x, y, o, d);
            const double tc = glm::dot(-o, d), h2 = 1.0 - (glm::dot(o, o) - tc * tc);
            if (h2 <= 0.0 || !op.frame.covered[i]) continue;
            const glm::dvec3 n = glm::normalize(o + d * (tc - std::sqrt(h2)));
            (std::abs(n.z) < 0.2 ? e.crease : e.rest).push_back(angleDeg(glm::dvec3(op.frame.normal[i]), n));
        }
    return e;
}

// The glass cube's exits within 1 deg of the reference tracer's (exact on a box to 0.01 deg), as a share.
double cubeAgreement(libpreview::ImpostorRenderer& rc, const libtrace::Mesh& cube, const libpreview::RenderOptions& glass) {
    libtrace::Scene cube_scene(cube, libtrace::Placement{rc.center(), 1.0 / rc.radius(), {}});
    libtrace::Camera cc = libtrace::Camera::orbit(rc.center(), 20.0, 35.0, 3.0 * rc.radius());
    cc.width = cc.height = 160;
    const libtrace::GBuffer cref = libtrace::renderReference(cube_scene, cc, glass.lighting);
    const libpreview::PreviewFrame ci = rc.render(cc, {libpreview::Instance{}}, glass);
    size_t both = 0, close = 0;
    for (size_t i = 0; i < cref.size(); ++i) {
        if (!cref.covered[i] || !ci.frame.covered[i]) continue;
        ++both;
        close += angleDeg(glm::dvec3(cref.exit_dir[i]), glm::dvec3(ci.frame.exit_dir[i])) < 1.0;
    }
    return double(close) / double(std::max<size_t>(1, both));
}

}  // namespace

int main() {
    libpreview::GlContext gl(64, 64);
    const libtrace::Mesh sphere = analytic::sphere(glm::dvec3(0.0), 1.0, 5),
                         cube = analytic::cube(glm::dvec3(0.0), 1.0, 4),
                         torus = analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 128, 48);
    const fs::path sd = bakeTo(sphere, "sphere"), cd = bakeTo(cube, "cube"), td = bakeTo(torus, "torus");
    libpreview::ImpostorRenderer rs(sd.string()), rc(cd.string()), rt(td.string());
    libtrace::Scene torus_scene(torus, libtrace::Placement{rt.center(), 1.0 / rt.radius(), {}});
    std::printf("bench_normals: 256^2 bakes along z, 32 linear + 8 bisection steps, 160^2 views, %s\n\n",
                gl.renderer().c_str());
    std::printf(
        "| normals | glass sphere exit error median / p99 (deg) | exits > 5 deg off | sphere normal error "
        "median, crease band / elsewhere (deg) | glass cube exits within 1 deg | mirror torus colour PSNR "
        "(dB) "
        "|\n|---|---|---|---|---|---|\n");
    for (bool smooth : {false, true})
        for (int lod : {0, 1, 2, 3}) {
            libpreview::RenderOptions ro;
            ro.linear_steps = 32;
            ro.filter = smooth ? libpreview::TextureFilter::Smooth : libpreview::TextureFilter::Nearest;
            ro.normal_lod = float(lod);
            libpreview::RenderOptions glass = ro, mirror = ro;
            glass.lighting.mode = libtrace::ShadingMode::Translucent;
            mirror.lighting.mode = libtrace::ShadingMode::Reflective;
            SphereErrors e = sphereErrors(rs, ro, glass);
            size_t stray = 0;
            for (double x : e.exit_err) stray += x > 5.0;
            const double cube_close = cubeAgreement(rc, cube, glass);
            libtrace::Camera tc = libtrace::Camera::orbit(rt.center(), 30.0, 20.0, 3.0 * rt.radius());
            tc.width = tc.height = 160;
            const libbake::ViewMetrics tm =
                libbake::compareFrames(libtrace::renderReference(torus_scene, tc, mirror.lighting),
                                       rt.render(tc, {libpreview::Instance{}}, mirror).frame, rt.radius());
            std::printf("| %s, mip level %d | %.3f / %.2f | %.2f%% | %.2f / %.2f | %.1f%% | %.1f |\n",
                        smooth ? "smooth" : "nearest", lod, quantile(e.exit_err, 0.5), quantile(e.exit_err, 0.99),
                        100.0 * double(stray) / double(std::max<size_t>(1, e.exit_err.size())),
                        quantile(e.crease, 0.5), quantile(e.rest, 0.5), 100.0 * cube_close, tm.color_psnr_db);
            std::fflush(stdout);
        }
    for (const fs::path& d : {sd, cd, td}) fs::remove_all(d);
    return 0;
}
