// Every shared real model loads and bakes; facts from MODELS.md are checked on what we read.
#include <gtest/gtest.h>

#include <filesystem>

#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/error.h"
#include "libbake/load_mesh.h"
#include "libbake/topology.h"
#include "models.h"

using namespace libbake;

namespace {

struct ModelFact {
    const char* file;
    size_t triangles;      // MODELS.md, default scene
    glm::dvec3 bbox_size;  // MODELS.md, rest pose
};

const ModelFact kModels[] = {
    {"Box.glb", 12, {1, 1, 1}},
    {"Duck.glb", 4212, {1.655, 1.54, 1.153}},
    {"Fox.glb", 576, {25.19, 79.03, 154.7}},
    {"RiggedFigure.glb", 256, {1.179, 1.45, 0.3259}},
    {"SimpleSkin.gltf", 8, {1, 2, 0}},
    {"AnimatedMorphCube.glb", 12, {2, 2, 2}},
    {"MorphPrimitivesTest/MorphPrimitivesTest.gltf", 32, {1, 0.1, 1}},
    {"BoxAnimated.glb", 254, {1, 1, 1}},
    {"FlightHelmet/FlightHelmet.gltf", 94722, {0.3666, 0.716, 0.3716}},
    {"kenney/grass-trees-tall.glb", 472, {1.072, 0.7596, 1.006}},
    {"kenney/grass-small.glb", 72, {0.2477, 0.2581, 0.3129}},
    {"AlphaBlendModeTest.glb", 61, {8.6, 2.4, 1.3}},
    {"bun_zipper.ply", 69451, {0.1557, 0.1543, 0.1207}},
    {"bunny_closed.off", 6966, {0.1558, 0.1544, 0.1208}},
    {"spot/spot_triangulated.obj", 5856, {0.9431, 1.69, 1.718}},
};

void PrintTo(const ModelFact& f, std::ostream* os) {
    *os << f.file;
}

}  // namespace

class SharedModel : public ::testing::TestWithParam<ModelFact> {};

TEST_P(SharedModel, LoadsAsDescribedAndBakes) {
    REQUIRE_MODELS();
    const ModelFact& f = GetParam();
    LoadedMesh lm = loadMesh(modelPath(f.file));
    EXPECT_EQ(lm.mesh.triangleCount(), f.triangles);
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const auto& t : lm.mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            lo = glm::min(lo, lm.mesh.positions[t[k]]);
            hi = glm::max(hi, lm.mesh.positions[t[k]]);
        }
    glm::dvec3 size = hi - lo;
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(size[k], f.bbox_size[k], 0.002 * std::max(1.0, f.bbox_size[k]) + 1e-3) << k;

    BakeSettings s;
    s.resolution = 96;
    BakeResult r = bake(lm.mesh, s);
    EXPECT_GT(r.primary().stats.covered_texels, 0u);
    EXPECT_EQ(r.stack().layers % 2, 0);
    EXPECT_LE(r.stack().layers, 8);
    // Every texel has an even number of real layers below the sentinel, in increasing order.
    const LayerStack& st = r.stack();
    for (int y = 0; y < st.resolution; ++y)
        for (int x = 0; x < st.resolution; ++x) {
            int n = 0;
            float prev = -1.0f;
            for (int l = 0; l < st.layers; ++l) {
                float d = st.depth[st.index(l, x, y)];
                if (d < 1.0f) {
                    ++n;
                    ASSERT_GE(d, prev);
                    prev = d;
                }
            }
            ASSERT_EQ(n % 2, 0) << f.file << " texel " << x << "," << y;
        }
}

INSTANTIATE_TEST_SUITE_P(All, SharedModel, ::testing::ValuesIn(kModels), [](const auto& param) {
    std::string n = std::filesystem::path(param.param.file).stem().string();
    for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return n;
});

