// The preview renderer against the real mesh: closed-form shapes with tight bounds from every default
// view (straight up and down included), close and orthographic cameras, instances, reference pictures.
#include <OpenImageIO/imagebuf.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>

#include "analytic.h"
#include "baked.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/mesh_renderer.h"
#include "libpreview/scene.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/bake_options.h"
#include "libbake/frames.h"
#include "libbake/gpu_bytes.h"
#include "libbake/pictures.h"
#include "libbake/sparse_depth.h"
#include "libpreview/verify_atlas.h"
#include "libbake/verify.h"
#include "libtrace/reference_render.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

struct Worst {
    double iou = 1.0, depth_p95 = 0.0, normal_median = 0.0;
};

// `mesh` baked at 96^2 in the unit sphere's volume along `axes` (as --axes: "1", "3", "z", "auto").
std::unique_ptr<Baked> bakeUnit96(const libtrace::Mesh& mesh, const char* axes, const std::string& name) {
    BakeSettings s;
    s.resolution = 96;
    s.sphere = Sphere{glm::dvec3(0.0), 1.0};
    if (!parseAxes(axes, s)) throw std::invalid_argument(std::string("bad axes ") + axes);
    return bakeWith(mesh, s, name);
}

Worst verifyViews(const Baked& b, const std::vector<ViewDirection>& views, int size, double distance,
                  const libpreview::RenderOptions& ro = {}, bool ortho = false) {
    libpreview::ImpostorRenderer renderer(b.dir.string());
    libpreview::VerifyOptions vo;
    vo.views = views;
    vo.rig.width = vo.rig.height = size;
    vo.rig.distance = distance;
    vo.rig.ortho = ortho;  // covering 2.1 R
    vo.render = ro;
    Worst w;
    for (const ViewMetrics& m : libpreview::verifyAtlas(renderer, staticFrames(LoadedMesh{b.mesh}), vo).views) {
        EXPECT_GT(m.reference_pixels, 100u) << m.view.name;
        w.iou = std::min(w.iou, m.iou);
        w.depth_p95 = std::max(w.depth_p95, m.depth_error_p95);
        w.normal_median = std::max(w.normal_median, m.normal_error_median_deg);
    }
    return w;
}

// The mesh with `model` applied to its positions and normals (rotation and uniform scale).
libtrace::Mesh movedBy(libtrace::Mesh m, const glm::dmat4& model) {
    for (auto& p : m.positions) p = glm::dvec3(model * glm::dvec4(p, 1.0));
    for (auto& n : m.normals) n = glm::normalize(glm::vec3(glm::dmat3(model) * glm::dvec3(n)));
    return m;
}

class Preview : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { gl = std::make_unique<libpreview::GlContext>(64, 64); }
    static void TearDownTestSuite() { gl.reset(); }
    static std::unique_ptr<libpreview::GlContext> gl;
};
std::unique_ptr<libpreview::GlContext> Preview::gl;

}  // namespace

TEST_F(Preview, SphereMatchesFromEveryDefaultView) {
    auto b = bakeTo(analytic::sphere(glm::dvec3(0.3, -0.2, 0.1), 1.0, 4), 256, "sphere");
    Worst w = verifyViews(*b, defaultViews(), 128, 3.0);
    const double texel = 2.0 / 256.0;  // in units of R (the cube is about 2R across)
    EXPECT_GT(w.iou, 0.985);
    EXPECT_LT(w.depth_p95, 2.0 * texel);
    EXPECT_LT(w.normal_median, 2.0);
    std::printf("sphere, 28 views: IoU >= %.4f, depth p95 <= %.4f R, normal median <= %.2f deg\n", w.iou,
                w.depth_p95, w.normal_median);
}

// Rendered camera-relative (the eye at the origin, offsets taken out in double on the CPU): a sphere a
// million or a billion units from the origin draws as one at the origin (before: nothing from 1e6 on).
TEST_F(Preview, FarFromTheOriginDrawsAsAtTheOrigin) {
    Worst at_origin;
    for (double offset : {0.0, 1e6, 1e9}) {
        const glm::dvec3 where(offset, -0.5 * offset, 0.25 * offset);
        auto b = bakeTo(analytic::transformed(analytic::sphere(glm::dvec3(0.0), 1.0, 4), 1.0, where), 128,
                        "far-" + std::to_string(int(std::log10(std::max(offset, 1.0)))));
        const Worst w = verifyViews(*b, evenViews(6), 96, 3.0);
        std::printf("sphere at offset %.0e: IoU min %.4f, depth p95 max %.4f R, normal median max %.2f deg\n", offset,
                    w.iou, w.depth_p95, w.normal_median);
        if (offset == 0.0) at_origin = w;
        EXPECT_GE(w.iou, 0.99) << offset;
        EXPECT_NEAR(w.iou, at_origin.iou, 0.002) << offset;
        EXPECT_LE(w.depth_p95, at_origin.depth_p95 + 0.002) << offset;
        EXPECT_LE(w.normal_median, at_origin.normal_median + 0.2) << offset;
    }
}

TEST_F(Preview, TorusMatchesFromEveryDefaultView) {
    auto b = bakeTo(analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 128, 48), 256, "torus");
    libpreview::RenderOptions ro;
    ro.linear_steps = 32;  // the tube is a fifth of the diameter: 16 steps step over its rim from some views
    Worst w = verifyViews(*b, defaultViews(), 128, 3.0, ro);
    EXPECT_GT(w.iou, 0.97);
    EXPECT_LT(w.depth_p95, 0.03);
    EXPECT_LT(w.normal_median, 3.0);
    std::printf("torus, 28 views: IoU >= %.4f, depth p95 <= %.4f R, normal median <= %.2f deg\n", w.iou,
                w.depth_p95, w.normal_median);
}

TEST_F(Preview, CloseAndOrthographicCamerasCoverTheSilhouette) {
    auto b = bakeTo(analytic::sphere(glm::dvec3(0.0), 1.0, 4), 256, "close");
    // At 1.15 R the sphere fills most of a 40-degree view: a quad of only R would cut its rim.
    Worst close = verifyViews(*b, {{"close", 20.0, 10.0}, {"close top", 0.0, 90.0}}, 128, 1.15);
    EXPECT_GT(close.iou, 0.98);
    Worst ortho = verifyViews(*b, {{"ortho", 20.0, 10.0}, {"ortho down", 0.0, -90.0}}, 128, 3.0, {}, true);
    EXPECT_GT(ortho.iou, 0.98);
}

TEST_F(Preview, WrittenDepthIsNeverNearerThanTheQuad) {
    // The shader declares depth_greater (a GPU may test depth by the quad's before the shader runs), so no
    // depth it writes may be nearer than its quad's: the quad lies on the bounding sphere's front (or at the
    // near plane where the eye is inside or against the sphere). PreviewFrame::nearer_than_quad marks each
    // pixel where it is not: 0 over 200 directions (a Fibonacci sphere) at 3 R and at 1.3 R, from inside the
    // sphere, orthographic, and for instances scattered around the eye; a torus along three axes and the
    // thin parts along one. The coverage is held to the real mesh's too (the quad moved: nothing of the
    // silhouette may fall outside it): the worst IoU of the 200 views at 3 R, 64^2, is what the quad through
    // the sphere's centre gave before (measured then: 0.952 and 0.689, the thin parts' rods and boards a
    // texel thick at 96^2 being a pixel or less here; and 730 492 and 234 800 pixels nearer than that quad).
    const double texel = 2.0 / (1.0 - 4.0 / 96) / 96;
    const libtrace::Mesh shapes[] = {analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32), analytic::thinParts(texel)};
    const char* axes[] = {"3", "1"};
    for (int k = 0; k < 2; ++k) {
        const auto baked = bakeUnit96(shapes[k], axes[k], "quad-depth");
        libpreview::ImpostorRenderer renderer(baked->dir.string());
        const libtrace::Scene scene(shapes[k], libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
        size_t nearer = 0, covered = 0, views = 0;
        double worst_iou = 1.0;
        auto check = [&](const libtrace::Camera& cam, const std::vector<libpreview::Instance>& inst, bool reference) {
            const libpreview::PreviewFrame f = renderer.render(cam, inst, libpreview::RenderOptions{});
            for (size_t i = 0; i < f.nearer_than_quad.size(); ++i) nearer += f.nearer_than_quad[i], covered += f.frame.covered[i];
            ++views;
            if (!reference) return;
            const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, libpreview::RenderOptions{}.lighting);
            size_t both = 0, either = 0;
            for (size_t i = 0; i < ref.covered.size(); ++i)
                both += ref.covered[i] && f.frame.covered[i], either += ref.covered[i] || f.frame.covered[i];
            if (either > 0) worst_iou = std::min(worst_iou, double(both) / double(either));
        };
        for (int i = 0; i < 200; ++i) {
            // Fibonacci sphere: elevation from the height, azimuth by the golden angle.
            const double z = 1.0 - (i + 0.5) / 100.0, el = glm::degrees(std::asin(z)), az = std::fmod(i * 137.50776, 360.0);
            for (double dist : {3.0, 1.3}) {
                libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), az, el, dist * renderer.radius());
                cam.width = cam.height = 64;
                check(cam, {libpreview::Instance{}}, dist == 3.0);
            }
        }
        libtrace::Camera inside = libtrace::Camera::orbit(renderer.center(), 20, 10, 0.7 * renderer.radius());
        inside.width = inside.height = 64;
        inside.fov_deg = 90.0;
        check(inside, {libpreview::Instance{}}, true);
        libtrace::Camera ortho = libtrace::Camera::orbit(renderer.center(), 30, 20, 3.0 * renderer.radius());
        ortho.width = ortho.height = 64;
        ortho.ortho = true;
        ortho.ortho_height = 2.2 * renderer.radius();
        check(ortho, {libpreview::Instance{}}, true);
        // Instances all around an eye at the origin, some touching it.
        std::vector<libpreview::Instance> around;
        for (int j = 0; j < 40; ++j) {
            const double a = j * 2.399963, h = std::sin(j * 1.7) * 2.0, rr = 1.05 + 0.2 * j;
            around.push_back(libpreview::Instance{glm::translate(glm::dmat4(1.0), glm::dvec3(rr * std::cos(a), h, rr * std::sin(a))), 0});
        }
        libtrace::Camera crowd;
        crowd.eye = glm::dvec3(0.0);
        crowd.target = glm::dvec3(1.0, 0.0, 0.0);
        crowd.width = crowd.height = 96;
        crowd.fov_deg = 100.0;
        crowd.near_plane = 0.01;
        for (double turn : {0.0, 90.0, 180.0, 270.0}) {
            crowd.target = glm::dvec3(std::cos(glm::radians(turn)), 0.0, std::sin(glm::radians(turn)));
            check(crowd, around, false);
        }
        std::printf("%s: %zu views, %zu pixels covered, %zu with a depth nearer than the quad's; worst IoU against "
                    "the mesh %.3f\n", k == 0 ? "torus, 3 axes" : "thin parts, 1 axis", views, covered, nearer,
                    worst_iou);
        EXPECT_GT(covered, 100000u);
        EXPECT_EQ(nearer, 0u);
        EXPECT_GE(worst_iou, k == 0 ? 0.95 : 0.685);
    }
}

