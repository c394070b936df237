// The translucent mode (the paper's Figure 6) against closed-form ray paths: a glass sphere's double
// refraction (exit direction, distance inside), an index of 1 that leaves the background untouched,
// Beer-Lambert absorption over a known chord, total internal reflection in a glass cube, grazing rays;
// both the impostor and the reference tracer are held to the closed form.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "analytic.h"
#include "baked.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/encoding.h"
#include "libbake/environment.h"
#include "libbake/verify.h"
#include "libtrace/reference_render.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The closed-form path of a ray through a sphere (centre c, radius R, index n): the exit direction turns
// by 2 (theta_i - theta_t) towards the centre, the chord inside is 2 R cos(theta_t).
struct SpherePath {
    bool hit = false;
    double b = 0.0;  // impact parameter / R
    glm::dvec3 exit{0.0};
    double inside = 0.0;
};

SpherePath spherePath(glm::dvec3 o, glm::dvec3 d, glm::dvec3 c, double R, double n) {
    SpherePath p;
    d = glm::normalize(d);
    const glm::dvec3 closest = o + d * glm::dot(c - o, d);
    const double b = glm::length(closest - c);
    if (b >= R) return p;
    p.hit = true;
    p.b = b / R;
    const double ti = std::asin(b / R), tt = std::asin(b / (R * n));
    const double dev = 2.0 * (ti - tt);
    const glm::dvec3 e = b > 0.0 ? (closest - c) / b : glm::dvec3(0.0);
    p.exit = std::cos(dev) * d - std::sin(dev) * e;
    p.inside = 2.0 * R * std::cos(tt);
    return p;
}

double angleDeg(glm::dvec3 a, glm::dvec3 b) {
    const double c = glm::dot(glm::normalize(a), glm::normalize(b));
    return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

libtrace::Camera orbitCam(glm::dvec3 c, double radius, double az, double el, int size) {
    libtrace::Camera cam = libtrace::Camera::orbit(c, az, el, 3.0 * radius);
    cam.width = cam.height = size;
    return cam;
}

class Translucent : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { gl = std::make_unique<libpreview::GlContext>(64, 64); }
    static void TearDownTestSuite() { gl.reset(); }
    static std::unique_ptr<libpreview::GlContext> gl;
};
std::unique_ptr<libpreview::GlContext> Translucent::gl;

libpreview::RenderOptions glass(float ior) {
    libpreview::RenderOptions ro;
    ro.linear_steps = 32;
    ro.lighting.mode = libtrace::ShadingMode::Translucent;
    ro.filter = libpreview::defaultFilter(ro.lighting.mode);  // what the CLI uses (--filter auto)
    ro.lighting.ior = ior;
    return ro;
}

}  // namespace

