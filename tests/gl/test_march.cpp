// The hierarchical march (the default): it must find every texel column a ray passes through, so its
// coverage is the atlas's own, pixel for pixel, where a brute-force walk on the CPU finds solid (the data
// it walks is tested in unit/test_pyramid.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "analytic.h"
#include "baked.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/bake_options.h"
#include "libbake/error.h"
#include "libbake/gpu_bytes.h"
#include "libbake/ktx2.h"
#include "libbake/layer_filters.h"
#include "libbake/shader_data.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/verify_atlas.h"
#include "libtrace/reference_render.h"

#include <glm/gtc/matrix_transform.hpp>

namespace fs = std::filesystem;
using namespace libbake;

namespace {

// The CPU's answer for one ray (texture space o + t d, t from t0): does it meet the nearest-texel solid of
// one axis's stack inside the cube? Sampled every 1/32 texel along the ray, each pair of samples tested
// against the columns under both (a layer between them, or inside at either).
bool bruteForceHit(const LayerStack& st, glm::dvec3 o, glm::dvec3 d, double t0, glm::ivec2 tile = glm::ivec2(0)) {
    const int res = st.resolution;
    double lo = t0, hi = 1e30;
    for (int k = 0; k < 3; ++k) {
        if (std::abs(d[k]) < 1e-15) {
            if (o[k] < 0.0 || o[k] > 1.0) return false;
            continue;
        }
        const double a = (0.0 - o[k]) / d[k], b = (1.0 - o[k]) / d[k];
        lo = std::max(lo, std::min(a, b));
        hi = std::min(hi, std::max(a, b));
    }
    if (hi <= lo) return false;
    auto column = [&](glm::dvec3 p) {  // in the frame's tile, whose first texel is `tile`
        return tile + glm::ivec2(std::clamp(int(std::floor(p.x * res)), 0, res - 1),
                                 std::clamp(int(std::floor(p.y * res)), 0, res - 1));
    };
    auto solidBetween = [&](glm::ivec2 c, double wa, double wb) {
        const double a = std::min(wa, wb), b = std::max(wa, wb);
        int below = 0;
        for (int l = 0; l < st.layers; ++l) {
            const float v = st.depth[st.index(l, c.x, c.y)];
            if (!(v < 1.0f)) break;
            if (v > a && v < b) return true;
            below += v < a;
        }
        return below % 2 == 1;
    };
    const double step = 1.0 / (32.0 * res * glm::length(d));
    glm::dvec3 prev = o + d * lo;
    for (double t = lo + step; ; t += step) {
        const glm::dvec3 p = o + d * std::min(t, hi);
        const glm::ivec2 c0 = column(prev), c1 = column(p);
        if (solidBetween(c0, prev.z, p.z) || solidBetween(c1, prev.z, p.z)) return true;
        if (t >= hi) return false;
        prev = p;
    }
}

struct Coverage {
    size_t pixels = 0, missed = 0, extra = 0;  // against the brute force
};

Coverage compareCoverage(libpreview::ImpostorRenderer& renderer, const LayerStack& st, const libtrace::Camera& cam,
                         libpreview::March march, int linear = 16, int frame = 0) {
    const Atlas& a = renderer.atlas();
    libpreview::RenderOptions o;
    o.march = march;
    o.linear_steps = linear;
    o.filter = libpreview::TextureFilter::Nearest;
    const libpreview::PreviewFrame f = renderer.render(cam, {libpreview::Instance{glm::dmat4(1.0), frame}}, o);
    Coverage c;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            glm::dvec3 ro, rd;
            cam.pixelRay(x, y, ro, rd);
            const glm::dvec3 to = a.toTexture(ro), td = a.toTexture(ro + rd) - to;
            const bool cpu = bruteForceHit(st, to, td, 0.0, a.layout.origin(frame));
            const bool gpu = f.frame.covered[size_t(y) * size_t(cam.width) + size_t(x)] != 0;
            ++c.pixels;
            c.missed += cpu && !gpu;
            c.extra += gpu && !cpu;
        }
    return c;
}

}  // namespace

TEST(March, HierarchicalFindsEveryColumnTheRayCrosses) {
    // Thin parts (rods one texel in radius, boards half a texel thick) baked along one axis at 96^2; a
    // picture of 96^2 from views along u, v and w exactly, grazing, oblique and from inside the bounding
    // sphere. Each pixel's coverage against a brute-force walk of the same atlas on the CPU (1/32 texel
    // steps): the hierarchical march must agree but for a few pixels, no more than a dense linear march
    // (1024 steps) disagrees by itself plus six. Measured: 0 to 4 pixels of 9216 per view, and 11 looking
    // up along w, where a row of rays clips a rod's corner by 0.015 texel (the dense march misses 6 of
    // them too: the GPU's rays are not the CPU's to that precision). The paper's march at 16 steps misses
    // 90 to 270 pixels from the oblique, grazing and inside views.
    const int res = 96;
    const double texel = 2.0 / (1.0 - 4.0 / res) / res;
    BakeSettings s;
    s.resolution = res;
    s.sphere = Sphere{glm::dvec3(0.0), 1.0};
    ASSERT_TRUE(parseAxes("1", s));
    const libtrace::Mesh mesh = analytic::thinParts(texel);
    const BakeResult r = bake(mesh, s);
    const fs::path dir = fs::temp_directory_path() / ("impostor-march-" + std::to_string(getpid()));
    SourceInfo src;
    src.path = "thin parts";
    src.format = "generated";
    writeAtlas(dir.string(), r, s, src);
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer(dir.string());
    const LayerStack st = readAtlasLayers(renderer.atlas(), 0);
    struct View {
        const char* name;
        double az, el, dist;
    };
    // The primary axis of a thin-parts bake is y (the boards face it): w = y, so 0,90 looks along w.
    const View views[] = {{"along w (down)", 0, 90, 3}, {"along w (up)", 0, -90, 3}, {"along u or v", 0, 0, 3},
                          {"along v or u", 90, 0, 3},   {"grazing", 37, 0.5, 3},   {"oblique", 30, 20, 2.6},
                          {"inside the sphere", 20, 10, 0.7}};
    size_t linear_missed = 0;
    for (const View& v : views) {
        libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), v.az, v.el, v.dist);
        cam.width = cam.height = 96;
        if (v.dist < 1.0) cam.fov_deg = 90.0;
        const Coverage h = compareCoverage(renderer, st, cam, libpreview::March::Hierarchical);
        const Coverage l = compareCoverage(renderer, st, cam, libpreview::March::Linear);
        const Coverage dense = compareCoverage(renderer, st, cam, libpreview::March::Linear, 1024);
        std::printf("%-18s hierarchical: %zu missed, %zu extra; linear 16 + 8: %zu, %zu; linear 1024 + 8: %zu, %zu "
                    "(of %zu)\n", v.name, h.missed, h.extra, l.missed, l.extra, dense.missed, dense.extra, h.pixels);
        EXPECT_LE(h.missed, std::min<size_t>(12, dense.missed + 6)) << v.name;
        EXPECT_LE(h.extra, std::min<size_t>(4, dense.extra + 3)) << v.name;
        linear_missed += l.missed;
    }
    EXPECT_GT(linear_missed, 20u) << "the linear march should step over some of these thin parts";
    fs::remove_all(dir);
}