TEST_F(Preview, TheBoxProxyDrawsWhatTheSphereQuadDraws) {
    // The quad covers the frame's box's projection (manifest frames.list[].bounds) instead of the sphere's
    // square: the same pixels covered (a ray through a pixel the box's rectangle leaves out misses the box,
    // so everything in it), fewer fragments run. The thin parts (rods and boards, long and flat) from 60
    // directions, perspective at 3 R and 1.4 R and orthographic, and instances rotated and scaled; an atlas
    // whose manifest has no bounds draws the sphere's quad, byte for byte.
    const double texel = 2.0 / (1.0 - 4.0 / 96) / 96;
    const auto baked = bakeUnit96(analytic::thinParts(texel), "auto", "box-proxy");
    libpreview::ImpostorRenderer renderer(baked->dir.string());
    ASSERT_EQ(renderer.atlas().frame_bounds.size(), 1u);
    libpreview::RenderOptions box, sphere;
    box.count_fetches = sphere.count_fetches = true;
    sphere.proxy = libpreview::Proxy::Sphere;
    size_t covered = 0, differ = 0, lost = 0;
    uint64_t box_fragments = 0, sphere_fragments = 0;
    auto compare = [&](const libtrace::Camera& cam, const std::vector<libpreview::Instance>& inst) {
        const libpreview::PreviewFrame b = renderer.render(cam, inst, box), sp = renderer.render(cam, inst, sphere);
        for (size_t i = 0; i < b.frame.covered.size(); ++i) {
            covered += sp.frame.covered[i];
            differ += b.frame.covered[i] != sp.frame.covered[i];
            lost += sp.frame.covered[i] && !b.frame.covered[i];
            box_fragments += b.fragments[i];
            sphere_fragments += sp.fragments[i];
        }
    };
    for (int i = 0; i < 60; ++i) {
        const double z = 1.0 - (i + 0.5) / 30.0, el = glm::degrees(std::asin(z)), az = std::fmod(i * 137.50776, 360.0);
        for (double dist : {3.0, 1.4}) {
            libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), az, el, dist * renderer.radius());
            cam.width = cam.height = 64;
            compare(cam, {libpreview::Instance{}});
        }
        libtrace::Camera ortho = libtrace::Camera::orbit(renderer.center(), az, el, 3.0 * renderer.radius());
        ortho.width = ortho.height = 64;
        ortho.ortho = true;
        ortho.ortho_height = 2.2 * renderer.radius();
        compare(ortho, {libpreview::Instance{}});
    }
    std::vector<libpreview::Instance> turned;
    for (int j = 0; j < 12; ++j)
        turned.push_back(libpreview::Instance{glm::translate(glm::dmat4(1.0), glm::dvec3(j % 4 - 1.5, j / 4 - 1.0, 0.0) * 1.6) *
                                              glm::rotate(glm::dmat4(1.0), 0.7 * j, glm::normalize(glm::dvec3(1.0, j, 0.5))) *
                                              glm::scale(glm::dmat4(1.0), glm::dvec3(0.5 + 0.05 * j))});
    libtrace::Camera crowd = libtrace::Camera::orbit(glm::dvec3(0.0), 10.0, 5.0, 9.0);
    crowd.width = crowd.height = 256;
    compare(crowd, turned);
    std::printf("thin parts: %zu pixels covered, %zu differ between the box and the sphere quad (%zu covered by the sphere's only); fragments %llu "
                "against %llu (%.2f)\n",
                covered, differ, lost, (unsigned long long)box_fragments, (unsigned long long)sphere_fragments,
                double(box_fragments) / double(sphere_fragments));
    EXPECT_LE(double(differ), 1e-4 * double(covered));  // a pixel whose ray grazes an edge may round either way
    EXPECT_LT(double(box_fragments), 0.8 * double(sphere_fragments));

    // Without bounds (an atlas written before them): the sphere's quad.
    nlohmann::json m;
    std::ifstream(baked->dir / "manifest.json") >> m;
    for (auto& f : m["frames"]["list"]) f.erase("bounds");
    std::ofstream(baked->dir / "manifest.json") << m.dump(1);
    libpreview::ImpostorRenderer old(baked->dir.string());
    EXPECT_TRUE(old.atlas().frame_bounds.empty());
    libtrace::Camera cam = libtrace::Camera::orbit(old.center(), 30.0, 20.0, 3.0 * old.radius());
    cam.width = cam.height = 96;
    EXPECT_EQ(old.render(cam, {libpreview::Instance{}}, box).rgba, renderer.render(cam, {libpreview::Instance{}}, sphere).rgba);

    // Bounds too small (a hand-edited or hostile manifest: a point at the centre): the renderer widens them to
    // what the layers hold, so nothing is cut (the same pixels as the sphere's quad).
    for (auto& f : m["frames"]["list"]) f["bounds"] = {{"min", {0.0, 0.0, 0.0}}, {"max", {0.0, 0.0, 0.0}}};
    std::ofstream(baked->dir / "manifest.json") << m.dump(1);
    libpreview::ImpostorRenderer tiny(baked->dir.string());
    ASSERT_EQ(tiny.atlas().frame_bounds.size(), 1u);
    for (double az : {30.0, 120.0, 250.0}) {
        libtrace::Camera c2 = libtrace::Camera::orbit(tiny.center(), az, 20.0, 3.0 * tiny.radius());
        c2.width = c2.height = 96;
        const libpreview::PreviewFrame t = tiny.render(c2, {libpreview::Instance{}}, box);
        const libpreview::PreviewFrame q = renderer.render(c2, {libpreview::Instance{}}, sphere);
        size_t cut = 0;
        for (size_t i = 0; i < q.frame.covered.size(); ++i) cut += q.frame.covered[i] && !t.frame.covered[i];
        EXPECT_LE(cut, 1u) << az;  // a grazing ray may round the other way
    }
}

// Whether pixel i differs between two pictures of the same scene by more than the rounding of the rays'
// interpolation moves a hit (RenderOptions::quad_clip interpolates them from other vertices): its colour, its
// coverage, or its depth by more than 1e-4 of it (another surface; a ray's rounding moves its hit a few
// float steps, 7e-6 of it at most on the blobs).
bool roundsOtherWay(const libpreview::PreviewFrame& a, const libpreview::PreviewFrame& b, size_t i) {
    if (std::memcmp(&a.rgba[4 * i], &b.rgba[4 * i], 4) != 0 || a.frame.covered[i] != b.frame.covered[i]) return true;
    return a.frame.covered[i] && std::abs(a.depth[i] - b.depth[i]) > 1e-4 * std::abs(a.depth[i]);
}