TEST_F(Translucent, GlassSphereDoubleRefractionMatchesTheClosedForm) {
    // Figure 6: IOR 1.5, rays through known points of the sphere from the side, straight down and
    // straight up; each pixel's exit direction and distance inside against the closed-form path.
    auto b = bakeTo(analytic::sphere(glm::dvec3(0.0), 1.0, 5), 256, "glass-sphere");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    libtrace::Scene scene(b->mesh, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), {}});
    const libpreview::RenderOptions ro = glass(1.5f);
    for (const auto& [name, az, el] : {std::tuple<const char*, double, double>{"side", 30.0, 20.0},
                                       {"down", 0.0, 90.0},
                                       {"up", 0.0, -90.0}}) {
        libtrace::Camera cam = orbitCam(glm::dvec3(0.0), 1.0, az, el, 128);
        libtrace::GBuffer ref = libtrace::renderReference(scene, cam, ro.lighting);
        libpreview::PreviewFrame imp = renderer.render(cam, {libpreview::Instance{}}, ro);
        std::vector<double> imp_dir, ref_dir, imp_len, ref_len;
        size_t hits = 0, imp_covered = 0;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                glm::dvec3 o, d;
                cam.pixelRay(x, y, o, d);
                const size_t i = size_t(y) * size_t(cam.width) + size_t(x);
                const SpherePath p = spherePath(o, d, glm::dvec3(0.0), 1.0, 1.5);
                if (!p.hit || p.b > 0.9) continue;  // the rim: tessellation and a 1-texel silhouette
                ++hits;
                ASSERT_TRUE(ref.covered[i]) << name << " pixel " << x << "," << y;
                ref_dir.push_back(angleDeg(ref.exit_dir[i], p.exit));
                ref_len.push_back(std::abs(ref.inside[i] - p.inside));
                if (!imp.frame.covered[i]) continue;
                ++imp_covered;
                imp_dir.push_back(angleDeg(imp.frame.exit_dir[i], p.exit));
                imp_len.push_back(std::abs(imp.frame.inside[i] - p.inside));
            }
        std::printf(
            "glass sphere %-4s (%zu pixels, b <= 0.9 R): exit direction error median / p90 / p99: reference "
            "%.3f / %.3f / %.3f deg, impostor %.3f / %.3f / %.3f deg; distance inside error median / p90: "
            "reference %.4f / %.4f R, impostor %.4f / %.4f R\n",
            name, hits, quantile(ref_dir, 0.5), quantile(ref_dir, 0.9), quantile(ref_dir, 0.99),
            quantile(imp_dir, 0.5), quantile(imp_dir, 0.9), quantile(imp_dir, 0.99), quantile(ref_len, 0.5),
            quantile(ref_len, 0.9), quantile(imp_len, 0.5), quantile(imp_len, 0.9));
        EXPECT_GT(hits, 8000u);
        EXPECT_EQ(imp_covered, hits) << name;
        // The reference traces the tessellated mesh (20 480 triangles, interpolated normals).
        EXPECT_LT(quantile(ref_dir, 0.9), 0.1) << name;
        EXPECT_LT(quantile(ref_len, 0.9), 0.002) << name;
        // The impostor: 256^2 atlas, 32 linear + 8 bisection steps, smooth layers. Measured: median
        // 0.009-0.013 deg, p90 0.02-0.08 deg, p99 0.04-0.34 deg (looking along the bake axis, rays that
        // cross texels where the filter falls back to nearest depths); distance inside median 0.0006 R.
        EXPECT_LT(quantile(imp_dir, 0.5), 0.1) << name;
        EXPECT_LT(quantile(imp_dir, 0.9), 0.5) << name;
        EXPECT_LT(quantile(imp_dir, 0.99), 1.0) << name;
        EXPECT_LT(quantile(imp_len, 0.5), 0.002) << name;
        EXPECT_LT(quantile(imp_len, 0.9), 0.01) << name;
    }
}

TEST_F(Translucent, IndexOneIsInvisibleAndAbsorptionFollowsBeerLambert) {
    // IOR 1: every ray passes straight, so the picture is the environment itself; with absorption sigma
    // the colour is the environment times exp(-sigma * chord), the chord 2 sqrt(R^2 - b^2).
    auto b = bakeTo(analytic::sphere(glm::dvec3(0.0), 1.0, 5), 256, "glass-clear");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    libtrace::Scene scene(b->mesh, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), {}});
    libpreview::RenderOptions ro = glass(1.0f);
    for (const auto& [az, el] : {std::pair{30.0, 20.0}, {0.0, 90.0}, {0.0, -90.0}}) {
        libtrace::Camera cam = orbitCam(glm::dvec3(0.0), 1.0, az, el, 96);
        ro.lighting.absorption = glm::vec3(0.0f);
        libpreview::PreviewFrame clear = renderer.render(cam, {libpreview::Instance{}}, ro);
        libtrace::GBuffer ref = libtrace::renderReference(scene, cam, ro.lighting);
        ro.lighting.absorption = glm::vec3(0.5f, 1.0f, 2.0f);
        libpreview::PreviewFrame tinted = renderer.render(cam, {libpreview::Instance{}}, ro);
        double worst_dir = 0.0, worst_ref_env = 0.0;
        size_t env_off = 0;  // pixels whose picture differs from the environment by more than 8-bit rounding
        std::vector<double> chord_err, ratio_err;
        size_t covered = 0;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                glm::dvec3 o, d;
                cam.pixelRay(x, y, o, d);
                const size_t i = size_t(y) * size_t(cam.width) + size_t(x);
                const glm::vec3 env = libtrace::environment(glm::vec3(d));
                // Everything, covered or not, shows the environment straight through (8-bit picture).
                // (The checker's edges are discontinuities: a direction off by float rounding may land in
                // the other cell, so a few pixels on them may differ.)
                bool off = false;
                for (int c = 0; c < 3; ++c) {
                    off = off || std::abs(linearToSrgb(clear.frame.color[i][c]) - linearToSrgb(env[c])) >
                                     1.5f / 255.0f;
                    worst_ref_env = std::max(worst_ref_env, double(std::abs(ref.color[i][c] - env[c])));
                }
                env_off += off;
                if (!clear.frame.covered[i]) continue;
                ++covered;
                worst_dir = std::max(worst_dir, angleDeg(clear.frame.exit_dir[i], d));
                const SpherePath p = spherePath(o, d, glm::dvec3(0.0), 1.0, 1.0);
                if (!p.hit || p.b > 0.95) continue;
                chord_err.push_back(std::abs(tinted.frame.inside[i] - p.inside));
                for (int c = 0; c < 3; ++c) {
                    const double expect = double(env[c]) * std::exp(-ro.lighting.absorption[c] * p.inside);
                    ratio_err.push_back(
                        std::abs(linearToSrgb(float(expect)) - linearToSrgb(tinted.frame.color[i][c])));
                }
            }
        std::printf(
            "IOR 1 (az %.0f, el %.0f): %zu pixels covered; exit direction off the view ray <= %.4f deg; "
            "picture "
            "pixels off the environment by more than 8-bit rounding: %zu of %d (impostor), reference within "
            "%.2e; absorption: chord error median / max %.4f / %.4f R, colour vs env * exp(-sigma d) median "
            "/ p95 %.4f / %.4f (sRGB)\n",
            az, el, covered, worst_dir, env_off, cam.width * cam.height, worst_ref_env,
            quantile(chord_err, 0.5), quantile(chord_err, 1.0), quantile(ratio_err, 0.5),
            quantile(ratio_err, 0.95));
        EXPECT_GT(covered, 4000u);
        EXPECT_LT(worst_dir, 0.01);
        // Measured 0-66 of 9216 (straight down looks at the nadir, where every checker cell meets).
        EXPECT_LT(double(env_off), 0.01 * cam.width * cam.height);
        EXPECT_LT(worst_ref_env, 1e-6);
        EXPECT_LT(quantile(chord_err, 0.5), 0.002);
        EXPECT_LT(quantile(chord_err, 1.0), 0.05);
        EXPECT_LT(quantile(ratio_err, 0.5), 1.0 / 255.0);
        EXPECT_LT(quantile(ratio_err, 0.95), 3.0 / 255.0);
    }
}