namespace {

// Pixels where a march's coverage disagrees with the real mesh's (libtrace's reference render).
size_t silhouetteErrors(libpreview::ImpostorRenderer& renderer, const libtrace::GBuffer& ref, const libtrace::Camera& cam,
                        libpreview::TextureFilter filter, libpreview::March march, int linear_steps) {
    libpreview::RenderOptions o;
    o.filter = filter;
    o.march = march;
    o.linear_steps = linear_steps;
    const libpreview::PreviewFrame f = renderer.render(cam, {libpreview::Instance{}}, o);
    size_t wrong = 0;
    for (size_t i = 0; i < ref.covered.size(); ++i) wrong += (ref.covered[i] != 0) != (f.frame.covered[i] != 0);
    return wrong;
}

}  // namespace

TEST(March, SilhouettesAtLeastAsGoodAsADenseLinearMarch) {
    // Where no brute force of the atlas is simple (three axes decide by the nearest-boundary rule; the
    // smooth filter blends), each march's silhouette against the real mesh's, pixel by pixel: the
    // hierarchical march must do about as well as the paper's at 1024 steps (which steps over nothing a
    // texel wide): within 4 pixels and a sixth per view. Measured over the 7 views, hierarchical / dense:
    // the torus along one axis 957 / 955 pixels off (nearest) and 737 / 754 (smooth, whose voxels are
    // tested in quarters: its depths vary inside a column; in halves it was 761, one view 80 / 70), three
    // axes 1038 / 1854 and 872 / 1652 (the linear march gives up after six unconfirmed candidates, more of
    // which a dense march meets), the thin parts 533 / 574; the tiny spheres within 1 % either way. Thin parts along three axes and a torus along one and three
    // at 96^2 and 64^2, and a sphere at 3^2 (the smallest atlas a padding of one texel leaves room in: one
    // texel of solid, a pyramid padded to 4), 4^2 (three axes) and 5^2; 96^2 pictures from views along
    // the axes, grazing and oblique, nearest and smooth filters.
    libpreview::GlContext gl(64, 64);
    const int res = 96;
    const double texel = 2.0 / (1.0 - 4.0 / res) / res;
    BakeSettings s;
    s.sphere = Sphere{glm::dvec3(0.0), 1.0};
    struct Case {
        std::string name;
        libtrace::Mesh mesh;
        int res;
        const char* axes;
    };
    const libtrace::Mesh ball = analytic::sphere(glm::dvec3(0.0), 0.9, 3);
    const libtrace::Mesh ring = analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32);
    const Case cases[] = {{"thin parts, 3 axes", analytic::thinParts(texel), res, "auto"},
                          {"torus at 64^2", ring, 64, "1"},
                          {"torus at 64^2, 3 axes", ring, 64, "3"},
                          {"sphere at 3^2", ball, 3, "1"},
                          {"sphere at 4^2, 3 axes", ball, 4, "3"},
                          {"sphere at 5^2", ball, 5, "1"}};
    // 1^2 and 2^2 leave no texel inside a padding of one: refused, not written as an atlas nothing reads.
    for (int tiny : {1, 2}) {
        s.resolution = tiny;
        s.padding_texels = 1;
        EXPECT_THROW(bake(ball, s), Error) << tiny;
    }
    const double views[][2] = {{0, 90}, {0, -90}, {0, 0}, {90, 0}, {37, 0.5}, {30, 20}, {-120, -35}};
    for (const Case& c : cases) {
        s.resolution = c.res;
        s.padding_texels = c.res < 8 ? 1 : 2;
        ASSERT_TRUE(parseAxes(c.axes, s));
        const BakeResult r = bake(c.mesh, s);
        const fs::path dir = fs::temp_directory_path() / ("impostor-march2-" + std::to_string(getpid()));
        SourceInfo src;
        src.path = c.name;
        src.format = "generated";
        fs::remove_all(dir);
        writeAtlas(dir.string(), r, s, src);
        libpreview::ImpostorRenderer renderer(dir.string());
        const libtrace::Scene scene(c.mesh, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
        for (libpreview::TextureFilter f : {libpreview::TextureFilter::Nearest, libpreview::TextureFilter::Smooth}) {
            size_t hier = 0, dense = 0, sixteen = 0, pixels = 0;
            for (const auto& v : views) {
                libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), v[0], v[1], 2.8 * renderer.radius());
                cam.width = cam.height = 96;
                const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, libpreview::RenderOptions{}.lighting);
                const size_t h = silhouetteErrors(renderer, ref, cam, f, libpreview::March::Hierarchical, 16);
                const size_t d = silhouetteErrors(renderer, ref, cam, f, libpreview::March::Linear, 1024);
                sixteen += silhouetteErrors(renderer, ref, cam, f, libpreview::March::Linear, 16);
                EXPECT_LE(h, d + 4 + d / 6) << c.name << " " << libpreview::filterName(f) << " view " << v[0] << "," << v[1];
                hier += h, dense += d, pixels += ref.covered.size();
            }
            std::printf("%-22s %-7s: pixels off the mesh's silhouette: hierarchical %zu, linear 1024 + 8 %zu, "
                        "linear 16 + 8 %zu (of %zu)\n", c.name.c_str(), libpreview::filterName(f), hier, dense,
                        sixteen, pixels);
        }
        fs::remove_all(dir);
    }
}