TEST_F(Preview, OcclusionCullingLeavesThePictureAsItIs) {
    // The pre-pass draws each instance's occluder ball (inside its solid) and impostor fragments behind one
    // skip their march: the picture must be the one without it, byte for byte, at the defaults (the walk
    // near, the far variant's linear march below 16 px, whose balls shrink to its steps), with the exact
    // walk, with --march linear at 8 steps, reflective; crowds of tori (one axis and three) and of the thin
    // parts, large and tiny, and orthographic; and it must cull (fewer fetches) where instances hide each other.
    // The quads' clip rectangles (RenderOptions::quad_clip, on by default) move only rounding: compared with
    // a bound below, the rest with them off.
    const double texel = 2.0 / (1.0 - 4.0 / 96) / 96;
    const libtrace::Mesh shapes[] = {analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32), analytic::thinParts(texel),
                                     analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32)};
    const char* axes[] = {"3", "1", "1"};
    for (int k = 0; k < 3; ++k) {
        const auto baked = bakeUnit96(shapes[k], axes[k], "occlusion");
        libpreview::ImpostorRenderer renderer(baked->dir.string());
        // A crowd in a block, rotated and scaled, from near (instances a few hundred pixels) and far (a few).
        std::vector<libpreview::Instance> crowd;
        for (int j = 0; j < 300; ++j) {
            const glm::dvec3 at(std::fmod(j * 0.618034, 1.0) * 12.0 - 6.0, std::fmod(j * 0.414214, 1.0) * 3.0 - 1.5,
                                std::fmod(j * 0.732051, 1.0) * 12.0 - 6.0);
            crowd.push_back(libpreview::Instance{glm::translate(glm::dmat4(1.0), at) *
                                                 glm::rotate(glm::dmat4(1.0), 0.9 * j, glm::normalize(glm::dvec3(1.0, 0.3 * j, 0.5))) *
                                                 glm::scale(glm::dmat4(1.0), glm::dvec3(0.6 + 0.002 * j))});
        }
        uint64_t fetches_on = 0, fetches_off = 0, fragments_clipped = 0, fragments_whole = 0;
        size_t culled = 0, ortho_culled = 0, clip_differ = 0, clip_covered_differ = 0, covered = 0;
        for (double dist : {14.0, 120.0, -30.0}) {  // negative: orthographic, from 30
            libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 25.0, 12.0, std::abs(dist));
            cam.width = 256;
            cam.height = 192;
            cam.far_plane = 400.0;
            cam.ortho = dist < 0.0;
            cam.ortho_height = 16.0;
            libpreview::RenderOptions defaults, exact, linear, mirror;
            exact.lod_pixels = 0.0f;
            exact.lod_linear_pixels = 0.0f;
            linear.march = libpreview::March::Linear;
            linear.linear_steps = 8;
            mirror.lighting.mode = libtrace::ShadingMode::Reflective;
            for (libpreview::RenderOptions ro : {defaults, exact, linear, mirror}) {
                ro.count_fetches = true;
                libpreview::RenderOptions clipped = ro;
                ro.quad_clip = false;
                libpreview::RenderOptions off = ro, pass_only = ro;
                off.occlusion = false;
                pass_only.instance_culling = false;
                const libpreview::PreviewFrame a = renderer.render(cam, crowd, ro), b = renderer.render(cam, crowd, off),
                                               c = renderer.render(cam, crowd, pass_only);
                size_t differ = 0;
                for (size_t i = 0; i < a.rgba.size(); ++i) differ += a.rgba[i] != b.rgba[i];
                EXPECT_EQ(differ, 0u) << "shape " << k << " at " << dist << " march " << int(ro.march) << " lod "
                                      << ro.lod_pixels << " mode " << int(ro.lighting.mode);
                EXPECT_EQ(a.frame.covered, b.frame.covered);
                // The CPU's instance culling (on by default) against the pre-pass alone: the same picture and
                // depth (these tori's balls are small, so what it leaves out here is mostly off screen, and
                // all of it for the thin parts, which have no ball; OcclusionCullingUsesEachFramesBall's
                // blobs hide each other whole).
                EXPECT_EQ(a.rgba, c.rgba) << "shape " << k << " at " << dist;
                EXPECT_EQ(a.depth, c.depth) << "shape " << k << " at " << dist;
                EXPECT_EQ(c.culled_hidden + c.culled_off_screen, 0u);
                EXPECT_EQ(a.instances, crowd.size());
                culled += a.culled_hidden + a.culled_off_screen;
                if (dist < 0.0) ortho_culled += a.culled_hidden + a.culled_off_screen;
                for (size_t i = 0; i < a.fetches.size(); ++i) fetches_on += a.fetches[i], fetches_off += b.fetches[i];
                // Clipped: the same instances drawn, fewer fragments, the picture the same but for rays that
                // round the other way (each pixel's colour, coverage and depth compared).
                const libpreview::PreviewFrame q = renderer.render(cam, crowd, clipped);
                EXPECT_EQ(q.culled_hidden, a.culled_hidden);
                EXPECT_EQ(q.culled_off_screen, a.culled_off_screen);
                for (size_t i = 0; i < a.frame.covered.size(); ++i) {
                    covered += a.frame.covered[i];
                    clip_covered_differ += a.frame.covered[i] != q.frame.covered[i];
                    clip_differ += roundsOtherWay(a, q, i);
                    fragments_clipped += q.fragments[i];
                    fragments_whole += a.fragments[i];
                }
            }
        }
        std::printf("shape %d: quads clipped: fragments %llu against %llu (%.2f); %zu of %zu "
                    "covered pixels differ (%zu in coverage)\n", k, (unsigned long long)fragments_clipped, (unsigned long long)fragments_whole,
                    double(fragments_clipped) / double(fragments_whole), clip_differ, covered, clip_covered_differ);
        // A quad is clipped only where nearer balls hide a quarter of it or more: these tori hide little (a few
        // quads clipped, no pixel differs), and the thin parts have no ball, so nothing is clipped. Clipping
        // every quad, as first built, the tori differed in 28 and 101 of 170 000 pixels (the bound below) and
        // the thin parts in 659 of 107 000 (rods a texel across, where a ray's rounding moves a hit onto another
        // rod or off it), 7 in coverage; unclipped, the thin parts' pictures are the same byte for byte.
        if (k == 1) {
            EXPECT_EQ(clip_differ, 0u);
            EXPECT_EQ(fragments_clipped, fragments_whole);
        } else {
            EXPECT_LE(double(clip_differ), 2e-3 * double(covered)) << "shape " << k;
            EXPECT_LE(double(clip_covered_differ), 1e-4 * double(covered)) << "shape " << k;
            EXPECT_LT(fragments_clipped, fragments_whole) << "shape " << k;
        }
        std::printf("shape %d (%s axes): fetches with occlusion culling %llu, without %llu (%.2f)\n", k, axes[k],
                    (unsigned long long)fetches_on, (unsigned long long)fetches_off, double(fetches_on) / double(fetches_off));
        std::printf("shape %d: instances left out on the CPU over the draws: %zu (orthographic %zu)\n", k, culled,
                    ortho_culled);
        EXPECT_GT(culled, 0u);
        if (k != 1) {
            EXPECT_LT(double(fetches_on), 0.9 * double(fetches_off));  // the thin parts hold no ball
        }
    }
}

TEST_F(Preview, ThePortsShaderDrawsThePreviewsPicture) {
    // RenderOptions::colour_only draws with the shader a port compiles (IMPOSTOR_INSTRUMENT 0: one colour
    // output, no fetch report) into the colour target alone, for the frame time a game pays: the picture and
    // the depth must be the preview's byte for byte, and so must the coverage. Every mode (shadows too), one
    // axis and three, one instance near, a crowd with its far variant and occlusion culling, the exact walk
    // and the linear march; and the triangle renderer's colour-only draw.
    const double texel = 2.0 / (1.0 - 4.0 / 96) / 96;
    const libtrace::Mesh shapes[] = {analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32), analytic::thinParts(texel)};
    const char* axes[] = {"3", "1"};
    for (int k = 0; k < 2; ++k) {
        const auto baked = bakeUnit96(shapes[k], axes[k], "port");
        libpreview::ImpostorRenderer renderer(baked->dir.string());
        std::vector<libpreview::Instance> crowd;
        for (int j = 0; j < 60; ++j) {
            const glm::dvec3 at(std::fmod(j * 0.618034, 1.0) * 40.0 - 20.0, std::fmod(j * 0.414214, 1.0) * 3.0 - 1.5,
                                std::fmod(j * 0.732051, 1.0) * 40.0 - 20.0);
            crowd.push_back(libpreview::Instance{glm::translate(glm::dmat4(1.0), at) *
                                                 glm::rotate(glm::dmat4(1.0), 0.9 * j, glm::normalize(glm::dvec3(1.0, 0.3 * j, 0.5)))});
        }
        const std::vector<libpreview::Instance> one = {libpreview::Instance{}};
        libpreview::RenderOptions opaque, shadows, mirror, glass, exact, linear;
        shadows.lighting.shadows = true;
        mirror.lighting.mode = libtrace::ShadingMode::Reflective;
        glass.lighting.mode = libtrace::ShadingMode::Translucent;
        exact.lod_pixels = 0.0f;
        linear.march = libpreview::March::Linear;
        int draws = 0;
        // (Every mode on the torus's three axes; each variant is a compile, most of this test's time.)
        const std::vector<libpreview::RenderOptions> options =
            k == 0 ? std::vector<libpreview::RenderOptions>{opaque, shadows, mirror, glass, exact, linear}
                   : std::vector<libpreview::RenderOptions>{opaque, exact, linear};
        for (libpreview::RenderOptions ro : options) {
            ro.filter = libpreview::defaultFilter(ro.lighting.mode, int(renderer.atlas().bakes.size()));
            const std::vector<libpreview::Instance>* scenes[] = {&one, &crowd};
            for (const std::vector<libpreview::Instance>* scene : scenes) {
                if (scene == &crowd && ro.lighting.mode == libtrace::ShadingMode::Translucent) continue;
                libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 25.0, 15.0, scene == &one ? 2.5 : 30.0);
                cam.width = 96;
                cam.height = 72;
                cam.far_plane = 200.0;
                libpreview::RenderOptions port = ro;
                port.colour_only = true;
                const libpreview::PreviewFrame a = renderer.render(cam, *scene, ro), b = renderer.render(cam, *scene, port);
                uint64_t covered = 0;
                for (uint8_t c : a.frame.covered) covered += c;
                EXPECT_GT(covered, 100u);
                EXPECT_EQ(a.rgba, b.rgba) << "shape " << k << " mode " << int(ro.lighting.mode) << " instances " << scene->size();
                EXPECT_EQ(a.depth, b.depth) << "shape " << k << " mode " << int(ro.lighting.mode);
                EXPECT_EQ(a.frame.covered, b.frame.covered);
                // And it drew the colour alone: the distance target holds the clear's zeros.
                size_t distances_a = 0, distances_b = 0;
                for (size_t i = 0; i < a.frame.distance.size(); ++i)
                    distances_a += a.frame.distance[i] > 0.0f, distances_b += b.frame.distance[i] != 0.0f;
                EXPECT_EQ(distances_a, covered);
                EXPECT_EQ(distances_b, 0u);
                ++draws;
            }
        }
        EXPECT_EQ(draws, k == 0 ? 11 : 6);
        libpreview::RenderOptions port;
        port.colour_only = true;
        port.count_fetches = true;
        libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 25.0, 15.0, 2.5);
        cam.width = cam.height = 64;
        EXPECT_THROW(renderer.render(cam, {libpreview::Instance{}}, port), std::invalid_argument);
    }
    // The triangles: the same colour and depth into the colour target alone.
    libpreview::MeshRenderer triangles(analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32), glm::dvec3(0.0));
    libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 25.0, 15.0, 2.5);
    cam.width = 160;
    cam.height = 120;
    libpreview::RenderOptions port;
    port.colour_only = true;
    const libpreview::PreviewFrame a = triangles.render(cam, {libpreview::Instance{}}, {}),
                                   b = triangles.render(cam, {libpreview::Instance{}}, port);
    EXPECT_EQ(a.rgba, b.rgba);
    EXPECT_EQ(a.depth, b.depth);
}

