// The proxy (issue 22): each instance's quad covers the projection of its frame's box (the manifest's
// frames.list[].bounds) instead of the bounding sphere's square. Nothing of the real mesh may fall outside
// it: for every shared model, from 200 directions (a Fibonacci sphere) at 3 R and 1.4 R, perspective, and 20
// orthographic, every pixel the real mesh covers (libtrace's reference render) must be one an impostor
// fragment ran on (PreviewFrame::fragments); animated models for several frames of their clip. The
// fragments the box saves against the sphere's square are printed (what it is for). The view ray's clip to
// each frame's 26-DOP (RenderOptions::dop_clip, libbake::dopSlabs) cuts nothing the march finds: from every
// fifth direction, the same pixels covered with it and without.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/frames.h"
#include "libbake/load_mesh.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libtrace/reference_render.h"
#include "models.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

struct ProxyCase {
    const char* file;
    int frames;  // 1: static (rest pose); more: that many frames of the first clip
};

// Every shared model the verify bounds list, the animated ones through their clip as well.
const ProxyCase kCases[] = {
    {"Box.glb", 1},
    {"Duck.glb", 1},
    {"bunny_closed.off", 1},
    {"bun_zipper.ply", 1},
    {"spot/spot_triangulated.obj", 1},
    {"MorphPrimitivesTest/MorphPrimitivesTest.gltf", 1},
    {"FlightHelmet/FlightHelmet.gltf", 1},
    {"kenney/grass-trees-tall.glb", 1},
    {"kenney/grass-small.glb", 1},
    {"AlphaBlendModeTest.glb", 1},
    {"Fox.glb", 4},
    {"RiggedFigure.glb", 3},
    {"AnimatedMorphCube.glb", 3},
    {"BoxAnimated.glb", 3},
};

void PrintTo(const ProxyCase& c, std::ostream* os) {
    *os << c.file;
}

}  // namespace

class ProxyCoverage : public ::testing::TestWithParam<ProxyCase> {};

TEST_P(ProxyCoverage, HoldsTheRealSilhouetteFromEveryDirection) {
    REQUIRE_MODELS();
    const ProxyCase& c = GetParam();
    FrameSet set;
    if (c.frames > 1) {
        FrameRequest rq;
        rq.frames = c.frames;
        set = openGltfAnimation(modelPath(c.file), rq);
    } else {
        set = staticFrames(loadMesh(modelPath(c.file)));
    }
    BakeSettings s;
    s.resolution = 128;
    const BakeResult r = bakeFrames(set.first.mesh, int(set.times.size()), set.pose, set.times, s);
    ASSERT_EQ(r.frame_bounds.size(), set.times.size());
    const fs::path dir = fs::temp_directory_path() / ("impostor-proxy-" + std::to_string(getpid()));
    fs::remove_all(dir);
    writeAtlas(dir.string(), r, s, describeSource(modelPath(c.file)));
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer(dir.string());  // reads the folder again for other filters: kept till the end
    ASSERT_EQ(renderer.atlas().frame_bounds.size(), set.times.size());
    libpreview::RenderOptions box, sphere;
    box.count_fetches = sphere.count_fetches = true;
    sphere.proxy = libpreview::Proxy::Sphere;

    libpreview::RenderOptions no_dop = box;
    no_dop.dop_clip = false;
    size_t views = 0, silhouette = 0, outside = 0, dop_views = 0, dop_differ = 0;
    uint64_t box_fragments = 0, sphere_fragments = 0;
    libtrace::Mesh posed = set.first.mesh;
    for (int k = 0; k < int(set.times.size()); ++k) {
        if (k > 0) set.pose(k, posed);
        const libtrace::Scene scene(posed, libtrace::Placement{renderer.center(), 1.0 / renderer.radius(), glm::dvec3(0.0)});
        auto check = [&](const libtrace::Camera& cam, bool dop) {
            const libpreview::PreviewFrame b = renderer.render(cam, {libpreview::Instance{glm::dmat4(1.0), k}}, box);
            if (dop) {
                const libpreview::PreviewFrame n = renderer.render(cam, {libpreview::Instance{glm::dmat4(1.0), k}}, no_dop);
                for (size_t i = 0; i < n.frame.covered.size(); ++i) dop_differ += n.frame.covered[i] != b.frame.covered[i];
                ++dop_views;
            }
            const libpreview::PreviewFrame sp = renderer.render(cam, {libpreview::Instance{glm::dmat4(1.0), k}}, sphere);
            const libtrace::GBuffer ref = libtrace::renderReference(scene, cam, box.lighting);
            for (size_t i = 0; i < ref.covered.size(); ++i) {
                silhouette += ref.covered[i];
                outside += ref.covered[i] && b.fragments[i] == 0;
                box_fragments += b.fragments[i];
                sphere_fragments += sp.fragments[i];
            }
            ++views;
        };
        const int directions = c.frames > 1 ? 50 : 200;  // per frame of a clip
        for (int i = 0; i < directions; ++i) {
            const double z = 1.0 - (i + 0.5) / (directions / 2.0), el = glm::degrees(std::asin(z)),
                         az = std::fmod(i * 137.50776, 360.0);
            for (double dist : {3.0, 1.4}) {
                libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), az, el, dist * renderer.radius());
                cam.width = cam.height = 64;
                cam.fov_deg = 40.0;
                check(cam, i % 5 == 0);
            }
            if (i % 10 == 0) {
                libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), az, el, 3.0 * renderer.radius());
                cam.width = cam.height = 64;
                cam.ortho = true;
                cam.ortho_height = 2.2 * renderer.radius();
                check(cam, true);
            }
        }
    }
    std::printf("%s: %zu views, %zu silhouette pixels, %zu outside the box proxy; fragments box %llu, sphere %llu "
                "(%.2f); %zu pixels of %zu views differ without the DOP\n",
                c.file, views, silhouette, outside, (unsigned long long)box_fragments,
                (unsigned long long)sphere_fragments, double(box_fragments) / double(std::max<uint64_t>(1, sphere_fragments)),
                dop_differ, dop_views);
    fs::remove_all(dir);
    EXPECT_GT(silhouette, 0u);
    EXPECT_EQ(outside, 0u) << c.file;
    EXPECT_GT(dop_views, 0u);
    EXPECT_EQ(dop_differ, 0u) << c.file << ": the DOP cut a pixel the march finds";
    EXPECT_LE(box_fragments, sphere_fragments) << c.file;
}

INSTANTIATE_TEST_SUITE_P(All, ProxyCoverage, ::testing::ValuesIn(kCases), [](const auto& param) {
    std::string n = fs::path(param.param.file).stem().string();
    for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return n;
});