namespace {

// The closed-form path through the axis-aligned box [-h, h]^3 (index n): refraction or total internal
// reflection at each face, as many events as the light has until it leaves (a convex solid: once out,
// it stays out).
struct BoxPath {
    bool hit = false;
    glm::dvec3 exit{0.0};
    double inside = 0.0;
    int events = 0;
    bool tir = false;
    bool near_edge = false;  // some event within 0.02 h of an edge: the face is ambiguous there
};

BoxPath boxPath(glm::dvec3 o, glm::dvec3 d, double h, double n, int max_events) {
    BoxPath b;
    d = glm::normalize(d);
    double t0 = -1e30, t1 = 1e30;
    int axis = -1;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
            if (std::abs(o[k]) > h) return b;
            continue;
        }
        double ta = (-h - o[k]) / d[k], tb = (h - o[k]) / d[k];
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) t0 = ta, axis = k;
        t1 = std::min(t1, tb);
    }
    if (t0 > t1 || t1 < 0.0 || axis < 0) return b;
    b.hit = true;
    glm::dvec3 p = o + d * t0;
    glm::dvec3 normal(0.0);
    normal[axis] = p[axis] > 0.0 ? 1.0 : -1.0;
    bool inside = false;
    for (;;) {
        int far = 0;
        for (int k = 0; k < 3; ++k) far += std::abs(std::abs(p[k]) - h) < 0.02 * h;
        b.near_edge = b.near_edge || far >= 2;
        glm::dvec3 nf = glm::dot(normal, d) > 0.0 ? -normal : normal;
        glm::dvec3 r = glm::refract(d, nf, inside ? n : 1.0 / n);
        if (glm::dot(r, r) == 0.0) {
            r = glm::reflect(d, nf);
            b.tir = true;
        } else {
            inside = !inside;
        }
        d = glm::normalize(r);
        if (++b.events >= max_events || !inside) break;
        double t = 1e30;
        int hit_axis = 0;
        for (int k = 0; k < 3; ++k) {
            if (d[k] == 0.0) continue;
            const double tk = ((d[k] > 0.0 ? h : -h) - p[k]) / d[k];
            if (tk < t) t = tk, hit_axis = k;
        }
        p += d * t;
        b.inside += t;
        normal = glm::dvec3(0.0);
        normal[hit_axis] = d[hit_axis] > 0.0 ? 1.0 : -1.0;
    }
    b.exit = d;
    return b;
}

}  // namespace