TEST_F(Preview, OcclusionCullingUsesEachFramesBall) {
    // An animated atlas: each frame has its own occluder ball (here a solid blob squeezed a little more each
    // frame, so a frame reading frame 0's ball would cull what shows), and instances showing different frames
    // cull by theirs; the picture stays the one without.
    BakeSettings s;
    s.resolution = 64;
    s.sphere = Sphere{glm::dvec3(0.0), 1.0};
    const libtrace::Mesh blob = analytic::sphere(glm::dvec3(0.0), 0.5, 3);
    const BakeResult r = bakeFrames(blob, 4, [](int k, libtrace::Mesh& m) {
        for (glm::dvec3& p : m.positions) p.x *= 1.0 - 0.2 * k;  // thinner each frame: frame 0's ball would stick out
    }, {0.0, 0.1, 0.2, 0.3}, s);
    auto b = std::make_unique<Baked>();
    b->dir = fs::temp_directory_path() / ("impostor-test-" + std::to_string(getpid()) + "-occlusion-frames");
    fs::remove_all(b->dir);
    SourceInfo src;
    src.path = "blob";
    src.format = "generated";
    writeAtlas(b->dir.string(), r, s, src);
    libpreview::ImpostorRenderer renderer(b->dir.string());
    std::vector<libpreview::Instance> crowd;
    for (int j = 0; j < 200; ++j)
        crowd.push_back(libpreview::Instance{
            glm::translate(glm::dmat4(1.0), glm::dvec3(std::fmod(j * 0.618034, 1.0) * 8.0 - 4.0,
                                                       std::fmod(j * 0.414214, 1.0) * 2.0 - 1.0,
                                                       std::fmod(j * 0.732051, 1.0) * 8.0 - 4.0)) *
                glm::rotate(glm::dmat4(1.0), 0.7 * j, glm::dvec3(0.0, 1.0, 0.0)),
            j % 4});
    libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 30.0, 15.0, 12.0);
    cam.width = 256;
    cam.height = 192;
    libpreview::RenderOptions on, off;
    on.count_fetches = off.count_fetches = true;
    on.quad_clip = off.quad_clip = false;  // exact; the clip rectangles, which move rounding, below
    off.occlusion = false;
    const libpreview::PreviewFrame a = renderer.render(cam, crowd, on), c = renderer.render(cam, crowd, off);
    EXPECT_EQ(a.rgba, c.rgba);
    uint64_t fa = 0, fc = 0;
    for (size_t i = 0; i < a.fetches.size(); ++i) fa += a.fetches[i], fc += c.fetches[i];
    std::printf("4 frames: fetches %llu with culling, %llu without\n", (unsigned long long)fa, (unsigned long long)fc);
    EXPECT_LT(double(fa), 0.9 * double(fc));
    // Denser, so that whole instances hide: the CPU's instance culling sizes each ball by its instance's frame
    // and clips to that frame's box, and leaves the picture as it is.
    for (int j = 0; j < 1000; ++j)
        crowd.push_back(libpreview::Instance{
            glm::translate(glm::dmat4(1.0), glm::dvec3(std::fmod(j * 0.377, 1.0) * 8.0 - 4.0,
                                                       std::fmod(j * 0.271, 1.0) * 2.0 - 1.0,
                                                       std::fmod(j * 0.913, 1.0) * 8.0 - 4.0)),
            (j / 3) % 4});
    libpreview::RenderOptions pass_only = on;
    pass_only.instance_culling = false;
    const libpreview::PreviewFrame d = renderer.render(cam, crowd, on), e = renderer.render(cam, crowd, off),
                                   f = renderer.render(cam, crowd, pass_only);
    EXPECT_EQ(d.rgba, e.rgba);
    EXPECT_EQ(d.rgba, f.rgba);
    EXPECT_EQ(d.depth, f.depth);
    uint64_t fd = 0, ff = 0;
    for (size_t i = 0; i < d.fetches.size(); ++i) fd += d.fetches[i], ff += f.fetches[i];
    std::printf("1200 blobs: %zu left out on the CPU, behind others; fetches %llu, %llu without leaving out\n",
                d.culled_hidden, (unsigned long long)fd, (unsigned long long)ff);
    EXPECT_GT(d.culled_hidden, 100u);
    EXPECT_LT(fd, ff);  // their fragments' one fetch each
    // With the quads clipped to where each may show (the default): the same instances, fewer fragments, the
    // same picture but for rays grazing an edge, which round the other way.
    libpreview::RenderOptions clipped = on;
    clipped.quad_clip = true;
    const libpreview::PreviewFrame q = renderer.render(cam, crowd, clipped);
    EXPECT_EQ(q.culled_hidden, d.culled_hidden);
    size_t q_differ = 0, q_covered = 0;
    uint64_t q_fragments = 0, d_fragments = 0;
    for (size_t i = 0; i < d.frame.covered.size(); ++i) {
        q_covered += d.frame.covered[i];
        q_differ += roundsOtherWay(d, q, i);
        q_fragments += q.fragments[i];
        d_fragments += d.fragments[i];
    }
    std::printf("1200 blobs, quads clipped: fragments %llu against %llu; %zu of %zu covered pixels differ\n",
                (unsigned long long)q_fragments, (unsigned long long)d_fragments, q_differ, q_covered);
    EXPECT_LE(double(q_differ), 2e-3 * double(q_covered));
    EXPECT_LT(double(q_fragments), 0.8 * double(d_fragments));
    // The same instances left out of the triangles' draw (MeshRenderer::render with the impostors, as preview
    // --triangles draws: frame 0's mesh, so culled as frame 0): their balls lie inside the mesh's solid too, so
    // its picture is the one with every instance.
    libpreview::PreviewFrame counts;
    const std::vector<libpreview::Instance> drawn = renderer.drawnInstances(cam, crowd, on, &counts);
    EXPECT_EQ(drawn.size() + counts.culled_hidden + counts.culled_off_screen, crowd.size());
    EXPECT_EQ(counts.culled_hidden, d.culled_hidden);
    libpreview::MeshRenderer triangles(blob, glm::dvec3(0.0));
    libpreview::RenderOptions plain;
    const libpreview::PreviewFrame all = triangles.render(cam, crowd, plain),
                                   some = triangles.render(cam, crowd, plain, renderer);
    EXPECT_GT(some.culled_hidden, 100u);
    EXPECT_EQ(some.instances, crowd.size());
    EXPECT_GE(some.seconds, some.cull_seconds);
    plain.instance_culling = false;
    EXPECT_EQ(triangles.render(cam, crowd, plain, renderer).culled_hidden, 0u);
    size_t differ = 0;
    for (size_t i = 0; i < all.rgba.size(); i += 4) differ += std::memcmp(&all.rgba[i], &some.rgba[i], 4) != 0;
    std::printf("triangles: %zu pixels differ with the instances left out\n", differ);
    EXPECT_EQ(differ, 0u);
    // Orthographic (an isometric game's camera; the rays parallel): the same crowd from the side and from
    // steeply above, each picture and depth the one without leaving out, and whole instances left out.
    for (double elevation : {15.0, 60.0}) {
        libtrace::Camera iso = libtrace::Camera::orbit(glm::dvec3(0.0), 30.0, elevation, 12.0);
        iso.width = 256;
        iso.height = 192;
        iso.ortho = true;
        iso.ortho_height = 7.0;
        const libpreview::PreviewFrame g = renderer.render(iso, crowd, on), h = renderer.render(iso, crowd, pass_only),
                                       i = renderer.render(iso, crowd, off);
        EXPECT_EQ(g.rgba, h.rgba) << elevation;
        EXPECT_EQ(g.depth, h.depth) << elevation;
        EXPECT_EQ(g.rgba, i.rgba) << elevation;
        std::printf("orthographic at %g degrees: %zu of 1200 blobs left out behind others, %zu off screen\n", elevation,
                    g.culled_hidden, g.culled_off_screen);
        EXPECT_GT(g.culled_hidden, elevation < 30.0 ? 100u : 0u) << elevation;  // from above they hide less
        // The triangles less what the impostors' culling leaves out (as frame 0, the mesh's): the same picture.
        const libpreview::PreviewFrame tri_all = triangles.render(iso, crowd, plain);
        libpreview::RenderOptions culled_alike;
        const libpreview::PreviewFrame tri_some = triangles.render(iso, crowd, culled_alike, renderer);
        EXPECT_GT(tri_some.culled_hidden, 0u);
        size_t tri_differ = 0;
        for (size_t p = 0; p < tri_all.rgba.size(); p += 4) tri_differ += std::memcmp(&tri_all.rgba[p], &tri_some.rgba[p], 4) != 0;
        EXPECT_EQ(tri_differ, 0u) << elevation;
    }
}

