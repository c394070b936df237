// The octahedral baseline the benchmarks compare with (bench/octahedral.h): its grid mapping is exact, and
// its pictures of a sphere match the real one where the technique is known to work (near its frames, from
// the hemisphere it covers), and miss where it is known not to (the hemi layout seen from below), so the
// comparison in the README is against a faithful peer, not a strawman.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analytic.h"
#include "libbake/error.h"
#include "libbake/frames.h"
#include "libpreview/gl_context.h"
#include "libpreview/verify_atlas.h"
#include "octahedral.h"

namespace {

using octahedral::Layout;

glm::dvec3 fromAngles(double az_deg, double el_deg) {
    const double az = glm::radians(az_deg), el = glm::radians(el_deg);
    return {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
}

struct Figures {
    double iou = 1.0, p95 = 0.0, normal = 0.0, albedo = 100.0;
};

// The sphere (radius 1 at the origin, a colour per octant would not survive the technique's blend any
// better than the real shapes', so one colour) baked at `grid` x `grid` frames in `atlas`^2, verified from
// `views` at 128^2; the worst figures.
Figures verifySphere(Layout layout, const std::vector<libbake::ViewDirection>& views, int grid = 16,
                     int atlas = 1024, double distance = 3.0, bool ortho = false) {
    libpreview::GlContext gl(64, 64);
    libbake::LoadedMesh lm;
    lm.mesh = analytic::sphere(glm::dvec3(0.0), 1.0, 6);
    octahedral::Settings s;
    s.grid = grid;
    s.atlas = atlas;
    s.layout = layout;
    const octahedral::Atlas a = octahedral::bake(lm.mesh, glm::dvec3(0.0), 1.0, s);
    octahedral::Renderer renderer(a);
    libpreview::VerifySubject subject;
    subject.name = "octahedral sphere";
    subject.radius = 1.0;
    subject.draw = [&renderer](const libtrace::Camera& cam, int, const libpreview::RenderOptions& ro) {
        return renderer.render(cam, {libpreview::Instance{}}, ro);
    };
    libpreview::VerifyOptions vo;
    vo.views = views;
    vo.rig.width = vo.rig.height = 128;
    vo.rig.distance = distance;
    vo.rig.ortho = ortho;
    Figures f;
    for (const libbake::ViewMetrics& m :
         libpreview::verifySubject(subject, libbake::staticFrames(std::move(lm)), vo).views) {
        f.iou = std::min(f.iou, m.iou);
        f.p95 = std::max(f.p95, m.depth_error_p95);
        f.normal = std::max(f.normal, m.normal_error_median_deg);
        f.albedo = std::min(f.albedo, m.albedo_psnr_db);
    }
    return f;
}

}  // namespace

TEST(Octahedral, GridMapsDirectionsBothWays) {
    for (Layout layout : {Layout::Full, Layout::Hemi})
        for (double el = -89.0; el <= 90.0; el += 7.0)
            for (double az = -180.0; az < 180.0; az += 11.0) {
                if (layout == Layout::Hemi && el < 0.0) continue;
                const glm::dvec3 d = fromAngles(az, el);
                const glm::dvec2 g = octahedral::encode(d, layout);
                EXPECT_LE(std::max(std::abs(g.x), std::abs(g.y)), 1.0 + 1e-12);
                EXPECT_LT(glm::length(octahedral::decode(g, layout) - d), 1e-12) << az << " " << el;
            }
    // The grid's landmarks: its centre looks down from straight above; the full layout's corners from
    // straight below, the hemi layout's corners along +-x and +-z (its border is the horizon).
    EXPECT_LT(glm::length(octahedral::decode({0, 0}, Layout::Full) - glm::dvec3(0, 1, 0)), 1e-12);
    EXPECT_LT(glm::length(octahedral::decode({1, -1}, Layout::Full) - glm::dvec3(0, -1, 0)), 1e-12);
    EXPECT_LT(glm::length(octahedral::decode({1, 1}, Layout::Hemi) - glm::dvec3(1, 0, 0)), 1e-12);
    EXPECT_LT(glm::length(octahedral::decode({1, -1}, Layout::Hemi) - glm::dvec3(0, 0, 1)), 1e-12);
    // Below the horizon the hemi layout answers with the horizon.
    const glm::dvec3 low = octahedral::decode(octahedral::encode(fromAngles(30.0, -40.0), Layout::Hemi), Layout::Hemi);
    EXPECT_LT(glm::length(low - fromAngles(30.0, 0.0)), 1e-12);
    // Vertex-centred frames: the first and last rows and columns lie on the grid's border.
    octahedral::Settings s;
    EXPECT_LT(glm::length(octahedral::frameDirection(15, 0, s) - glm::dvec3(0, -1, 0)), 1e-12);
}

TEST(Octahedral, AtlasBytesAndRefusals) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 3);
    octahedral::Settings s;
    s.grid = 4;
    s.atlas = 64;
    const octahedral::Atlas a = octahedral::bake(m, glm::dvec3(0.0), 1.0, s);
    EXPECT_EQ(a.frame_px, 16);
    EXPECT_EQ(a.bytes(), uint64_t(64 * 64 * 8));  // RGBA8 albedo + RGBA8 normal and depth
    // Frame (0, 0)'s centre texel sees the sphere, its corner texel does not (but holds dilated colour).
    EXPECT_EQ(a.albedo[(size_t(8) * 64 + 8) * 4 + 3], 255);
    EXPECT_EQ(a.albedo[3], 0);
    s.grid = 1;
    EXPECT_THROW(octahedral::bake(m, glm::dvec3(0.0), 1.0, s), libbake::Error);
}