TEST_F(Translucent, GlassCubeTotalInternalReflectionMatchesTheClosedForm) {
    // A glass cube (IOR 1.5, critical angle 41.8 deg) seen from above at an angle: rays that enter the
    // top and meet a side wall reflect totally, those entering a side meet the bottom beyond the critical
    // angle; each pixel's closed-form path (any number of events) against both renderers.
    auto b = bakeTo(analytic::cube(glm::dvec3(0.0), 1.0, 4), 256, "glass-cube");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    libtrace::Scene scene(b->mesh, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), {}});
    const libpreview::RenderOptions ro = glass(1.5f);
    for (const auto& [name, az, el] : {std::tuple<const char*, double, double>{"above", 20.0, 35.0},
                                       {"down", 10.0, 90.0},
                                       {"up", 10.0, -90.0}}) {
        libtrace::Camera cam = orbitCam(glm::dvec3(0.0), renderer.radius(), az, el, 128);
        libtrace::GBuffer ref = libtrace::renderReference(scene, cam, ro.lighting);
        libpreview::PreviewFrame imp = renderer.render(cam, {libpreview::Instance{}}, ro);
        size_t n = 0, tir = 0, ref_ok = 0, imp_ok = 0, tir_imp_ok = 0;
        std::vector<double> imp_len;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                glm::dvec3 o, d;
                cam.pixelRay(x, y, o, d);
                const size_t i = size_t(y) * size_t(cam.width) + size_t(x);
                const BoxPath p = boxPath(o, d, 1.0, 1.5, ro.lighting.max_bounces);
                if (!p.hit || p.near_edge) continue;
                ++n;
                tir += p.tir;
                ref_ok += ref.covered[i] && angleDeg(ref.exit_dir[i], p.exit) < 1.0;
                const bool ok = imp.frame.covered[i] && angleDeg(imp.frame.exit_dir[i], p.exit) < 1.0;
                imp_ok += ok;
                tir_imp_ok += ok && p.tir;
                if (imp.frame.covered[i]) imp_len.push_back(std::abs(imp.frame.inside[i] - p.inside));
            }
        std::printf(
            "glass cube %-5s: %zu pixels away from edges, %zu (%.0f%%) totally reflected inside; exit within "
            "1 "
            "deg of the closed form: reference %.1f%%, impostor %.1f%% (%.1f%% of the TIR ones); distance "
            "inside error median %.4f\n",
            name, n, tir, 100.0 * double(tir) / double(n), 100.0 * double(ref_ok) / double(n),
            100.0 * double(imp_ok) / double(n), tir ? 100.0 * double(tir_imp_ok) / double(tir) : 100.0,
            quantile(imp_len, 0.5));
        EXPECT_GT(n, 3000u);
        EXPECT_GT(double(tir), 0.2 * double(n)) << name;  // the case is really exercised
        EXPECT_GT(double(ref_ok), 0.99 * double(n)) << name;
        EXPECT_GT(double(imp_ok), 0.9 * double(n)) << name;
        EXPECT_GT(double(tir_imp_ok), 0.9 * double(tir)) << name;
    }
}