TEST_F(Preview, GpuBytesAreWhatTheManifestSays) {
    // The manifest's bytes.gpu (libbake::gpuBytes, written at the bake) against every level of every
    // texture the renderer made, read back from the GL: one axis and three, with albedo, float depth, and
    // frames tiled in a grid.
    struct Case {
        const char* name;
        libtrace::Mesh mesh;
        const char* axes;
        DepthFormat depth;
        int frames;
        TextureEncoding textures = TextureEncoding::Png;
    };
    const Case cases[] = {
        {"sphere, one axis", analytic::sphere(glm::dvec3(0.0), 0.8, 3), "z", DepthFormat::U16, 1},
        {"torus, three axes", analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 48, 24), "3", DepthFormat::U16, 1},
        {"coloured cube, f32", analytic::colouredCube(glm::dvec3(0.0), 0.5, 4), "2", DepthFormat::F32, 1},
        {"sphere, 5 frames", analytic::sphere(glm::dvec3(0.0), 0.7, 3), "3", DepthFormat::U8, 5},
        // Block maps (the GL's compressed level sizes): BC5 normals with mips and BC1 albedo, 3 axes; and
        // one axis at a size that is no multiple of 4 (partial blocks), 3 frames.
        {"coloured cube, bc", analytic::colouredCube(glm::dvec3(0.0), 0.5, 4), "3", DepthFormat::U16, 1, TextureEncoding::Bc},
        {"coloured cube, bc, 3 frames", analytic::colouredCube(glm::dvec3(0.0), 0.5, 4), "1", DepthFormat::U16, 3, TextureEncoding::Bc},
    };
    for (const Case& c : cases) {
        BakeSettings s;
        s.resolution = c.textures == TextureEncoding::Bc && c.frames > 1 ? 37 : 40;
        s.textures = c.textures;
        s.depth_format = c.depth;
        ASSERT_TRUE(parseAxes(c.axes, s));
        const auto baked = std::make_unique<Baked>();
        baked->dir = fs::temp_directory_path() / ("impostor-test-" + std::to_string(getpid()) + "-gpu-bytes");
        fs::remove_all(baked->dir);
        std::vector<double> times;
        for (int k = 0; k < c.frames; ++k) times.push_back(0.1 * k);
        const BakeResult r = bakeFrames(c.mesh, c.frames, [](int k, libtrace::Mesh& m) {
            for (glm::dvec3& p : m.positions) p.y *= 1.0 + 0.01 * k;  // a little taller each frame
        }, times, s);
        SourceInfo src;
        src.path = c.name;
        src.format = "generated";
        writeAtlas(baked->dir.string(), r, s, src);
        libpreview::ImpostorRenderer renderer(baked->dir.string());
        const uint64_t manifest = renderer.atlas().document["bytes"]["gpu"].get<uint64_t>();
        std::printf("%s: bytes.gpu %llu, the GL's textures %llu\n", c.name, (unsigned long long)manifest,
                    (unsigned long long)renderer.gpuBytes());
        EXPECT_EQ(manifest, renderer.gpuBytes()) << c.name;
        // One axis draws nearest texels by default: the smooth filter's mask (R16UI) is not in bytes.gpu and
        // comes with the first smooth draw (and the smooth filter's pyramid, as large as the stored one).
        const bool one_axis = renderer.atlas().bakes.size() == 1;
        EXPECT_EQ(renderer.atlas().document["bytes"]["gpu_maps"]["smooth_mask"].get<uint64_t>(),
                  one_axis ? 0u : uint64_t(renderer.atlas().width) * uint64_t(renderer.atlas().height) * 2u) << c.name;
        libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), 30.0, 20.0, 3.0 * renderer.radius());
        cam.width = cam.height = 48;
        libpreview::RenderOptions smooth;
        smooth.filter = libpreview::TextureFilter::Smooth;
        renderer.render(cam, {libpreview::Instance{}}, smooth);
        // Where the default draw reads the first depth slice from the pyramid (libbake::firstSliceInPyramid:
        // one axis, at most four layers here), that slice comes with it too (RGBA16).
        const bool in_pyramid = renderer.atlas().document["bytes"]["gpu_maps"]["whole_depth_layers"].get<int>() == 0;
        EXPECT_EQ(in_pyramid, one_axis && c.depth != DepthFormat::F32) << c.name;
        // Everything the shader reads is more than the maps as stored, but for the depth the pyramid holds.
        if (!in_pyramid) EXPECT_GT(manifest, renderer.atlas().document["bytes"]["texture"].get<uint64_t>()) << c.name;
        const uint64_t plane = uint64_t(renderer.atlas().width) * uint64_t(renderer.atlas().height);
        const uint64_t later = plane * 2u + renderer.atlas().document["bytes"]["gpu_maps"]["pyramid"].get<uint64_t>() +
                               (in_pyramid ? plane * 8u : 0u);
        EXPECT_EQ(renderer.gpuBytes(), manifest + (one_axis ? later : 0u)) << c.name;
    }
}

// Nested shells: five spheres, alternately outward and inward, so a ray through the middle crosses ten
// surfaces (three depth slices) and one near the rim two; a coloured cube beside them for albedo.
libtrace::Mesh nestedShells() {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 0.85, 3);
    for (int k = 1; k < 5; ++k) m = analytic::merged(std::move(m), analytic::sphere(glm::dvec3(0.0), 0.85 - 0.15 * k, 3, k % 2 == 1));
    return analytic::merged(std::move(m), analytic::colouredCube(glm::dvec3(0.55, 0.5, 0.2), 0.18, 2));
}

// Block maps: a small cube far off beside the shells, so that the layers cover few of the tiles. A block page
// (12 x 12 texels for an 8 x 8 tile) takes 2.25 times its tile's blocks, and where the pages would take more
// than the whole maps (libbake::pagedMapsSave: the shells alone, which fill most tiles) the maps stay whole.
libtrace::Mesh shellsAndAFarCube() {
    return analytic::merged(nestedShells(), analytic::colouredCube(glm::dvec3(1.6, -1.2, 1.0), 0.15, 2));
}

// Pairs: each axis's first slice kept whole as its pair (libbake::SparseDepth::pairs), where at most
// kWholePairsShare of the texels have more than two boundaries: a sphere, and beside it three small nested
// shells (six boundaries) and a coloured cube at opposite corners, apart from the sphere along every axis (at
// 80^2 the cluster is 5 texels wide: 0.7 % of the texels).
libtrace::Mesh sphereWithACluster() {
    libtrace::Mesh cluster = analytic::sphere(glm::dvec3(0.62), 0.06, 2);
    for (int k = 1; k < 3; ++k)
        cluster = analytic::merged(std::move(cluster), analytic::sphere(glm::dvec3(0.62), 0.06 - 0.018 * k, 2, k % 2 == 1));
    return analytic::merged(analytic::merged(analytic::sphere(glm::dvec3(0.0), 0.7, 3), std::move(cluster)),
                            analytic::colouredCube(glm::dvec3(-0.62), 0.1, 2));
}

// info's figure (libbake::atlasGpuBytes, from the manifest) is the GL's. An atlas written while map pages held
// 4 layers (no map_page_layers) has its maps counted whole: its map_pages are not of the pairs the preview
// stores now, and whole is never less. One written before whole_depth_layers has its depth counted whole: its
// pages may lack the first slices' that the preview now reads where it keeps only their pairs.
void expectOlderManifestsCountedWhole(const libbake::Atlas& atlas, uint64_t gl_bytes, const std::string& name) {
    const nlohmann::json& by = atlas.document["bytes"];
    EXPECT_EQ(libbake::atlasGpuBytes(atlas).bytes.total(), gl_bytes) << name;
    EXPECT_EQ(by["gpu_maps"]["map_page_layers"].get<int>(), libbake::kMapPageLayers) << name;
    libbake::Atlas older = atlas;
    older.document["bytes"]["gpu_maps"].erase("map_page_layers");
    const libbake::AtlasGpuBytes whole = libbake::atlasGpuBytes(older);
    EXPECT_EQ(whole.map_pages, -1) << name;
    EXPECT_GT(whole.bytes.normal + whole.bytes.albedo,
              by["gpu_maps"]["normal"].get<uint64_t>() + by["gpu_maps"]["albedo"].get<uint64_t>()) << name;
    libbake::Atlas before = atlas;
    before.document["bytes"]["gpu_maps"].erase("whole_depth_layers");
    const libbake::AtlasGpuBytes depth_whole = libbake::atlasGpuBytes(before);
    EXPECT_EQ(depth_whole.depth_pages, -1) << name;
    EXPECT_GT(depth_whole.bytes.depth, by["gpu_maps"]["depth"].get<uint64_t>()) << name;
}