TEST(March, FramesAtTheAtlasBorderWalkTheirOwnTile) {
    // Six frames of the thin parts sliding along x and z, one axis at 48^2, tiled 3 x 2 (every tile on the
    // atlas's border, a gutter between them): each frame drawn by the hierarchical march against the
    // brute force on that frame's tile. A walk that read a neighbour's pyramid or texels would draw the
    // parts where another frame has them.
    const int res = 48;
    const double texel = 2.6 / (1.0 - 4.0 / res) / res;
    const libtrace::Mesh rest = analytic::thinParts(1.5 * texel);
    auto pose = [&](int k, libtrace::Mesh& m) {
        for (size_t i = 0; i < m.positions.size(); ++i)
            m.positions[i] = rest.positions[i] + glm::dvec3(0.06 * (k - 2.5), 0.0, -0.04 * (k - 2.5));
    };
    BakeSettings s;
    s.resolution = res;
    s.sphere = Sphere{glm::dvec3(0.0), 1.3};
    ASSERT_TRUE(parseAxes("1", s));
    const BakeResult r = bakeFrames(rest, 6, pose, {0.0, 0.1, 0.2, 0.3, 0.4, 0.5}, s);
    const fs::path dir = fs::temp_directory_path() / ("impostor-march3-" + std::to_string(getpid()));
    SourceInfo src;
    src.path = "sliding thin parts";
    src.format = "generated";
    writeAtlas(dir.string(), r, s, src);
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer(dir.string());
    ASSERT_EQ(renderer.atlas().frameCount(), 6);
    ASSERT_GE(renderer.atlas().layout.cols * renderer.atlas().layout.rows, 6);
    const LayerStack st = readAtlasLayers(renderer.atlas(), 0);
    const double views[][2] = {{30, 20}, {0, 90}, {100, -10}};
    for (int k = 0; k < 6; ++k)
        for (const auto& v : views) {
            libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), v[0], v[1], 3.0 * 1.3);
            cam.width = cam.height = 72;
            const Coverage h = compareCoverage(renderer, st, cam, libpreview::March::Hierarchical, 16, k);
            EXPECT_LE(h.missed + h.extra, 4u) << "frame " << k << " view " << v[0] << "," << v[1] << ": " << h.missed
                                              << " missed, " << h.extra << " extra";
        }
    fs::remove_all(dir);
}

TEST(March, LevelOfDetailFollowsTheScreenFootprint) {
    // RenderOptions::lod_pixels: where a pyramid block is at most that many pixels wide the walk tests it
    // whole instead of descending to its voxels. Closed-form checks: marchLevel's rule; every covered pixel's
    // level (PreviewFrame::levels) is the rule's for the texels per pixel the camera gives (between the
    // quad's nearest and farthest point: the bounding sphere's front and centre); the picture at verify's
    // 256^2 is the exact march's, pixel for pixel; at a few pixels wide the level-of-detail silhouette is
    // about as close to the real mesh's as the exact one's and the march reads fewer textures. The bound on
    // the silhouette: blocks at most half a pixel wide move it by less than a pixel, so pixels along it may
    // flip; 2 plus one in 40 covered pixels (about a quarter of the silhouette's) beyond the exact march's.
    // Measured, torus at 256^2, one axis / three axes, pixels off the mesh's silhouette with / without: 8 px
    // 1 / 0 and 1 / 0, 16 px 0 / 0 and 0 / 0, 32 px 6 / 6 and 5 / 5; fetches 1035 / 1184 (one axis, 8 px),
    // 1071 / 1441 (three axes, 8 px), 18993 / 18934 and 19852 / 22691 at 32 px.
    EXPECT_EQ(libpreview::marchLevel(1.9, 0.5, 9), 0);
    EXPECT_EQ(libpreview::marchLevel(4.0, 0.5, 9), 1);
    EXPECT_EQ(libpreview::marchLevel(1000.0, 0.5, 9), 8);
    EXPECT_EQ(libpreview::marchLevel(1e6, 1.0, 9), 9);
    EXPECT_EQ(libpreview::marchLevel(1e6, 0.0, 9), 0);
    libpreview::GlContext gl(64, 64);
    const libtrace::Mesh ring = analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32);
    for (const char* axes : {"1", "3"}) {
        BakeSettings s;
        s.sphere = Sphere{glm::dvec3(0.0), 1.0};
        s.resolution = 256;
        ASSERT_TRUE(parseAxes(axes, s));
        const auto baked = bakeWith(ring, s, "lod-torus");
        libpreview::ImpostorRenderer renderer(baked->dir.string());
        const Atlas& a = renderer.atlas();
        int top = 0;  // the pyramid's top level: its level 0 is the smallest power of two holding the tile
        while ((1 << top) < a.resolution) ++top;
        const libtrace::Scene scene(ring, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
        for (int size : {8, 16, 32, 256}) {
            libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), 30, 25, 3.0 * renderer.radius());
            cam.width = cam.height = size;
            libpreview::RenderOptions lod, exact;
            lod.count_fetches = exact.count_fetches = true;
            lod.lod_linear_pixels = exact.lod_linear_pixels = 0.0f;  // the walk at every size (the far march: below)
            exact.lod_pixels = 0.0f;
            const libpreview::PreviewFrame fl = renderer.render(cam, {libpreview::Instance{}}, lod);
            const libpreview::PreviewFrame fe = renderer.render(cam, {libpreview::Instance{}}, exact);
            const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, lod.lighting);
            // Texels per pixel at distance D: a pixel's width there over a texel's (the cube's side / res).
            const double per_pixel = 2.0 * std::tan(glm::radians(cam.fov_deg) / 2.0) / size;
            const double texel = 2.0 * a.half_size / a.resolution;
            const double D = 3.0 * renderer.radius(), R = renderer.radius();
            const int lo = libpreview::marchLevel((D - R) * per_pixel / texel, lod.lod_pixels, top);
            const int hi = libpreview::marchLevel(D * per_pixel / texel, lod.lod_pixels, top);
            size_t covered = 0, outside = 0, off_lod = 0, off_exact = 0, differ = 0;
            uint64_t fetch_lod = 0, fetch_exact = 0;
            for (size_t i = 0; i < ref.covered.size(); ++i) {
                off_lod += (ref.covered[i] != 0) != (fl.frame.covered[i] != 0);
                off_exact += (ref.covered[i] != 0) != (fe.frame.covered[i] != 0);
                differ += fl.frame.covered[i] != fe.frame.covered[i];
                fetch_lod += fl.fetches[i], fetch_exact += fe.fetches[i];
                if (!fe.frame.covered[i]) continue;
                EXPECT_EQ(fe.levels[i], 0);
                if (!fl.frame.covered[i]) continue;
                ++covered;
                outside += fl.levels[i] < lo || fl.levels[i] > hi;
            }
            std::printf("torus, %s axes, %3d px: levels %d to %d expected, %zu of %zu pixels outside; pixels off the "
                        "mesh's silhouette %zu (exact march %zu), %zu differ; fetches %llu (exact %llu)\n", axes, size,
                        lo, hi, outside, covered, off_lod, off_exact, differ, (unsigned long long)fetch_lod,
                        (unsigned long long)fetch_exact);
            EXPECT_EQ(outside, 0u) << axes << " " << size;
            if (size == 256) {
                EXPECT_EQ(hi, 0);
                EXPECT_EQ(differ, 0u) << "at verify's size the level of detail must leave the exact march alone";
                EXPECT_EQ(fetch_lod, fetch_exact);
            } else {
                EXPECT_GT(lo, 0) << size;
                EXPECT_LE(off_lod, off_exact + 2 + covered / 40) << axes << " " << size;
                // Three axes read fewer; one axis, whose voxel test is one column, about as many (a block's
                // two halves against the few voxels the walk would have visited).
                if (std::string(axes) == "3") EXPECT_LT(fetch_lod, fetch_exact) << size;
                else EXPECT_LE(double(fetch_lod), 1.02 * double(fetch_exact)) << size;
            }
        }
    }
}