TEST_F(Translucent, GrazingRaysStayFiniteAndFollowTheClosedForm) {
    // Rays that graze the glass sphere (impact 0.95 R to the rim) turn the most (up to 2 (90 - 41.8) =
    // 96 deg) and are the most sensitive to the normal; none may produce NaN or lose its way entirely.
    auto b = bakeTo(analytic::sphere(glm::dvec3(0.0), 1.0, 5), 256, "glass-grazing");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    libtrace::Scene scene(b->mesh, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), {}});
    const libpreview::RenderOptions ro = glass(1.5f);
    libtrace::Camera cam = orbitCam(glm::dvec3(0.0), 1.0, 30.0, 20.0, 256);
    libtrace::GBuffer ref = libtrace::renderReference(scene, cam, ro.lighting);
    libpreview::PreviewFrame imp = renderer.render(cam, {libpreview::Instance{}}, ro);
    std::vector<double> ref_dir, imp_dir;
    size_t finite = 0, covered = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const size_t i = size_t(y) * size_t(cam.width) + size_t(x);
            if (imp.frame.covered[i]) {
                ++covered;
                const glm::vec3 e = imp.frame.exit_dir[i];
                const bool ok = std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z) &&
                                std::abs(glm::length(e) - 1.0f) < 1e-3f &&
                                std::isfinite(imp.frame.inside[i]) && imp.frame.inside[i] >= 0.0f &&
                                std::isfinite(imp.frame.color[i].x);
                finite += ok;
            }
            glm::dvec3 o, d;
            cam.pixelRay(x, y, o, d);
            const SpherePath p = spherePath(o, d, glm::dvec3(0.0), 1.0, 1.5);
            if (!p.hit || p.b < 0.95 || p.b > 0.995) continue;
            if (ref.covered[i]) ref_dir.push_back(angleDeg(ref.exit_dir[i], p.exit));
            if (imp.frame.covered[i]) imp_dir.push_back(angleDeg(imp.frame.exit_dir[i], p.exit));
        }
    std::printf(
        "grazing (0.95 R < b < 0.995 R, %zu pixels): exit direction error median / p90: reference %.2f / "
        "%.2f "
        "deg, impostor %.2f / %.2f deg; %zu of %zu covered pixels finite\n",
        ref_dir.size(), quantile(ref_dir, 0.5), quantile(ref_dir, 0.9), quantile(imp_dir, 0.5),
        quantile(imp_dir, 0.9), finite, covered);
    EXPECT_EQ(finite, covered);
    EXPECT_GT(ref_dir.size(), 1000u);
    EXPECT_LT(quantile(ref_dir, 0.5), 0.5);
    EXPECT_LT(quantile(ref_dir, 0.9), 2.0);
    EXPECT_LT(quantile(imp_dir, 0.5), 0.5);  // measured 0.09 deg
    EXPECT_LT(quantile(imp_dir, 0.9), 2.0);  // measured 0.27 deg
}

TEST_F(Translucent, EveryModeFromStraightUpAndDownAgreesWithTheReference) {
    // The vertical views, where the billboard basis degenerates in the paper's formulation: a torus
    // (holes, self-occlusion, self-reflection) in each mode, with self-shadowing on (which the translucent
    // mode, lighting nothing, ignores), against the
    // reference tracer.
    auto b = bakeTo(analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 128, 48), 256, "glass-modes");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    libtrace::Scene scene(b->mesh, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), {}});
    // Measured colour PSNR: opaque 27.0, reflective 31.3, translucent 20.6 dB: each bounce magnifies a
    // normal's error, and the checker floor's hard edges turn a small change of direction into a full
    // black-white difference.
    for (const auto& [mode, bound] :
         {std::pair<const char*, double>{"opaque", 25.0}, {"reflective", 28.0}, {"translucent", 18.5}}) {
        libpreview::RenderOptions ro;
        ro.linear_steps = 32;
        ro.lighting.shadows = true;
        ASSERT_TRUE(libtrace::parseShadingMode(mode, ro.lighting.mode));
        ro.filter = libpreview::defaultFilter(ro.lighting.mode);  // --filter auto
        double worst_color = 100.0, worst_image = 100.0, worst_iou = 1.0, worst_shadow = 1.0;
        size_t flagged = 0;  // pixels either renderer calls shadowed
        for (double el : {90.0, -90.0, 89.99, -89.99}) {
            libtrace::Camera cam = orbitCam(renderer.center(), renderer.radius(), 15.0, el, 128);
            libtrace::GBuffer ref = libtrace::renderReference(scene, cam, ro.lighting);
            libtrace::GBuffer imp = renderer.render(cam, {libpreview::Instance{}}, ro).frame;
            ViewMetrics m = compareFrames(ref, imp, renderer.radius());
            worst_color = std::min(worst_color, m.color_psnr_db);
            worst_image = std::min(worst_image, m.image_psnr_db);
            worst_iou = std::min(worst_iou, m.iou);
            worst_shadow = std::min(worst_shadow, m.shadow_agreement);
            for (size_t i = 0; i < ref.size(); ++i) flagged += ref.shadowed[i] + imp.shadowed[i];
        }
        std::printf(
            "%-11s straight up/down (and 0.01 deg off): IoU >= %.4f, colour PSNR >= %.1f dB (picture %.1f "
            "dB), "
            "shadow agreement >= %.4f\n",
            mode, worst_iou, worst_color, worst_image, worst_shadow);
        EXPECT_GT(worst_iou, 0.97) << mode;
        if (ro.lighting.mode == libtrace::ShadingMode::Translucent) {
            EXPECT_EQ(flagged, 0u) << "the translucent mode lights nothing, so shadows nothing";
        } else {
            EXPECT_GT(flagged, 0u) << mode << ": the views see shadows";
            EXPECT_GT(worst_shadow, 0.97) << mode;
        }
        EXPECT_GT(worst_color, bound) << mode;
    }
}