TEST_F(Preview, SparseDepthDrawsAsDense) {
    // The depth slices beyond each axis's first stored as pages (the default) against the same atlas with
    // every slice whole, in every mode and filter, one axis and three, float depth, several frames: the
    // same pictures (bounds below); bytes.gpu is what the GL holds, and less than the dense textures.
    // Block maps (--textures bc, astc) are paged too, in 12 x 12 pages of whole blocks.
    struct Case {
        const char* name;
        const char* axes;
        DepthFormat depth;
        int frames;
        TextureEncoding textures = TextureEncoding::Png;
        bool pairs = false;  // a sphere with a small cluster of shells: few texels with more than two boundaries
    };
    const Case cases[] = {{"three axes", "3", DepthFormat::U16, 1},
                          {"one axis, f32", "z", DepthFormat::F32, 1},
                          {"two axes, 3 frames", "2", DepthFormat::U8, 3},
                          {"three axes, bc", "3", DepthFormat::U16, 1, TextureEncoding::Bc},
                          {"one axis, astc, 2 frames", "z", DepthFormat::U16, 2, TextureEncoding::Astc},
                          {"pairs, three axes, f32", "3", DepthFormat::F32, 1, TextureEncoding::Png, true},
                          {"pairs, one axis, bc, 2 frames", "z", DepthFormat::U8, 2, TextureEncoding::Bc, true}};
    for (const Case& c : cases) {
        BakeSettings s;
        // Block maps at 64, a power of two like their pool: see the bounds below.
        s.resolution = c.pairs ? 80 : c.textures == TextureEncoding::Png ? 60 : 64;
        s.max_layers = 10;
        s.depth_format = c.depth;
        s.textures = c.textures;
        ASSERT_TRUE(parseAxes(c.axes, s));
        const auto baked = std::make_unique<Baked>();
        baked->dir = fs::temp_directory_path() / ("impostor-test-" + std::to_string(getpid()) + "-sparse");
        fs::remove_all(baked->dir);
        std::vector<double> times;
        for (int k = 0; k < c.frames; ++k) times.push_back(0.1 * k);
        const libtrace::Mesh mesh = c.pairs                             ? sphereWithACluster()
                                    : c.textures == TextureEncoding::Png ? nestedShells()
                                                                         : shellsAndAFarCube();
        const BakeResult r = bakeFrames(mesh, c.frames, [](int k, libtrace::Mesh& m) {
            for (glm::dvec3& p : m.positions) p.x *= 1.0 + 0.05 * k;  // a little wider each frame
        }, times, s);
        SourceInfo src;
        src.path = c.name;
        src.format = "generated";
        writeAtlas(baked->dir.string(), r, s, src);
        libpreview::ImpostorRenderer sparse(baked->dir.string()),
            dense(baked->dir.string(), libpreview::LayerStorage::Dense);
        ASSERT_EQ(sparse.atlas().bakes.front().layers, c.pairs ? 6 : 10) << c.name;  // more than 4: sparse slices
        // Pairs along one axis with unorm depth: read from the pyramid (libbake::firstSliceInPyramid).
        const bool in_pyramid = c.pairs && std::string(c.axes) == "z" && c.depth != DepthFormat::F32;
        EXPECT_EQ(sparse.atlas().document["bytes"]["gpu_maps"]["whole_depth_layers"].get<int>(),
                  in_pyramid ? 0 : c.pairs ? 2 : 4) << c.name;
        const nlohmann::json& by = sparse.atlas().document["bytes"];
        EXPECT_EQ(by["gpu"].get<uint64_t>(), sparse.gpuBytes()) << c.name;
        EXPECT_GT(by["gpu_maps"]["depth_pages"].get<uint64_t>(), 0u) << c.name;
        EXPECT_TRUE(by["gpu_maps"]["sparse_maps"].get<bool>()) << c.name;  // the normals and albedo too
        EXPECT_LT(sparse.gpuBytes(), dense.gpuBytes()) << c.name;
        expectOlderManifestsCountedWhole(sparse.atlas(), sparse.gpuBytes(), c.name);
        std::printf("%s: %llu pages, GPU %llu bytes sparse, %llu dense\n", c.name,
                    (unsigned long long)by["gpu_maps"]["depth_pages"].get<uint64_t>(),
                    (unsigned long long)sparse.gpuBytes(), (unsigned long long)dense.gpuBytes());
        // (Not --fetch-budget: a budget counts fetches, and a sparse slice's table is one more.)
        std::vector<libpreview::RenderOptions> options(7);
        options[0].filter = libpreview::TextureFilter::Smooth;
        options[1].filter = libpreview::TextureFilter::Bilinear;
        options[2].lighting.shadows = true;
        options[3].lighting.mode = libtrace::ShadingMode::Reflective;
        options[3].filter = libpreview::TextureFilter::Smooth;
        options[4].lighting.mode = libtrace::ShadingMode::Translucent;
        options[4].filter = libpreview::TextureFilter::Smooth;
        options[5].march = libpreview::March::Linear;
        options[6].normal_lod = 2.0f;  // the mips: every layer's normals, whole, made on the first such draw
        uint64_t fetches_sparse = 0, fetches_dense = 0;
        for (size_t o = 0; o < options.size(); ++o) {
            options[o].count_fetches = true;
            for (int v = 0; v < 4; ++v) {
                libtrace::Camera cam = libtrace::Camera::orbit(sparse.center(), 35.0 + 80.0 * v, 50.0 - 30.0 * v,
                                                               (v == 3 ? 1.6 : 3.0) * sparse.radius());
                cam.width = cam.height = 96;
                const std::vector<libpreview::Instance> inst = {libpreview::Instance{glm::dmat4(1.0), v % c.frames}};
                const libpreview::PreviewFrame a = sparse.render(cam, inst, options[o]), b = dense.render(cam, inst, options[o]);
                size_t differ = 0;
                int most = 0;
                for (size_t i = 0; i < a.rgba.size(); ++i) {
                    differ += a.rgba[i] != b.rgba[i];
                    most = std::max(most, std::abs(int(a.rgba[i]) - int(b.rgba[i])));
                }
                if (differ) std::printf("%s, options %zu, view %d: %zu values differ, at most %d\n", c.name, o, v, differ, most);
                // Nearest reads are the same texels: the same picture. A bilinear read of a page has the page's
                // offset in its coordinate, so its weights may round differently in their last bits: a colour
                // value 1 off where the surface is shaded directly (measured: at most 6 values of a picture),
                // and through glass, refracted at up to ten surfaces, a few paths that turn elsewhere (at most
                // 113 values, 0.3 %, since the normals of every layer are paged: 37 when only the later
                // slices' were). Block maps' normals are 8-bit octahedral coordinates, which llvmpipe filters
                // with 8-bit weights: where a weight rounds the other way across a crease (the small cube's
                // edges), a coordinate moves by a unit of 1/255 and the normal by up to 0.45 degrees, so a
                // shaded value may be 3 off (measured: at most 6 values of a picture, 3 off, with the smooth
                // and bilinear filters and the mirror); at a size that is not a power of two, as the pool's
                // is, the whole texture's weights round differently far more often (at 60: 23 values up to
                // 95), which is why these atlases are 64 wide.
                const bool nearest = options[o].filter == libpreview::TextureFilter::Nearest;
                const bool glass = options[o].lighting.mode == libtrace::ShadingMode::Translucent;
                if (nearest) {
                    EXPECT_EQ(differ, 0u) << c.name << ", options " << o << ", view " << v;
                } else if (!glass) {
                    EXPECT_LE(most, c.textures != TextureEncoding::Png ? 3 : 1) << c.name << ", options " << o << ", view " << v;
                }
                EXPECT_LE(double(differ), (glass ? 0.005 : 0.002) * double(a.rgba.size())) << c.name << ", options " << o << ", view " << v;
                for (size_t i = 0; i < a.fetches.size(); ++i) fetches_sparse += a.fetches[i], fetches_dense += b.fetches[i];
            }
        }
        // A sparse slice costs the table's read, and where the tile has a page one more: most covered
        // columns here read all three slices, two of them sparse, 5 fetches for a dense 3 (5 / 3).
        std::printf("%s: fetches %llu sparse, %llu dense\n", c.name, (unsigned long long)fetches_sparse,
                    (unsigned long long)fetches_dense);
        EXPECT_GE(fetches_sparse, fetches_dense) << c.name;
        EXPECT_LE(double(fetches_sparse), 5.0 / 3.0 * double(fetches_dense)) << c.name;
    }
}

// Five discs stacked along y: seen along y, every texel of the disc holds ten boundaries, and the disc
// covers most of the tile.
libtrace::Mesh stackedDiscs() {
    libtrace::Mesh m = analytic::cylinderY(glm::dvec3(0.0, -0.6, 0.0), 0.9, 0.03, 64);
    for (int k = 1; k < 5; ++k)
        m = analytic::merged(std::move(m), analytic::cylinderY(glm::dvec3(0.0, -0.6 + 0.3 * k, 0.0), 0.9, 0.03, 64));
    return m;
}