TEST(March, FetchBudgetBoundsTheWorstPixel) {
    // RenderOptions::fetch_budget: past the budget the walk descends no further and tests each block of the
    // level it had reached that may hold solid as one segment (the columns under its midpoint), and at twice
    // the budget the ray misses, so no pixel of one instance reads more than twice the budget plus one
    // block's test and solve and the shading's reads at the hit (at most 16 here: a candidate's columns on
    // three axes and the surface lookup). Torus at 128^2 along three axes, 256^2 from a grazing view and an
    // oblique one, budget 24. Measured: the exact march's most per pixel 67 (grazing) and 84 (73 and 88 before
    // the view ray was clipped to the frame's box); budget 24: 55 and 59, 0.1 % and 0.4 % of the pixels cut, IoU with the exact coverage 0.9999 and 0.9998 (the bound,
    // 0.999, is five times the larger loss); budget 0 is the exact march (no pixel cut). The fallback before
    // (2026-12-24: a cut ray took the next block's entry as its hit) gave, at budget 32, 51 and 61 most,
    // IoU 0.999 and 0.996: the silhouette swelled where grazing rays were cut.
    libpreview::GlContext gl(64, 64);
    const libtrace::Mesh ring = analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32);
    BakeSettings s;
    s.sphere = Sphere{glm::dvec3(0.0), 1.0};
    s.resolution = 128;
    // (256^2 pictures of a 2.2 R view: the walk, whatever lod_linear_pixels says)
    ASSERT_TRUE(parseAxes("3", s));
    const auto baked = bakeWith(ring, s, "budget-torus");
    libpreview::ImpostorRenderer renderer(baked->dir.string());
    const double views[][2] = {{20.0, 3.0}, {30.0, 35.0}};
    const uint32_t kBudget = 24;
    for (const auto& v : views) {
        libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), v[0], v[1], 2.2 * renderer.radius());
        cam.width = cam.height = 256;
        libpreview::RenderOptions exact, budget;
        exact.count_fetches = budget.count_fetches = true;
        budget.fetch_budget = kBudget;
        const libpreview::PreviewFrame fe = renderer.render(cam, {libpreview::Instance{}}, exact);
        const libpreview::PreviewFrame fb = renderer.render(cam, {libpreview::Instance{}}, budget);
        uint32_t most_exact = 0, most_budget = 0;
        size_t cut = 0, both = 0, either = 0, cut_exact = 0;
        for (size_t i = 0; i < fe.fetches.size(); ++i) {
            most_exact = std::max(most_exact, fe.fetches[i]);
            most_budget = std::max(most_budget, fb.fetches[i]);
            cut += fb.budget_cut[i];
            cut_exact += fe.budget_cut[i];
            both += fe.frame.covered[i] && fb.frame.covered[i];
            either += fe.frame.covered[i] || fb.frame.covered[i];
        }
        const double iou = double(both) / double(std::max<size_t>(either, 1));
        std::printf("view %g,%g: most fetches per pixel %u exact, %u with a budget of %u (%zu pixels cut, %.1f %%); "
                    "IoU with the exact coverage %.4f\n", v[0], v[1], most_exact, most_budget, kBudget, cut,
                    100.0 * double(cut) / double(fe.fetches.size()), iou);
        EXPECT_EQ(cut_exact, 0u);
        EXPECT_GT(most_exact, 2u * kBudget + 16u) << "the case must be one the budget changes: the exact march exceeds its bound";
        EXPECT_LT(most_budget, most_exact);
        EXPECT_LE(most_budget, 2u * kBudget + 16u);
        EXPECT_GT(cut, 0u);
        EXPECT_GE(iou, 0.999);
    }
}