TEST(SharedModels, BoxIsExactlyTwoLayersWhereverItCovers) {
    REQUIRE_MODELS();
    LoadedMesh lm = loadMesh(modelPath("Box.glb"));
    for (int axis = 0; axis < 3; ++axis) {
        BakeSettings s;
        s.resolution = 256;
        s.axis = axis;
        BakeResult r = bake(lm.mesh, s);
        EXPECT_EQ(r.stack().layers, 2);
        EXPECT_EQ(r.primary().stats.max_depth_complexity, 2);
        EXPECT_EQ(r.primary().stats.open_surface_hits, 0u);
        ASSERT_EQ(r.primary().stats.depth_complexity_histogram.size(), 3u);
        EXPECT_EQ(r.primary().stats.depth_complexity_histogram[1], 0u);
        EXPECT_EQ(r.primary().stats.depth_complexity_histogram[2], r.primary().stats.covered_texels);
        // The unit box covers a (1 / (2H))^2 share of the cube's face.
        double side = 1.0 / (2.0 * r.volume.half_size) * 256.0;
        EXPECT_NEAR(double(r.primary().stats.covered_texels), side * side, 4.0 * side);
    }
}

TEST(SharedModels, AlphaMaskCutsHolesAndTexturesGiveColour) {
    REQUIRE_MODELS();
    LoadedMesh lm = loadMesh(modelPath("AlphaBlendModeTest.glb"));
    EXPECT_TRUE(lm.mesh.hasAlphaMask());
    EXPECT_TRUE(lm.mesh.hasColor());
    EXPECT_FALSE(lm.mesh.textures.empty());
    BakeSettings s;
    s.resolution = 128;
    s.axis = 2;
    BakeResult masked = bake(lm.mesh, s);
    for (auto& m : lm.mesh.materials) m.alpha_mode = libtrace::AlphaMode::Opaque;
    BakeResult opaque = bake(lm.mesh, s);
    // The masked cards stand in front of an opaque backdrop, so coverage is the same; crossings are not.
    EXPECT_LT(masked.primary().stats.hits, opaque.primary().stats.hits);
    EXPECT_LE(masked.primary().stats.covered_texels, opaque.primary().stats.covered_texels);
    EXPECT_TRUE(masked.has_albedo);
}

TEST(SharedModels, KennyTexturesLoadFromTheirFolder) {
    REQUIRE_MODELS();
    LoadedMesh lm = loadMesh(modelPath("kenney/grass-trees-tall.glb"));
    ASSERT_FALSE(lm.mesh.textures.empty()) << "colormap.png must load from kenney/Textures";
    BakeSettings s;
    s.resolution = 64;
    BakeResult r = bake(lm.mesh, s);
    ASSERT_TRUE(r.has_albedo);
    // A colormap palette: not one flat colour over the whole asset.
    glm::vec4 first(-1.0f);
    bool varied = false;
    for (size_t i = 0; i < r.stack().albedo.size(); ++i) {
        if (r.stack().depth[i] >= 1.0f) continue;
        if (first.x < 0.0f) first = r.stack().albedoAt(i);
        varied |= glm::length(r.stack().albedoAt(i) - first) > 0.05f;
    }
    EXPECT_TRUE(varied);
}