TEST_F(Preview, FirstSliceReadFromThePyramid) {
    // One axis with at most four layers (a torus around z seen along x: four boundaries through both tubes, a
    // coloured cube above it, 3 frames): the preview keeps no depth texture and reads the slice from level 0 of
    // the occupancy pyramid of the columns' own ranges (libbake::firstSliceInPyramid); the pictures are the
    // slice's read from its texture (--layer-storage dense) byte for byte, in every filter and mode (the
    // others upload the slice on first use); bytes.gpu is what the GL holds. An atlas whose manifest predates
    // it (whole_depth_layers 4: its pyramid was rounded otherwise) keeps the texture.
    BakeSettings s;
    s.resolution = 56;
    ASSERT_TRUE(parseAxes("x", s));
    const auto baked = std::make_unique<Baked>();
    baked->dir = fs::temp_directory_path() / ("impostor-test-" + std::to_string(getpid()) + "-in-pyramid");
    fs::remove_all(baked->dir);
    const libtrace::Mesh mesh = analytic::merged(analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 48, 24),
                                                 analytic::colouredCube(glm::dvec3(0.0, 0.0, 0.7), 0.15, 2));
    const BakeResult r = bakeFrames(mesh, 3, [](int k, libtrace::Mesh& m) {
        for (glm::dvec3& p : m.positions) p.y *= 1.0 + 0.1 * k;  // a little wider each frame
    }, {0.0, 0.1, 0.2}, s);
    SourceInfo src;
    src.path = "torus and cube";
    src.format = "generated";
    writeAtlas(baked->dir.string(), r, s, src);
    libpreview::ImpostorRenderer sparse(baked->dir.string()), dense(baked->dir.string(), libpreview::LayerStorage::Dense);
    const libbake::Atlas& a = sparse.atlas();
    ASSERT_EQ(a.bakes.size(), 1u);
    ASSERT_EQ(a.bakes[0].layers, 4);
    const nlohmann::json& by = a.document["bytes"];
    EXPECT_EQ(by["gpu_maps"]["whole_depth_layers"].get<int>(), 0);
    EXPECT_EQ(by["gpu_maps"]["depth"].get<uint64_t>(), 0u);
    EXPECT_EQ(by["gpu"].get<uint64_t>(), sparse.gpuBytes());
    EXPECT_EQ(libbake::atlasGpuBytes(a).bytes.total(), sparse.gpuBytes());
    const uint64_t slice = uint64_t(a.width) * uint64_t(a.height) * 8;  // RGBA16
    EXPECT_EQ(sparse.gpuBytes() + slice, dense.gpuBytes());
    std::vector<libpreview::RenderOptions> options(6);
    options[1].lighting.shadows = true;
    options[2].march = libpreview::March::Linear;
    options[3].normal_lod = 2.0f;
    options[4].filter = libpreview::TextureFilter::Bilinear;
    options[5].lighting.mode = libtrace::ShadingMode::Reflective;
    options[5].filter = libpreview::TextureFilter::Smooth;
    for (size_t o = 0; o < options.size(); ++o)
        for (int v = 0; v < 4; ++v) {
            libtrace::Camera cam = libtrace::Camera::orbit(sparse.center(), 25.0 + 85.0 * v, 50.0 - 35.0 * v,
                                                           (v == 3 ? 1.6 : 3.0) * sparse.radius());
            cam.width = cam.height = 80;
            const std::vector<libpreview::Instance> inst = {libpreview::Instance{glm::dmat4(1.0), v % 3}};
            EXPECT_EQ(sparse.render(cam, inst, options[o]).rgba, dense.render(cam, inst, options[o]).rgba)
                << "options " << o << ", view " << v;
        }
    // The bilinear draw uploaded the slice.
    EXPECT_GE(sparse.gpuBytes(), by["gpu"].get<uint64_t>() + slice);
    nlohmann::json older = a.document;
    older["bytes"]["gpu_maps"]["whole_depth_layers"] = 4;
    std::ofstream(baked->dir / "manifest.json") << older.dump(2);
    libpreview::ImpostorRenderer before(baked->dir.string());
    EXPECT_EQ(before.gpuBytes(), by["gpu"].get<uint64_t>() + slice);
}

TEST_F(Preview, MapsStayWholeWherePagesWouldTakeMore) {
    // The stacked discs seen along y fill most tiles of a 64^2 atlas in all ten layers, and a block map's
    // page takes 2.25 times its tile's blocks (12 x 12 texels for 8 x 8): paged, the maps would take more GPU
    // memory than whole (libbake::pagedMapsSave), so they stay whole while the depth's later slices are paged;
    // bytes.gpu is what the GL holds either way, and the pictures are the dense ones. (The nested shells did
    // this with three axes while map pages held four layers; in pairs, their pages take less.)
    BakeSettings s;
    s.resolution = 64;
    s.max_layers = 10;
    s.textures = TextureEncoding::Bc;
    ASSERT_TRUE(parseAxes("y", s));
    const auto baked = std::make_unique<Baked>();
    baked->dir = fs::temp_directory_path() / ("impostor-test-" + std::to_string(getpid()) + "-whole-maps");
    fs::remove_all(baked->dir);
    SourceInfo src;
    src.path = "stacked discs";
    src.format = "generated";
    writeAtlas(baked->dir.string(), bake(stackedDiscs(), s), s, src);
    libpreview::ImpostorRenderer sparse(baked->dir.string()), dense(baked->dir.string(), libpreview::LayerStorage::Dense);
    const libbake::Atlas& a = sparse.atlas();
    ASSERT_EQ(a.bakes.size(), 1u);
    ASSERT_EQ(a.bakes[0].layers, 10);
    const nlohmann::json& by = a.document["bytes"];
    ASSERT_GT(by["gpu_maps"]["depth_pages"].get<uint64_t>(), 0u);
    EXPECT_FALSE(by["gpu_maps"]["sparse_maps"].get<bool>());
    EXPECT_TRUE(sparse.sparseLayers());
    EXPECT_FALSE(sparse.sparseMaps());
    EXPECT_EQ(by["gpu"].get<uint64_t>(), sparse.gpuBytes());
    // What paging would have taken, as gpuBytes counts it: more.
    std::vector<int> layers;
    for (const libbake::AtlasAxis& ax : a.bakes) layers.push_back(ax.layers);
    glm::ivec3 n, base;
    const libbake::LayerStack joined = libbake::joinAxes(a, n, base);
    const libbake::SparseDepth pages = libbake::sparseDepth(joined, int(a.bakes.size()), base, libbake::kBlockPage);
    const auto bytes = [&](bool paged) {
        return libbake::gpuBytes(a.width, a.height, a.resolution, a.frameCount(), layers, a.depth_format, a.has_normal,
                                 a.has_albedo, a.normal_blocks, a.albedo_blocks, int64_t(pages.pages), paged,
                                 paged ? int64_t(pages.map_pages) : -1).total();
    };
    std::printf("GPU bytes: maps paged %llu, whole %llu (the GL's %llu)\n", (unsigned long long)bytes(true),
                (unsigned long long)bytes(false), (unsigned long long)sparse.gpuBytes());
    EXPECT_GT(bytes(true), bytes(false));
    EXPECT_EQ(bytes(false), sparse.gpuBytes());
    EXPECT_FALSE(libbake::pagedMapsSave(a.width, a.height, a.resolution, a.frameCount(), layers, a.depth_format, a.has_normal,
                                        a.has_albedo, a.normal_blocks, a.albedo_blocks, int64_t(pages.pages),
                                        int64_t(pages.map_pages)));
    for (int v = 0; v < 3; ++v) {
        libtrace::Camera cam = libtrace::Camera::orbit(sparse.center(), 20.0 + 110.0 * v, 35.0 - 30.0 * v, 3.0 * sparse.radius());
        cam.width = cam.height = 96;
        EXPECT_EQ(sparse.render(cam, {libpreview::Instance{}}, {}).rgba, dense.render(cam, {libpreview::Instance{}}, {}).rgba)
            << "view " << v;
    }
}

TEST_F(Preview, InstanceRotationAndScaleApplyToTheRays) {
    const libtrace::Mesh torus = analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 96, 32);
    auto b = bakeTo(torus, 192, "instance");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    const glm::dmat4 model = glm::translate(glm::dmat4(1.0), glm::dvec3(2.0, 0.5, -1.0)) *
                             glm::rotate(glm::dmat4(1.0), 1.1, glm::normalize(glm::dvec3(1.0, 2.0, 0.5))) *
                             glm::scale(glm::dmat4(1.0), glm::dvec3(1.7));
    const libtrace::Mesh moved = movedBy(torus, model);
    libtrace::Scene scene(moved, libtrace::Placement{glm::dvec3(2.0, 0.5, -1.0), 1.0, glm::dvec3(0.0)});
    libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(2.0, 0.5, -1.0), 35.0, 25.0, 5.0);
    cam.width = cam.height = 160;
    libpreview::RenderOptions ro;
    ro.linear_steps = 32;
    ViewMetrics m =
        compareFrames(libtrace::renderReference(scene, cam, ro.lighting),
                      renderer.render(cam, {libpreview::Instance{model}}, ro).frame, renderer.radius() * 1.7);
    EXPECT_GT(m.iou, 0.95);
    EXPECT_LT(m.depth_error_p95, 0.04);
    EXPECT_LT(m.normal_error_median_deg, 3.0);
}

TEST_F(Preview, ManyInstancesOccludeEachOther) {
    auto b = bakeTo(analytic::sphere(glm::dvec3(0.0), 1.0, 3), 128, "many");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    // Two spheres on the view axis: the near one must hide the far one (gl_FragDepth from the hit).
    std::vector<libpreview::Instance> two = {{glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -3))},
                                          {glm::dmat4(1.0)}};
    libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 0.0, 0.0, 4.0);
    cam.width = cam.height = 96;
    libpreview::PreviewFrame f = renderer.render(cam, two, {});
    const size_t centre = size_t(48) * 96 + 48;
    ASSERT_TRUE(f.frame.covered[centre]);
    EXPECT_NEAR(f.frame.distance[centre], 3.0f, 0.05f);  // the near sphere's surface, 4 - 1
    // Drawn in the other order the answer is the same.
    std::swap(two[0], two[1]);
    EXPECT_NEAR(renderer.render(cam, two, {}).frame.distance[centre], 3.0f, 0.05f);
}