TEST(March, FarImpostorsTakeTheLinearMarch) {
    // RenderOptions::lod_linear_pixels (default 16): instances whose bounding sphere is at most that many
    // pixels across are drawn by the linear variant with two steps per pixel. Closed forms: the sphere's size
    // on screen (sphereScreenPixels) against the real sphere's rows in a reference render; in a picture of
    // one large and several small instances, exactly the small ones' pixels say kLinearLevel. Against the
    // real mesh, the far march's silhouette at 8 to 16 pixels is about the walk's (2 plus one in 40 covered
    // pixels, the bound of LevelOfDetailFollowsTheScreenFootprint), for both the thin parts (boards and rods
    // a texel thick) and a torus. Measured, far march / walk, 8, 12 and 16 px: thin parts 0 / 1, 0 / 1, 2 / 2
    // (of 7, 16 and 26 covered); torus along one axis 1 / 1, 1 / 1, 2 / 3; along three 1 / 1, 1 / 1, 1 / 1.
    // The far march shades with the layer its hit lies on alone (impostor_axes.glsl's farSurface), not the
    // walk's blend of the axes that see the surface within a texel: where all three cover, the mean normal
    // error (degrees) and albedo error (largest channel), far / walk, 8, 12, 16 px, measured (2026-12-25): thin
    // parts 43.5 / 44.5, 6.6 / 15.6, 22.0 / 20.3; tori within 0.15 of the walk's (1.4 to 6.2); a cube with a
    // colour per face, 3 axes, 4.17 / 0.08 and 0.038 / 0.002 at 8 px (one of its 22 pixels, on an edge, takes
    // the next face's normal and colour; the blend gave it half: 2.07 and 0.020), 0.08 / 0.08 and 0.002 / 0.002
    // at 12 and 16. The bounds, 5 degrees and 0.05 above the walk's, allow that pixel; the hit's axis mistaken
    // for the next one measured 13 to 67 degrees.
    libpreview::GlContext gl(64, 64);
    {
        libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 0, 0, 3.0);
        cam.width = cam.height = 100;
        const double expect = std::tan(std::asin(1.0 / 3.0)) / std::tan(glm::radians(20.0)) * 100.0;
        EXPECT_NEAR(libpreview::sphereScreenPixels(cam, glm::dmat4(1.0), glm::dvec3(0.0), 1.0), expect, 1e-9);
        const libtrace::Mesh ball = analytic::sphere(glm::dvec3(0.0), 1.0, 5);
        const libtrace::Scene scene(ball, libtrace::Placement{glm::dvec3(0.0), 1.0, glm::dvec3(0.0)});
        const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, libpreview::RenderOptions{}.lighting);
        int top = cam.height, bottom = -1;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x)
                if (ref.covered[size_t(y) * size_t(cam.width) + size_t(x)]) top = std::min(top, y), bottom = std::max(bottom, y);
        EXPECT_NEAR(double(bottom - top + 1), expect, 1.5) << "rows the real sphere covers";
        cam.ortho = true;
        cam.ortho_height = 4.0;
        EXPECT_NEAR(libpreview::sphereScreenPixels(cam, glm::scale(glm::dmat4(1.0), glm::dvec3(0.5)), glm::dvec3(0.0), 1.0),
                    25.0, 1e-9);
    }
    const double texel = 2.0 / (1.0 - 4.0 / 96) / 96;
    struct Case {
        const char* name;
        libtrace::Mesh mesh;
        const char* axes;
    };
    const Case cases[] = {{"thin parts, 3 axes", analytic::thinParts(texel), "auto"},
                          {"torus, 1 axis", analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32), "1"},
                          {"torus, 3 axes", analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32), "3"},
                          {"coloured cube", analytic::colouredCube(glm::dvec3(0.0), 0.5, 8), "3"}};
    for (const Case& c : cases) {
        BakeSettings s;
        s.sphere = Sphere{glm::dvec3(0.0), 1.0};
        s.resolution = 96;
        ASSERT_TRUE(parseAxes(c.axes, s));
        const auto baked = bakeWith(c.mesh, s, "far");
        libpreview::ImpostorRenderer renderer(baked->dir.string());
        const libtrace::Scene scene(c.mesh, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
        // One instance near (about 60 px across) and three far (about 12, 8 and 5 px) in a row: every pixel
        // of the far ones is the far march's, none of the near one's.
        {
            libtrace::Camera cam = libtrace::Camera::orbit(glm::dvec3(0.0), 0, 10, 6.0);
            cam.width = 160;
            cam.height = 120;
            std::vector<libpreview::Instance> row;
            const double xs[] = {-1.5, 1.2, 2.4, 3.2}, zs[] = {0.0, -20.0, -32.0, -55.0};
            for (int k = 0; k < 4; ++k)
                row.push_back(libpreview::Instance{glm::translate(glm::dmat4(1.0), glm::dvec3(xs[k], 0.0, zs[k])), 0});
            for (const libpreview::Instance& in : row)
                std::printf("%s: an instance %.1f px across\n", c.name, libpreview::sphereScreenPixels(cam, in.model, renderer.center(), renderer.radius()));
            const libpreview::PreviewFrame f = renderer.render(cam, row, libpreview::RenderOptions{});
            size_t far = 0, near = 0;
            for (size_t i = 0; i < f.levels.size(); ++i) {
                if (!f.frame.covered[i]) continue;
                if (f.levels[i] == libpreview::kLinearLevel) ++far;
                else ++near;
            }
            libpreview::RenderOptions one;
            one.lod_linear_pixels = 0.0f;
            const libpreview::PreviewFrame n = renderer.render(cam, {row[0]}, one);
            size_t near_alone = 0;
            for (uint8_t v : n.frame.covered) near_alone += v;
            std::printf("%s: %zu pixels by the walk (the near instance alone: %zu), %zu by the far march\n", c.name,
                        near, near_alone, far);
            EXPECT_GT(far, 10u) << c.name;
            EXPECT_NEAR(double(near), double(near_alone), 0.02 * double(near_alone) + 2.0) << c.name;
        }
        for (int size : {8, 12, 16}) {
            libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), 30, 25, 3.0 * renderer.radius());
            cam.width = cam.height = size;
            libpreview::RenderOptions far, walk;
            walk.lod_linear_pixels = 0.0f;
            ASSERT_LE(libpreview::sphereScreenPixels(cam, glm::dmat4(1.0), renderer.center(), renderer.radius()), far.lod_linear_pixels);
            const libpreview::PreviewFrame ff = renderer.render(cam, {libpreview::Instance{}}, far);
            const libpreview::PreviewFrame fw = renderer.render(cam, {libpreview::Instance{}}, walk);
            const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, far.lighting);
            size_t off_far = 0, off_walk = 0, covered = 0, linear = 0, both = 0;
            double angle_far = 0.0, angle_walk = 0.0;  // degrees from the mesh's normal, summed where all three cover
            double albedo_far = 0.0, albedo_walk = 0.0;  // the largest channel's difference from the mesh's, summed
            const auto degrees = [](const glm::vec3& a, const glm::vec3& b) {
                return glm::degrees(std::acos(std::clamp(double(glm::dot(a, b)), -1.0, 1.0)));
            };
            for (size_t i = 0; i < ref.covered.size(); ++i) {
                off_far += (ref.covered[i] != 0) != (ff.frame.covered[i] != 0);
                off_walk += (ref.covered[i] != 0) != (fw.frame.covered[i] != 0);
                covered += ref.covered[i] != 0;
                linear += ff.frame.covered[i] && ff.levels[i] == libpreview::kLinearLevel;
                if (ref.covered[i] && ff.frame.covered[i] && fw.frame.covered[i]) {
                    ++both;
                    angle_far += degrees(ff.frame.normal[i], ref.normal[i]);
                    angle_walk += degrees(fw.frame.normal[i], ref.normal[i]);
                    const auto off = [&](const glm::vec4& a) {
                        const glm::vec3 e = glm::abs(glm::vec3(a) - glm::vec3(ref.albedo[i]));
                        return double(std::max(e.x, std::max(e.y, e.z)));
                    };
                    albedo_far += off(ff.frame.albedo[i]);
                    albedo_walk += off(fw.frame.albedo[i]);
                }
            }
            angle_far /= double(std::max<size_t>(both, 1));
            angle_walk /= double(std::max<size_t>(both, 1));
            albedo_far /= double(std::max<size_t>(both, 1));
            albedo_walk /= double(std::max<size_t>(both, 1));
            std::printf("%-18s %2d px: pixels off the mesh's silhouette: far march %zu, walk %zu (of %zu covered); "
                        "mean over %zu pixels: normal error far march %.2f, walk %.2f degrees; albedo error %.4f, %.4f\n",
                        c.name, size, off_far, off_walk, covered, both, angle_far, angle_walk, albedo_far, albedo_walk);
            EXPECT_GT(linear, 0u) << c.name << " " << size;
            EXPECT_LE(off_far, off_walk + 2 + covered / 40) << c.name << " " << size;
            EXPECT_LE(angle_far, angle_walk + 5.0) << c.name << " " << size;
            EXPECT_LE(albedo_far, albedo_walk + 0.05) << c.name << " " << size;
        }
    }
}