namespace {

void writeImage(const std::string& path, int w, int h, int c, OIIO::TypeDesc type, const void* px) {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open(path, OIIO::ImageSpec(w, h, c, type)));
    ASSERT_TRUE(out->write_image(type, px));
    out->close();
}

// The direction whose equirectangular coordinates are (u, v).
glm::vec3 directionAt(double u, double v) {
    const double phi = (u - 0.5) * 2.0 * kPi, theta = v * kPi;
    return glm::vec3(float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)),
                     float(-std::sin(theta) * std::cos(phi)));
}

}  // namespace

TEST_F(Translucent, EnvironmentImagesAreReadAndSampledAsBothRenderersAgree) {
    const fs::path dir = fs::temp_directory_path() / ("impostor-env-" + std::to_string(getpid()));
    fs::create_directories(dir);
    // A float image: linear as stored; each texel centre's direction samples exactly that texel.
    const int W = 64, H = 32;
    std::vector<float> px(size_t(W) * H * 3);
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            float* p = &px[(size_t(j) * W + size_t(i)) * 3];
            p[0] = 0.2f + 0.6f * float(i) / float(W - 1);
            p[1] = 0.9f - 0.7f * float(j) / float(H - 1);
            p[2] = 0.5f + 0.4f * float(std::sin(i * 0.3) * std::cos(j * 0.4));
        }
    writeImage((dir / "sky.exr").string(), W, H, 3, OIIO::TypeDesc::FLOAT, px.data());
    auto env = loadEnvironment((dir / "sky.exr").string());
    ASSERT_EQ(env->width, W);
    ASSERT_EQ(env->height, H);
    double worst = 0.0;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const glm::vec3 s = env->sample(directionAt((i + 0.5) / W, (j + 0.5) / H));
            for (int c = 0; c < 3; ++c)
                worst =
                    std::max(worst, double(std::abs(s[c] - px[(size_t(j) * W + size_t(i)) * 3 + size_t(c)])));
        }
    EXPECT_LT(worst, 1e-4) << "texel centres sample their own texel";
    // 8-bit images are sRGB: 128 reads as its linear value.
    std::vector<uint8_t> grey(4 * 2 * 3, 128);
    writeImage((dir / "grey.png").string(), 4, 2, 3, OIIO::TypeDesc::UINT8, grey.data());
    EXPECT_NEAR(loadEnvironment((dir / "grey.png").string())->texels[0].x, srgbToLinear(128.0f / 255.0f),
                1e-4);

    // Both renderers through the image: a mirror sphere and a glass one; the background is the image.
    auto b = bakeTo(analytic::sphere(glm::dvec3(0.0), 1.0, 5), 256, "glass-env");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    libtrace::Scene scene(b->mesh, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), {}});
    for (const char* mode : {"reflective", "translucent"}) {
        libpreview::RenderOptions ro = glass(1.5f);
        ASSERT_TRUE(libtrace::parseShadingMode(mode, ro.lighting.mode));
        ro.filter = libpreview::defaultFilter(ro.lighting.mode);  // --filter auto: smooth
        ro.lighting.environment_map = env;
        libtrace::Camera cam = orbitCam(glm::dvec3(0.0), 1.0, 30.0, 20.0, 128);
        libtrace::GBuffer ref = libtrace::renderReference(scene, cam, ro.lighting);
        libtrace::GBuffer imp = renderer.render(cam, {libpreview::Instance{}}, ro).frame;
        ViewMetrics m = compareFrames(ref, imp, 1.0);
        // The corner pixel misses the sphere: in the translucent mode it shows the image.
        glm::dvec3 o, d;
        cam.pixelRay(0, 0, o, d);
        if (ro.lighting.mode == libtrace::ShadingMode::Translucent) {
            EXPECT_NEAR(imp.color[0].y, env->sample(glm::vec3(d)).y, 0.01);
        }
        std::printf(
            "environment image, %s sphere: colour PSNR %.1f dB against the reference (picture %.1f dB)\n",
            mode, m.color_psnr_db, m.image_psnr_db);
        EXPECT_GT(m.color_psnr_db, 35.0) << mode;  // measured 57.7 (mirror), 46.3 dB (glass)
    }
    fs::remove_all(dir);
}