// Seen along a frame's own direction (orthographic) the baseline is as exact as its 64-texel frames and
// 8-bit depth allow; between frames, each frame's plane is tilted against the view, its silhouette and
// heights are read at the wrong places, and the perspective camera at 3 R sees past the orthographic
// frames' rims: measured IoU 0.929, depth p95 0.32 R, normal 3.4 deg at worst over the default views (what
// the README's comparison reports as the technique's own error, not this implementation's).
TEST(Octahedral, SphereMatchesTheRealOneAtItsFramesAndRoughlyBetween) {
    octahedral::Settings st;
    const glm::dvec3 fd = octahedral::frameDirection(3, 5, st);
    const libbake::ViewDirection at{"frame (3, 5)", glm::degrees(std::atan2(fd.x, fd.z)), glm::degrees(std::asin(fd.y))};
    const Figures exact = verifySphere(Layout::Full, {at}, 16, 1024, 3.0, true);
    EXPECT_GT(exact.iou, 0.98);     // measured 0.988: the alpha edge within half a frame texel
    EXPECT_LT(exact.p95, 0.015);    // measured 0.0084: 8-bit heights are 0.0078 R apart
    EXPECT_LT(exact.normal, 1.0);   // measured 0.24
    EXPECT_GT(exact.albedo, 60.0);  // one colour, exactly
    const Figures f = verifySphere(Layout::Full, libbake::defaultViews());
    EXPECT_GT(f.iou, 0.9);
    EXPECT_LT(f.p95, 0.4);
    EXPECT_LT(f.normal, 5.0);
}

// The hemi layout holds the upper hemisphere only: from above and from the side it draws the sphere as
// the full layout does; from straight below all it has are the horizon's frames, whose planes the rays
// run along, and it draws nothing.
TEST(Octahedral, HemiLayoutFailsFromBelowOnly) {
    const Figures above = verifySphere(Layout::Hemi, {{"above", 30.0, 60.0}, {"side", 75.0, 5.0}});
    EXPECT_GT(above.iou, 0.9);  // measured 0.933, as the full layout between frames
    EXPECT_LT(above.normal, 5.0);
    const Figures below = verifySphere(Layout::Hemi, {{"below", 0.0, -90.0}});
    EXPECT_LT(below.iou, 0.5);  // measured 0.0 (from 60 degrees below: a sliver of the rim)
}