TEST(March, TheViewRayIsClippedToTheDop) {
    // RenderOptions::dop_clip (default on, with the box proxy): the view ray is also clipped to the frame's
    // 26-DOP (libbake::dopSlabs), so rays through the box's empty corners miss at once and a linear march skips
    // its steps outside it. Everything the atlas holds lies inside, so the walk finds the same surface: the
    // same pixels covered, the same depth (1e-4 of it) and colour (one 8-bit step) with it and without, from
    // views along the axes and oblique; a linear march tests the same segments (it keeps the box's steps), so
    // only a segment the DOP cuts that reached a layer under its midpoint outside the DOP could move (none
    // measured). Rounded and man-made shapes, one axis and three; the fetches it saves are printed. Measured
    // (2026-12-25): 0 pixels differ in every case.
    libpreview::GlContext gl(64, 64);
    const double texel = 2.0 / (1.0 - 4.0 / 96) / 96;
    struct Case {
        const char* name;
        libtrace::Mesh mesh;
        const char* axes;
    };
    const Case cases[] = {{"torus, 1 axis", analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 32), "1"},
                          {"sphere, 3 axes", analytic::sphere(glm::dvec3(0.1, 0.0, -0.1), 0.8, 5), "3"},
                          {"coloured cube turned, 3 axes", analytic::turnedZ(analytic::colouredCube(glm::dvec3(0.0), 0.5, 4), 30.0, glm::dvec3(0.0)), "3"},
                          {"thin parts, 3 axes", analytic::thinParts(texel), "3"}};
    for (const Case& c : cases) {
        BakeSettings s;
        s.resolution = 96;
        ASSERT_TRUE(parseAxes(c.axes, s));
        const auto baked = bakeWith(c.mesh, s, std::string("dop"));
        libpreview::ImpostorRenderer renderer(baked->dir.string());
        for (libpreview::March march : {libpreview::March::Hierarchical, libpreview::March::Linear}) {
            size_t differ = 0, covered = 0;
            uint64_t fetches_on = 0, fetches_off = 0;
            const double views[][2] = {{0.0, 0.0}, {30.0, 20.0}, {120.0, -45.0}, {45.0, 89.0}, {-60.0, 35.0}};
            for (const auto& v : views) {
                libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), v[0], v[1], 2.6 * renderer.radius());
                cam.width = cam.height = 96;
                libpreview::RenderOptions on, off;
                on.march = off.march = march;
                on.count_fetches = off.count_fetches = true;
                off.dop_clip = false;
                const libpreview::PreviewFrame a = renderer.render(cam, {libpreview::Instance{}}, on);
                const libpreview::PreviewFrame b = renderer.render(cam, {libpreview::Instance{}}, off);
                for (size_t i = 0; i < a.frame.covered.size(); ++i) {
                    covered += b.frame.covered[i];
                    fetches_on += a.fetches[i];
                    fetches_off += b.fetches[i];
                    bool same = a.frame.covered[i] == b.frame.covered[i];
                    if (same && a.frame.covered[i]) {
                        same = std::abs(a.frame.distance[i] - b.frame.distance[i]) <= 1e-4f * b.frame.distance[i] &&
                               glm::all(glm::lessThanEqual(glm::abs(a.frame.color[i] - b.frame.color[i]), glm::vec3(1.0f / 255.0f)));
                    }
                    differ += !same;
                }
            }
            std::printf("%-30s %s: %zu of %zu covered pixels differ with the DOP; fetches %llu -> %llu\n", c.name,
                        march == libpreview::March::Linear ? "linear" : "walk  ", differ, covered,
                        (unsigned long long)fetches_off, (unsigned long long)fetches_on);
            EXPECT_GT(covered, 1000u) << c.name;
            EXPECT_EQ(differ, 0u) << c.name;
            EXPECT_LE(fetches_on, fetches_off) << c.name;
        }
    }
}