TEST(SharedModels, AtlasRoundTripsThroughTheFiles) {
    REQUIRE_MODELS();
    LoadedMesh lm = loadMesh(modelPath("Duck.glb"));
    const auto dir =
        std::filesystem::temp_directory_path() / ("impostor-roundtrip-" + std::to_string(::getpid()));
    for (DepthFormat f : {DepthFormat::U8, DepthFormat::U16, DepthFormat::F16, DepthFormat::F32})
        for (NormalFormat nf : {NormalFormat::Oct16, NormalFormat::Xyz8}) {
            BakeSettings s;
            s.resolution = 64;
            s.depth_format = f;
            s.normal_format = nf;
            BakeResult r = bake(lm.mesh, s);
            SourceInfo src = describeSource(modelPath("Duck.glb"));
            writeAtlas(dir.string(), r, s, src);
            LayerStack back = readAtlasLayers(readAtlas(dir.string()));
            ASSERT_EQ(back.layers, r.stack().layers);
            double worst = 0.0, worst_n = 0.0, worst_a = 0.0;
            for (size_t i = 0; i < back.depth.size(); ++i) {
                worst = std::max(worst, double(std::fabs(back.depth[i] - r.stack().depth[i])));
                if (r.stack().depth[i] < 1.0f) {
                    ASSERT_LT(back.depth[i], 1.0f) << "a layer read back as the sentinel";
                    worst_n =
                        std::max(worst_n, double(glm::length(back.normalAt(i) - r.stack().normalAt(i))));
                    worst_a =
                        std::max(worst_a, double(glm::length(back.albedoAt(i) - r.stack().albedoAt(i))));
                }
            }
            EXPECT_LE(worst, depthQuantum(f) * 0.5 + 1e-6) << depthFormatName(f);
            EXPECT_LT(worst_n, nf == NormalFormat::Oct16 ? 1e-3 : 1e-2) << normalFormatName(nf);
            EXPECT_LT(worst_a, 0.02);
        }
    std::filesystem::remove_all(dir);
}

// The topology of every shared model against MODELS.md's "Topology" column (meshinfo.py: vertices welded by
// position, boundary edges used by one triangle, non-manifold edges by more than two, components). Two
// models differ by definition, each stated: FlightHelmet's 85 pieces are 82 in MODELS.md, which joins pieces
// that touch at a vertex (ours join through edges: OpenMesh finds the one non-manifold vertex); grass-small's
// cards are modelled twice, facing both ways: we count 36 duplicate triangles and leave them out, so its
// edges are not non-manifold (MODELS.md: 50) and the cards' rims are boundary (8).
TEST(SharedModels, TopologyIsWhatModelsMdSays) {
    REQUIRE_MODELS();
    struct Fact {
        const char* file;
        uint64_t boundary, non_manifold, components;
    };
    const Fact facts[] = {{"Box.glb", 0, 0, 1},
                          {"Duck.glb", 0, 0, 1},
                          {"Fox.glb", 0, 0, 1},
                          {"RiggedFigure.glb", 0, 0, 1},
                          {"SimpleSkin.gltf", 10, 0, 1},
                          {"AnimatedMorphCube.glb", 0, 0, 1},
                          {"MorphPrimitivesTest/MorphPrimitivesTest.gltf", 16, 0, 1},
                          {"BoxAnimated.glb", 82, 133, 2},
                          {"FlightHelmet/FlightHelmet.gltf", 296, 0, 85},
                          {"kenney/grass-trees-tall.glb", 60, 0, 16},
                          {"kenney/grass-small.glb", 8, 0, 2},
                          {"AlphaBlendModeTest.glb", 69, 0, 19},
                          {"bun_zipper.ply", 223, 0, 1},
                          {"bunny_closed.off", 0, 0, 1},
                          {"spot/spot_triangulated.obj", 0, 0, 1}};
    for (const Fact& f : facts) {
        const Topology t = topologyOf(loadMesh(modelPath(f.file)).mesh);
        EXPECT_EQ(t.boundary_edges, f.boundary) << f.file;
        EXPECT_EQ(t.non_manifold_edges, f.non_manifold) << f.file;
        EXPECT_EQ(t.components, f.components) << f.file;
        EXPECT_EQ(t.degenerate_triangles, 0u) << f.file;  // MODELS.md names none in any model
        EXPECT_EQ(t.duplicate_triangles, std::string(f.file) == "kenney/grass-small.glb" ? 36u : 0u) << f.file;
        EXPECT_FALSE(t.insideOut()) << f.file;  // every closed model is wound outward
        if (f.boundary == 0 && f.non_manifold == 0) {
            EXPECT_GT(t.signed_volume, 0.0) << f.file;
        }
    }
    // The Stanford bunny's scan has five holes in its base; the hole-filled copy none.
    EXPECT_EQ(topologyOf(loadMesh(modelPath("bun_zipper.ply")).mesh).boundary_loops, 5u);
}