TEST_F(Preview, TrianglesDrawTheSceneTheReferenceTraces) {
    // The triangle baseline (MeshRenderer) draws the mesh the reference traces: the same instance
    // transform and camera, so silhouettes, distances and normals agree to the rasteriser's precision,
    // and the impostor of the same atlas lands on the same pixels (same centre handling).
    const libtrace::Mesh torus = analytic::torus(glm::dvec3(0.3, -0.2, 0.1), 0.6, 0.25, 96, 32);
    auto b = bakeTo(torus, 192, "triangles");
    libpreview::ImpostorRenderer impostors(b->dir.string());
    libpreview::MeshRenderer triangles(torus, impostors.center());
    EXPECT_EQ(triangles.triangles(), torus.triangleCount());
    const glm::dmat4 model = glm::translate(glm::dmat4(1.0), glm::dvec3(2.0, 0.5, -1.0)) *
                             glm::rotate(glm::dmat4(1.0), 1.1, glm::normalize(glm::dvec3(1.0, 2.0, 0.5))) *
                             glm::scale(glm::dmat4(1.0), glm::dvec3(1.7));
    const libtrace::Mesh moved = movedBy(torus, model);
    libtrace::Scene scene(moved, libtrace::Placement{glm::dvec3(0.0), 1.0, glm::dvec3(0.0)});
    libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(2.0, 0.5, -1.0), 35.0, 25.0, 5.0);
    cam.width = cam.height = 160;
    const libpreview::RenderOptions ro;
    const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, ro.lighting);
    const libpreview::PreviewFrame tri = triangles.render(cam, {libpreview::Instance{model}}, ro);
    const ViewMetrics m = compareFrames(ref, tri.frame, 1.7);
    std::printf("triangles against the reference: IoU %.4f, depth p95 %.5f R, normal median %.3f deg\n", m.iou,
                m.depth_error_p95, m.normal_error_median_deg);
    // Measured: IoU 1.0000, p95 0.00000 R, 0.000 deg (both sample pixel centres, both interpolate the
    // vertex normals).
    EXPECT_GT(m.iou, 0.999);
    EXPECT_LT(m.depth_error_p95, 0.0005);
    EXPECT_LT(m.normal_error_median_deg, 0.1);
    const ViewMetrics mi =
        compareFrames(tri.frame, impostors.render(cam, {libpreview::Instance{model}}, ro).frame, 1.7);
    std::printf("impostor against the triangles: IoU %.4f\n", mi.iou);
    EXPECT_GT(mi.iou, 0.98);  // measured 0.9873: the 192^2 atlas's silhouette texels
    // Two instances on the view axis: the near one hides the far one, as with impostors.
    libtrace::Camera axis = libtrace::Camera::orbit(impostors.center(), 0.0, 0.0, 4.0);
    axis.width = axis.height = 96;
    const std::vector<libpreview::Instance> two = {{glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -3))},
                                                {glm::dmat4(1.0)}};
    const libpreview::PreviewFrame f = triangles.render(axis, two, ro);
    const libpreview::PreviewFrame g = impostors.render(axis, two, ro);
    const size_t centre = size_t(48) * 96 + 48 + 20;  // on the ring, right of the hole
    ASSERT_TRUE(f.frame.covered[centre]);
    ASSERT_TRUE(g.frame.covered[centre]);
    EXPECT_NEAR(f.frame.distance[centre], g.frame.distance[centre], 0.02f);
}

TEST_F(Preview, RingInstancesStayInTheirAnnulus) {
    // The showcase's layout: radii 60 to 120 bounding radii around the origin, within 6 radii of the plane,
    // scale 0.5 to 1.5, the extent around them all, the same for the same seed.
    const glm::dvec3 centre(0.2, -0.1, 0.3);
    const double r = 0.8;
    double extent = 0.0, again = 0.0;
    const std::vector<libpreview::Instance> ring = libpreview::ringInstances(5000, 3, centre, r, extent);
    ASSERT_EQ(ring.size(), 5000u);
    double inner = 1e9, outer = 0.0;
    for (const libpreview::Instance& in : ring) {
        const glm::dvec3 p(in.model * glm::dvec4(centre, 1.0));  // where the asteroid's centre lands
        const double rho = std::hypot(p.x, p.z), s = glm::length(glm::dvec3(in.model[0]));
        inner = std::min(inner, rho);
        outer = std::max(outer, rho);
        EXPECT_LE(std::abs(p.y), 6.0 * r + 1e-9);
        EXPECT_GE(s, 0.5 - 1e-9);
        EXPECT_LE(s, 1.5 + 1e-9);
        EXPECT_LE(glm::length(p) + s * r, extent);
    }
    EXPECT_GE(inner, 60.0 * r - 1e-9);
    EXPECT_LE(outer, 120.0 * r + 1e-9);
    EXPECT_LT(inner, 62.0 * r);  // the annulus is filled to its edges
    EXPECT_GT(outer, 118.0 * r);
    EXPECT_EQ(libpreview::ringInstances(5000, 3, centre, r, again)[17].model, ring[17].model);
}

TEST_F(Preview, ReferencePictures) {
    // Fixed views of a generated shape, compared with pictures in tests/reference. Regenerate on purpose
    // with IMPOSTOR_UPDATE_REFERENCES=1 (and look at them before committing).
    auto b = bakeTo(analytic::merged(analytic::torus(glm::dvec3(0.0), 0.6, 0.22, 96, 32),
                                     analytic::sphere(glm::dvec3(0.0), 0.3, 3)),
                    192, "reference");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    const bool update = std::getenv("IMPOSTOR_UPDATE_REFERENCES") != nullptr;
    for (const auto& [name, az, el] :
         {std::tuple<const char*, double, double>{"torus_az30_el25", 30.0, 25.0}, {"torus_top", 0.0, 90.0}}) {
        libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), az, el, 3.0 * renderer.radius());
        cam.width = cam.height = 128;
        libpreview::PreviewFrame f = renderer.render(cam, {libpreview::Instance{}}, {});
        const std::string path = std::string(IMPOSTOR_SOURCE_DIR) + "/tests/reference/" + name + ".png";
        if (update) {
            writePicture(path, 128, 128, 4, f.rgba);
            continue;
        }
        OIIO::ImageBuf ref(path);
        ASSERT_TRUE(ref.read(0, 0, true, OIIO::TypeDesc::UINT8)) << path << ": " << ref.geterror();
        ASSERT_EQ(ref.spec().width, 128);
        std::vector<uint8_t> px(128 * 128 * 4);
        ref.get_pixels(OIIO::ROI(0, 128, 0, 128, 0, 1, 0, 4), OIIO::TypeDesc::UINT8, px.data());
        // Tolerance: llvmpipe is deterministic, other GL drivers round differently; allow small colour
        // differences everywhere and larger ones on at most 1% of the pixels (silhouette texels).
        int large = 0;
        double sum = 0.0;
        for (size_t i = 0; i < px.size(); ++i) {
            int d = std::abs(int(px[i]) - int(f.rgba[i]));
            sum += d;
            if (d > 24) ++large;
        }
        EXPECT_LT(sum / double(px.size()), 1.0) << name;
        EXPECT_LT(large, int(px.size() / 100)) << name;
    }
}

TEST_F(Preview, SelfShadowsOfATorusMatchShadowRays) {
    // A torus lit from the side shadows its own far inner wall; the impostor's march towards the light
    // must agree with shadow rays traced from the real surface.
    auto b = bakeTo(analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 128, 48), 256, "shadow");
    libpreview::ImpostorRenderer renderer(b->dir.string());
    libtrace::Scene scene(b->mesh,
                          libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
    libpreview::RenderOptions ro;
    ro.linear_steps = 32;
    ro.lighting.shadows = true;
    ro.lighting.light_dir = glm::vec3(1.0f, 0.12f, 0.05f);  // low, from +x: long shadows across the hole
    double worst = 1.0;
    uint64_t shadowed = 0, covered = 0;
    for (const ViewDirection& v : {ViewDirection{"side", 20.0, 30.0}, ViewDirection{"down", 0.0, 90.0},
                                   ViewDirection{"up", 0.0, -90.0}, ViewDirection{"grazing", 60.0, 2.0}}) {
        libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), v.azimuth_deg, v.elevation_deg,
                                                       3.0 * renderer.radius());
        cam.width = cam.height = 128;
        libtrace::GBuffer ref = libtrace::renderReference(scene, cam, ro.lighting);
        ViewMetrics m =
            compareFrames(ref, renderer.render(cam, {libpreview::Instance{}}, ro).frame, renderer.radius());
        worst = std::min(worst, m.shadow_agreement);
        for (size_t i = 0; i < ref.size(); ++i) {
            covered += ref.covered[i];
            shadowed += ref.shadowed[i];
        }
    }
    std::printf(
        "torus self-shadowing: agreement with shadow rays >= %.4f, %.1f%% of covered pixels shadowed\n",
        worst, 100.0 * double(shadowed) / double(covered));
    EXPECT_GT(double(shadowed) / double(covered), 0.05);  // the test sees real shadows
    EXPECT_GT(worst, 0.97);
}

TEST_F(Preview, ReflectiveSphereAndTorusAgainstTheReferenceTracer) {
    // Mirror mode: one reflected ray marched through the volume (the torus sees itself), else the built-in
    // environment; the reference traces the same optics on the real mesh.
    libpreview::RenderOptions ro;
    ro.linear_steps = 32;
    ro.lighting.mode = libtrace::ShadingMode::Reflective;
    ro.filter = libpreview::defaultFilter(ro.lighting.mode);  // smooth (nearest depths: 23.5 and 21.3 dB)
    for (const auto& [name, mesh, bound] :
         {std::tuple<const char*, libtrace::Mesh, double>{"sphere", analytic::sphere(glm::dvec3(0.0), 1.0, 4),
                                                          28.0},                     // measured 30.5 dB
          {"torus", analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 128, 48), 25.5}}) {  // measured 27.8 dB
        auto b = bakeTo(mesh, 256, std::string("mirror-") + name);
        libpreview::ImpostorRenderer renderer(b->dir.string());
        libpreview::VerifyOptions vo;
        vo.views = {ViewDirection{"side", 30.0, 20.0}, ViewDirection{"down", 0.0, 90.0}, ViewDirection{"up", 0.0, -90.0}};
        vo.rig.width = vo.rig.height = 128;
        vo.render = ro;
        double worst = 100.0;
        for (const ViewMetrics& m : libpreview::verifyAtlas(renderer, staticFrames(LoadedMesh{b->mesh}), vo).views)
            worst = std::min(worst, m.color_psnr_db);
        std::printf("reflective %s: colour PSNR >= %.1f dB against the reference tracer\n", name, worst);
        // Mirrors magnify normal error: walls parallel to the bake axis use interpolated normals, and
        // where the smooth filter falls back to nearest texels (silhouettes) a stair step shows.
        EXPECT_GT(worst, bound) << name;
    }
}