TEST(March, TheViewRayIsClippedToTheFrameBox) {
    // With the box proxy the view ray is clipped to the frame's box (impostor.frag's clipToFrameBox), where
    // everything the atlas holds lies: the walk draws the same pictures as without the clip (the sphere
    // proxy), and a linear march spends its steps across the box instead of the whole sphere. A flat plate
    // (0.05 thick, 1.6 across: its box is flat, but a view finds it with any step), the same tilted 35
    // degrees about z (its box about half the sphere) and a long rod (0.1 across, 1.8 long, tilted 30
    // degrees: a box a fraction of the sphere), along one axis at 128^2, linear 4 + 2, from the 28 default
    // views at 128^2. Measured (2026-12-24), mean IoU against the real mesh, clipped / not: the plate 0.998 /
    // 0.999, the tilted plate 0.920 / 0.908, the rod 0.690 / 0.343; the walk's covered pixels the same in
    // every view. The bounds: no loss on the plates (within 0.002 on the flat one), a fifth of IoU gained
    // on the rod.
    libpreview::GlContext gl(64, 64);
    struct Case {
        const char* name;
        libtrace::Mesh mesh;
        double gain;
    };
    const Case cases[] = {
        {"plate", analytic::cylinderY(glm::dvec3(0.0), 0.8, 0.05, 64), -0.002},
        {"tilted plate", analytic::turnedZ(analytic::cylinderY(glm::dvec3(0.0), 0.8, 0.05, 64), 35.0, glm::dvec3(0.0)), 0.0},
        {"rod", analytic::turnedZ(analytic::cylinderY(glm::dvec3(0.0), 0.05, 1.8, 24), 30.0, glm::dvec3(0.0)), 0.2},
    };
    for (const Case& c : cases) {
        BakeSettings s;
        s.resolution = 128;
        ASSERT_TRUE(parseAxes("1", s));
        const auto baked = bakeWith(c.mesh, s, std::string("clip-") + c.name);
        libpreview::ImpostorRenderer renderer(baked->dir.string());
        ASSERT_EQ(renderer.atlas().frame_bounds.size(), 1u);
        auto meanIou = [&](libpreview::Proxy proxy, libpreview::March march) {
            libpreview::VerifyOptions vo;
            vo.rig.width = vo.rig.height = 128;
            vo.render.proxy = proxy;
            vo.render.march = march;
            vo.render.linear_steps = 4;
            vo.render.binary_steps = 2;
            LoadedMesh lm;
            lm.mesh = c.mesh;
            const auto views = libpreview::verifyAtlas(renderer, staticFrames(std::move(lm)), vo).views;
            double sum = 0.0;
            for (const ViewMetrics& m : views) sum += m.iou;
            return sum / double(std::max<size_t>(views.size(), 1));
        };
        const double clipped = meanIou(libpreview::Proxy::Box, libpreview::March::Linear);
        const double whole = meanIou(libpreview::Proxy::Sphere, libpreview::March::Linear);
        std::printf("%s: linear 4 + 2, mean IoU %.3f clipped to the box, %.3f across the sphere\n", c.name, clipped, whole);
        EXPECT_GE(clipped, whole + c.gain) << c.name;
        // The walk: the same pixels covered with and without the clip, from views along the axes and oblique.
        size_t differ = 0, covered = 0;
        const double views[][2] = {{0.0, 0.0}, {30.0, 20.0}, {120.0, -45.0}, {45.0, 89.0}};
        for (const auto& v : views) {
            libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), v[0], v[1], 2.6 * renderer.radius());
            cam.width = cam.height = 128;
            libpreview::RenderOptions box, sphere;
            sphere.proxy = libpreview::Proxy::Sphere;
            const libpreview::PreviewFrame b = renderer.render(cam, {libpreview::Instance{}}, box);
            const libpreview::PreviewFrame sp = renderer.render(cam, {libpreview::Instance{}}, sphere);
            for (size_t i = 0; i < b.frame.covered.size(); ++i) {
                covered += sp.frame.covered[i];
                differ += b.frame.covered[i] != sp.frame.covered[i];
            }
        }
        EXPECT_GT(covered, 1000u) << c.name;
        EXPECT_EQ(differ, 0u) << c.name << ": the walk finds nothing outside the box";
    }
}

