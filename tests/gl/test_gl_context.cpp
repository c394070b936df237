// The two ways to a GL context (libpreview/gl_context.h): OSMesa and EGL without a surface. On this
// project's machines both are Mesa's llvmpipe, so they must draw the same pictures byte for byte; the
// choice (--gl, IMPOSTOR_GL) and its refusals are checked here too.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "analytic.h"
#include "baked.h"
#include "libbake/error.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/mesh_renderer.h"
#include "libpreview/scene.h"
#include "libtrace/camera.h"

using libpreview::GlApi;

namespace {

struct Drawn {
    libpreview::PreviewFrame impostor, crowd, mesh;
    std::string renderer;
};

// A torus's impostor from an oblique view, a crowd of 50 (occlusion culling and the far march run) and its
// triangles, through a context made the way asked for.
Drawn drawTorus(GlApi api, const Baked& b) {
    libpreview::GlContext gl(16, 16, api);
    EXPECT_EQ(gl.api(), api);
    Drawn d;
    d.renderer = gl.renderer();
    libpreview::ImpostorRenderer renderer(b.dir.string());
    auto camera = [](const glm::dvec3& at, double az, double el, double dist) {
        libtrace::Camera c = libtrace::Camera::orbit(at, az, el, dist);
        c.width = 160;
        c.height = 120;
        return c;
    };
    const libtrace::Camera cam = camera(renderer.center(), 30.0, 25.0, 3.0 * renderer.radius());
    libpreview::RenderOptions ro;
    ro.filter = libpreview::defaultFilter(ro.lighting.mode, int(renderer.atlas().bakes.size()));
    d.impostor = renderer.render(cam, {libpreview::Instance{}}, ro);
    double extent = 0.0;
    const auto many = libpreview::scatterInstances(50, 7, renderer.center(), renderer.radius(), extent);
    const libtrace::Camera far = camera(renderer.center(), 10.0, 60.0, 3.0 * extent);
    d.crowd = renderer.render(far, many, ro);
    libpreview::MeshRenderer mesh(b.mesh, renderer.center());
    d.mesh = mesh.render(cam, {libpreview::Instance{}}, ro);
    return d;
}

size_t covered(const libpreview::PreviewFrame& f) {
    size_t n = 0;
    for (uint8_t c : f.frame.covered) n += c;
    return n;
}

}  // namespace

TEST(GlContext, EglAndOsMesaDrawTheSamePictures) {
    auto b = bakeTo(analytic::torus(glm::dvec3(0.0), 1.0, 0.35, 48, 24), 96, "gl-ways");
    const Drawn o = drawTorus(GlApi::OsMesa, *b);
    const Drawn e = drawTorus(GlApi::Egl, *b);
    std::printf("osmesa: %s\negl:    %s\n", o.renderer.c_str(), e.renderer.c_str());
    EXPECT_NE(o.renderer.find("OSMesa"), std::string::npos);
    EXPECT_NE(e.renderer.find("EGL"), std::string::npos);
    if (e.renderer.find("llvmpipe") == std::string::npos)
        GTEST_SKIP() << "EGL drew on another driver (" << e.renderer << "): pictures may differ in rounding";
    for (auto [a, c, what] : {std::tuple{&o.impostor, &e.impostor, "impostor"}, std::tuple{&o.crowd, &e.crowd, "crowd"},
                              std::tuple{&o.mesh, &e.mesh, "triangles"}}) {
        EXPECT_GT(covered(*a), 1000u) << what;
        EXPECT_TRUE(a->rgba == c->rgba) << what << ": the colours differ";
        EXPECT_TRUE(a->depth == c->depth) << what << ": the depths differ";
        // The GL's own timer: positive, and within the wall time around the same draws (plus a margin for
        // the clocks' granularity).
        for (const libpreview::PreviewFrame* f : {a, c}) {
            EXPECT_GT(f->gpu_seconds, 0.0) << what;
            EXPECT_LE(f->gpu_seconds, f->seconds * 1.05 + 1e-3) << what;
        }
    }
}

TEST(GlContext, OneKindAtATime) {
    libpreview::GlContext first(16, 16, GlApi::OsMesa);
    try {
        libpreview::GlContext second(16, 16, GlApi::Egl);
        ADD_FAILURE() << "an EGL context opened beside an OSMesa one";
    } catch (const libbake::Error& e) {
        EXPECT_EQ(e.code(), libbake::ErrorCode::GlUnavailable);
        EXPECT_NE(std::string(e.what()).find("other kind"), std::string::npos) << e.what();
    }
    libpreview::GlContext same(16, 16, GlApi::OsMesa);  // the same kind twice is fine
    EXPECT_EQ(same.api(), GlApi::OsMesa);
}

TEST(GlContext, TheEnvironmentChoosesForAuto) {
    GlApi a = GlApi::OsMesa;
    EXPECT_TRUE(libpreview::parseGlApi("auto", a));
    EXPECT_EQ(a, GlApi::Auto);
    EXPECT_TRUE(libpreview::parseGlApi("egl", a));
    EXPECT_EQ(a, GlApi::Egl);
    EXPECT_FALSE(libpreview::parseGlApi("EGL ", a));
    for (GlApi want : {GlApi::Egl, GlApi::OsMesa}) {
        setenv("IMPOSTOR_GL", libpreview::glApiName(want), 1);
        libpreview::GlContext gl(16, 16);
        EXPECT_EQ(gl.api(), want);
    }
    setenv("IMPOSTOR_GL", "vulkan", 1);
    try {
        libpreview::GlContext gl(16, 16);
        ADD_FAILURE() << "IMPOSTOR_GL=vulkan accepted";
    } catch (const libbake::Error& e) {
        EXPECT_EQ(e.code(), libbake::ErrorCode::GlUnavailable);
        EXPECT_NE(std::string(e.what()).find("IMPOSTOR_GL=vulkan"), std::string::npos) << e.what();
    }
    unsetenv("IMPOSTOR_GL");
    // IMPOSTOR_EGL_DEVICE picks one GPU; where it is not there, or not a number, nothing stands in for it.
    for (const char* pick : {"200", "x", "-1"}) {
        setenv("IMPOSTOR_EGL_DEVICE", pick, 1);
        for (GlApi api : {GlApi::Egl, GlApi::Auto}) {
            try {
                libpreview::GlContext gl(16, 16, api);
                ADD_FAILURE() << "IMPOSTOR_EGL_DEVICE=" << pick << " accepted";
            } catch (const libbake::Error& e) {
                EXPECT_EQ(e.code(), libbake::ErrorCode::GlUnavailable);
                EXPECT_NE(std::string(e.what()).find(std::string("IMPOSTOR_EGL_DEVICE=") + pick), std::string::npos)
                    << e.what();
            }
        }
        libpreview::GlContext osmesa(16, 16, GlApi::OsMesa);  // OSMesa does not read it
    }
    unsetenv("IMPOSTOR_EGL_DEVICE");
    libpreview::GlContext gl(16, 16);  // auto: a GPU through EGL where there is one, else OSMesa
    EXPECT_TRUE(gl.api() == GlApi::Egl || gl.api() == GlApi::OsMesa);
    if (gl.renderer().find("llvmpipe") != std::string::npos) {
        EXPECT_EQ(gl.api(), GlApi::OsMesa);
    }
}