namespace {

// Rewrites the atlas in `dir` (read as `a`) with the occupancy pyramid and union grid of shape `legacy`, as a
// bake before 2026-12-25 stored them: the KTX2 files and the manifest's shader_data entries.
void rewriteWithOlderPyramid(const fs::path& dir, const Atlas& a, const PyramidShape& legacy, const std::string& what) {
    glm::ivec3 layers, base;
    const LayerStack joined = joinAxes(a, layers, base);
    const PyramidTextures old =
        pyramidTextures(a, joined, layers, base, storedReach(int(a.bakes.size())), 2048, nullptr, legacy);
    ASSERT_EQ(old.pyramid.width, legacy.size);
    writeKtx2((dir / "shader_pyramid.ktx2").string(), old.pyramid);
    nlohmann::json m;
    {
        std::ifstream in(dir / "manifest.json");
        m = nlohmann::json::parse(in);
    }
    nlohmann::json& sd = m["shader_data"];
    sd["pyramid"]["width"] = sd["pyramid"]["height"] = old.pyramid.width;
    sd["pyramid"]["levels"] = old.pyramid.levels.size();
    ASSERT_EQ(sd.contains("union_grid"), !old.union_grid.levels.empty()) << what;
    if (!old.union_grid.levels.empty()) {
        writeKtx2((dir / "shader_union_grid.ktx2").string(), old.union_grid);
        sd["union_grid"]["width"] = sd["union_grid"]["height"] = old.union_grid.width;
        sd["union_grid"]["depth"] = old.union_grid.depth;
        sd["union_grid"]["levels"] = old.union_grid.levels.size();
        sd["union_grid"]["first_level"] = old.union_first_level;
    }
    std::ofstream out(dir / "manifest.json");
    out << m.dump(2);
}

}  // namespace

TEST(March, PyramidsOfExactSizeDrawAsThePowerOfTwoOnes) {
    // The occupancy pyramid is the tile rounded up to a few top blocks (libbake::pyramidShape: 48 = 12 x 4,
    // 40 = 10 x 4, 64 = 16 x 4), where atlases written before 2026-12-25 store the next power of two with one
    // top block (64, 7 levels: 1.8 and 2.6 times the memory for 48 and 40), which readers still take. The
    // walk is exact on either, so both draw the same pictures byte for byte: one axis and three (the union grid on the
    // pyramid's levels), perspective and orthographic, nearest and smooth filtering. The atlas
    // is rewritten with the power-of-two pyramid as an older bake stored it (files and manifest).
    libpreview::GlContext gl(64, 64);
    const libtrace::Mesh mesh = analytic::merged(analytic::colouredCube(glm::dvec3(0.1, 0.0, 0.0), 0.5, 2),
                                                 analytic::torus(glm::dvec3(0.0, 0.2, 0.1), 0.6, 0.15, 48, 16));
    for (int res : {48, 40, 64})
        for (const char* axes : {"1", "3"}) {
            const std::string what = std::to_string(res) + "^2, " + axes + " axes";
            BakeSettings s;
            s.resolution = res;
            ASSERT_TRUE(parseAxes(axes, s));
            const auto baked = bakeWith(mesh, s, "npot-" + std::to_string(res) + "-" + axes);
            auto pictures = [&](int& fetches) {
                libpreview::ImpostorRenderer renderer(baked->dir.string());
                std::vector<std::vector<uint8_t>> out;
                fetches = 0;
                const double views[][2] = {{0.0, 0.0}, {30.0, 20.0}, {120.0, -45.0}, {45.0, 89.0}, {200.0, 10.0}};
                for (const auto& v : views)
                    for (bool ortho : {false, true})
                        for (libpreview::TextureFilter f : {libpreview::TextureFilter::Nearest, libpreview::TextureFilter::Smooth}) {
                            libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), v[0], v[1], 2.6 * renderer.radius());
                            cam.width = cam.height = 96;
                            cam.ortho = ortho;
                            cam.ortho_height = 2.2 * renderer.radius();
                            libpreview::RenderOptions o;
                            o.filter = f;
                            o.count_fetches = true;
                            const libpreview::PreviewFrame p = renderer.render(cam, {libpreview::Instance{}}, o);
                            out.push_back(p.rgba);
                            for (uint32_t n : p.fetches) fetches += int(n);
                        }
                return out;
            };
            const Atlas a = readAtlas(baked->dir.string());
            const PyramidShape exact = pyramidShape(res), legacy = pyramidShape(res, true);
            ASSERT_FALSE(exact == legacy) << what;
            ASSERT_EQ(readShaderData(a)->pyramids.pyramid.width, exact.size) << what;
            int exact_fetches = 0, legacy_fetches = 0;
            const auto exact_pictures = pictures(exact_fetches);

            // The atlas as a bake before 2026-12-25 wrote it: the power-of-two pyramid, its union grid.
            rewriteWithOlderPyramid(baked->dir, a, legacy, what);
            const Atlas b = readAtlas(baked->dir.string());
            EXPECT_EQ(storedPyramidShape(b), legacy) << what;
            EXPECT_EQ(readShaderData(b)->pyramids.pyramid.width, legacy.size) << what;
            // What info counts on the GPU for each (atlasGpuBytes, from the manifest) is what the GL holds.
            {
                libpreview::ImpostorRenderer old_renderer(baked->dir.string());
                EXPECT_EQ(atlasGpuBytes(b).bytes.total(), old_renderer.gpuBytes()) << what;
                EXPECT_EQ(atlasGpuBytes(a).bytes.total(), a.document["bytes"]["gpu"].get<uint64_t>()) << what;
                EXPECT_GT(atlasGpuBytes(b).bytes.pyramid, atlasGpuBytes(a).bytes.pyramid) << what;
            }
            const auto legacy_pictures = pictures(legacy_fetches);
            ASSERT_EQ(exact_pictures.size(), legacy_pictures.size());
            for (size_t i = 0; i < exact_pictures.size(); ++i)
                EXPECT_TRUE(exact_pictures[i] == legacy_pictures[i]) << what << ", picture " << i << " differs";
            std::printf("%s: pyramid %d^2 (%d levels) against %d^2 (%d): %d against %d fetches\n", what.c_str(), exact.size,
                        exact.levels, legacy.size, legacy.levels, exact_fetches, legacy_fetches);
        }
}
