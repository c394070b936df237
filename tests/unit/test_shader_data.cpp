// The shader's derived textures in the atlas (libbake/shader_data.h, manifest version 3): the bake derives
// them from exactly the layers a reader decodes (decodedLayers against readAtlasLayers, every encoding),
// what it stores is byte for byte what a renderer computes from the files (one axis, three axes, an animated
// clip), the manifest documents each file, and stored files that do not fit the atlas are refused naming
// the file.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "analytic.h"
#include "baked.h"
#include "libbake/bake_options.h"
#include "libbake/error.h"
#include "libbake/shader_data.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

nlohmann::json readJson(const fs::path& p) {
    std::ifstream f(p);
    return nlohmann::json::parse(f);
}

void expectSame(const Ktx2Image& a, const Ktx2Image& b, const std::string& what) {
    EXPECT_EQ(a.vk_format, b.vk_format) << what;
    EXPECT_EQ(a.width, b.width) << what;
    EXPECT_EQ(a.height, b.height) << what;
    EXPECT_EQ(a.depth, b.depth) << what;
    EXPECT_EQ(a.layers, b.layers) << what;
    EXPECT_TRUE(a.levels == b.levels) << what << ": the stored levels differ from the computed ones";
}

// Stored (readShaderData) against computed from the files, as a renderer of a version-2 atlas does.
void expectStoredIsComputed(const fs::path& dir, const std::string& what) {
    const Atlas a = readAtlas(dir.string());
    EXPECT_EQ(a.version, 3);
    const std::optional<ShaderData> stored = readShaderData(a);
    ASSERT_TRUE(stored) << what;
    glm::ivec3 layers, base;
    const LayerStack joined = joinAxes(a, layers, base);
    const ShaderData computed = computeShaderData(a, joined, layers, base);
    expectSame(stored->smooth_mask, computed.smooth_mask, what + " smooth_mask");
    expectSame(stored->normal_mips, computed.normal_mips, what + " normal_mips");
    expectSame(stored->bounds, computed.bounds, what + " bounds");
    expectSame(stored->pyramids.pyramid, computed.pyramids.pyramid, what + " pyramid");
    expectSame(stored->pyramids.union_grid, computed.pyramids.union_grid, what + " union_grid");
    EXPECT_EQ(stored->pyramids.union_first_level, computed.pyramids.union_first_level);
    EXPECT_EQ(stored->pyramids.reach, storedReach(int(a.bakes.size())));
}

libtrace::Mesh shape() {
    // Colours per face (albedo), a torus through a cube (several layers, shells), off-centre.
    return analytic::merged(analytic::colouredCube(glm::dvec3(0.1, 0.0, 0.0), 0.5, 2),
                            analytic::torus(glm::dvec3(0.0, 0.2, 0.1), 0.6, 0.15, 48, 16));
}

}  // namespace

TEST(ShaderData, DecodedLayersAreWhatTheReaderDecodesInEveryEncoding) {
    for (DepthFormat d : {DepthFormat::U8, DepthFormat::U16, DepthFormat::F16, DepthFormat::F32})
        for (NormalFormat n : {NormalFormat::Oct16, NormalFormat::Xyz8}) {
            BakeSettings s;
            s.resolution = 40;
            s.depth_format = d;
            s.normal_format = n;
            const std::string what = std::string(depthFormatName(d)) + "/" + normalFormatName(n);
            const BakeResult r = bake(shape(), s);
            auto b = bakeWith(shape(), s, "decoded-" + what.substr(0, 3) + normalFormatName(n));
            const LayerStack read = readAtlasLayers(readAtlas(b->dir.string()));
            const LayerStack mem = decodedLayers(r.primary().stack(), d, n);
            EXPECT_EQ(mem.layers, read.layers) << what;
            EXPECT_TRUE(mem.depth == read.depth) << what << ": depths differ from the files'";
            EXPECT_TRUE(mem.normal == read.normal) << what << ": normals differ from the files'";
            EXPECT_TRUE(mem.albedo == read.albedo) << what << ": albedo differs from the files'";
            ASSERT_FALSE(read.albedo.empty());
        }
}

TEST(ShaderData, WhatTheBakeStoresIsWhatARendererComputesFromTheFiles) {
    BakeSettings s;
    s.resolution = 48;
    s.axes_count = 1;
    auto one = bakeWith(shape(), s, "sd-one");
    expectStoredIsComputed(one->dir, "one axis");
    EXPECT_TRUE(readShaderData(readAtlas(one->dir.string()))->pyramids.union_grid.levels.empty());

    s.axes_count = 3;
    auto three = bakeWith(shape(), s, "sd-three");
    expectStoredIsComputed(three->dir, "three axes");
    const Atlas a = readAtlas(three->dir.string());
    ASSERT_EQ(a.bakes.size(), 3u);
    const ShaderData d = *readShaderData(a);
    EXPECT_FALSE(d.pyramids.union_grid.levels.empty());
    EXPECT_EQ(d.pyramids.pyramid.layers, 3);  // one slice per axis and frame

    // An animated clip: four frames tiled with gutters, the pyramid a slice per frame.
    const libtrace::Mesh rest = shape();
    auto pose = [&](int k, libtrace::Mesh& m) {
        for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = rest.positions[i] + glm::dvec3(0.05 * k, 0.0, 0.0);
    };
    s.axes_count = 1;
    s.resolution = 32;
    BakeResult r = bakeFrames(rest, 4, pose, {0.0, 0.1, 0.2, 0.3}, s);
    Baked clip;
    clip.dir = fs::temp_directory_path() / ("impostor-test-" + std::to_string(getpid()) + "-sd-clip");
    SourceInfo src;
    src.path = "clip";
    src.format = "generated";
    writeAtlas(clip.dir.string(), r, s, src);
    expectStoredIsComputed(clip.dir, "clip");
    EXPECT_EQ(readShaderData(readAtlas(clip.dir.string()))->pyramids.pyramid.layers, 4);
}

TEST(ShaderData, TheManifestDocumentsEachFile) {
    BakeSettings s;
    s.resolution = 32;
    s.axes_count = 2;
    auto b = bakeWith(shape(), s, "sd-manifest");
    const nlohmann::json m = readJson(b->dir / "manifest.json");
    EXPECT_EQ(m["version"], 3);
    const nlohmann::json& sd = m["shader_data"];
    for (const char* key : {"smooth_mask", "normal_mips", "pyramid", "union_grid", "bounds"}) {
        ASSERT_TRUE(sd.contains(key)) << key;
        const nlohmann::json& e = sd[key];
        EXPECT_TRUE(fs::is_regular_file(b->dir / e["file"].get<std::string>())) << key;
        EXPECT_EQ(e["format"], vkFormatName(e["vk_format"].get<uint32_t>())) << key;
        EXPECT_GT(e["bytes"].get<uint64_t>(), 0u) << key;
        EXPECT_EQ(e["file_bytes"].get<uint64_t>(), fs::file_size(b->dir / e["file"].get<std::string>())) << key;
        EXPECT_FALSE(e["description"].get<std::string>().empty()) << key;
    }
    EXPECT_EQ(sd["pyramid"]["reach"], "smooth");  // several axes: the smooth filter is the default
    EXPECT_EQ(sd["pyramid"]["format"], "R16G16B16A16_UNORM");
    EXPECT_EQ(sd["union_grid"]["format"], "R8_UNORM");
    EXPECT_TRUE(sd["union_grid"].contains("first_level"));
}

TEST(ShaderData, StoredFilesThatDoNotFitTheAtlasAreRefusedNamingTheFile) {
    BakeSettings s;
    s.resolution = 32;
    s.axes_count = 2;
    auto b = bakeWith(shape(), s, "sd-refuse");
    auto reason = [&](const std::function<void(nlohmann::json&)>& edit) -> std::pair<std::string, std::string> {
        nlohmann::json m = readJson(b->dir / "manifest.json");
        const nlohmann::json saved = m;
        edit(m);
        std::ofstream(b->dir / "manifest.json") << m.dump(2);
        std::pair<std::string, std::string> out;
        try {
            readShaderData(readAtlas(b->dir.string()));
        } catch (const Error& e) {
            EXPECT_EQ(e.code(), ErrorCode::BadAtlas) << e.what();
            out = {e.file(), e.what()};
        }
        std::ofstream(b->dir / "manifest.json") << saved.dump(2);
        return out;
    };
    // A pyramid file of another atlas's size.
    fs::copy_file(b->dir / "shader_pyramid.ktx2", b->dir / "saved.ktx2");
    Ktx2Image small = readKtx2((b->dir / "shader_pyramid.ktx2").string());
    small.width = small.height = 16;
    small.levels.pop_back();
    for (int k = 0; k < int(small.levels.size()); ++k) small.levels[size_t(k)].resize(small.levelBytes(k));
    writeKtx2((b->dir / "shader_pyramid.ktx2").string(), small);
    auto [file, why] = reason([](nlohmann::json&) {});
    EXPECT_NE(file.find("shader_pyramid.ktx2"), std::string::npos) << file;
    EXPECT_NE(why.find("this atlas needs"), std::string::npos) << why;
    fs::rename(b->dir / "saved.ktx2", b->dir / "shader_pyramid.ktx2");

    EXPECT_NE(reason([](nlohmann::json& m) { m["shader_data"]["pyramid"]["file"] = "../../etc/passwd"; }).second.find("must be"),
              std::string::npos);
    EXPECT_NE(reason([](nlohmann::json& m) { m["shader_data"]["pyramid"]["reach"] = "own"; }).second.find("reach"),
              std::string::npos);
    EXPECT_NE(reason([](nlohmann::json& m) { m["shader_data"]["union_grid"]["width"] = 3; }).second.find("union_grid.width"),
              std::string::npos);
    EXPECT_NE(reason([](nlohmann::json& m) { m["shader_data"].erase("normal_mips"); }).second.find("normal_mips"),
              std::string::npos);
    fs::remove(b->dir / "shader_smooth_mask.ktx2");
    EXPECT_NE(reason([](nlohmann::json&) {}).first.find("shader_smooth_mask.ktx2"), std::string::npos);
    // Without the block (a version-2 atlas) there is nothing stored: a renderer computes it.
    nlohmann::json m = readJson(b->dir / "manifest.json");
    m.erase("shader_data");
    m["version"] = 2;
    std::ofstream(b->dir / "manifest.json") << m.dump(2);
    EXPECT_FALSE(readShaderData(readAtlas(b->dir.string())));
}

TEST(ShaderData, TheDopHoldsTheSurfaceAndFitsASphereToWithinTexels) {
    // dopSlabs (the 26-DOP the preview clips the view ray to, beside the box): along each of its ten
    // directions n (texture space p, in the cube [0, 1]^3), every vertex of the mesh lies within its slab, and
    // for a sphere the slab is the sphere's own extent, n . c +- r |n|, widened by the texel along each axis
    // that the preview adds (|n|_1 texels) plus what a column's cell adds (its square and its layers' span).
    // Measured at 64^2, one axis and three, off centre: 2.48-2.57 texels beyond the sphere along the edge
    // directions (|n|_1 = 2), 3.98 along the corner ones (3); the bounds: at least the widening, at most 1.5
    // times it (a DOP without the widening, or the box alone, fails them).
    for (const char* axes : {"1", "3"}) {
        BakeSettings s;
        s.resolution = 64;
        ASSERT_TRUE(parseAxes(axes, s));
        const glm::dvec3 centre(0.2, -0.1, 0.05);
        const double r = 0.7;
        const libtrace::Mesh ball = analytic::sphere(centre, r, 5);
        const auto b = bakeWith(ball, s, std::string("dop") + axes);
        const Atlas a = readAtlas(b->dir.string());
        glm::ivec3 layers, base;
        const LayerStack joined = joinAxes(a, layers, base);
        const std::array<float, 20> dop = dopSlabs(a, joined, layers, base, 0);
        // As the preview uploads it: boundsTexture's row, then the slabs; a texture of another shape refused.
        const Ktx2Image box = boundsTexture(a, joined, layers, base), row = withDopSlabs(a, joined, layers, base, box);
        ASSERT_EQ(row.width, 8);
        ASSERT_EQ(row.levels.at(0).size(), 32 * sizeof(float));
        EXPECT_EQ(std::memcmp(row.levels[0].data(), box.levels.at(0).data(), 12 * sizeof(float)), 0);
        EXPECT_EQ(std::memcmp(row.levels[0].data() + 12 * sizeof(float), dop.data(), 20 * sizeof(float)), 0);
        Ktx2Image narrow = box;
        narrow.width = 2;
        EXPECT_THROW(withDopSlabs(a, joined, layers, base, narrow), std::invalid_argument);
        const glm::ivec3 primary = a.primary().axes;
        const auto toP = [&](const glm::dvec3& v) {
            const glm::dvec3 c = (v - a.center) / (2.0 * a.half_size) + 0.5;
            return glm::dvec3(c[primary.x], c[primary.y], c[primary.z]);
        };
        const double texel = 1.0 / a.resolution, rc = r / (2.0 * a.half_size);
        const glm::dvec3 pc = toP(centre);
        for (int i = 0; i < 10; ++i) {
            const glm::dvec3 n(kDopDirections[i][0], kDopDirections[i][1], kDopDirections[i][2]);
            const int lo = i < 8 ? (i / 4) * 8 + i % 4 : 16 + i - 8, hi = lo + (i < 8 ? 4 : 2);
            double least = 1e300, most = -1e300;
            for (const glm::dvec3& v : ball.positions) {
                least = std::min(least, glm::dot(n, toP(v)));
                most = std::max(most, glm::dot(n, toP(v)));
            }
            EXPECT_LE(double(dop[lo]), least) << axes << " axes, direction " << i;
            EXPECT_GE(double(dop[hi]), most) << axes << " axes, direction " << i;
            const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
            const double extent_lo = glm::dot(n, pc) - rc * glm::length(n), extent_hi = glm::dot(n, pc) + rc * glm::length(n);
            const double slack_lo = extent_lo - double(dop[lo]), slack_hi = double(dop[hi]) - extent_hi;
            std::printf("%s axes, direction %d: the slab beyond the sphere by %.2f and %.2f texels (|n|_1 %.0f)\n", axes, i,
                        slack_lo / texel, slack_hi / texel, l1);
            EXPECT_GE(slack_lo, l1 * texel * 0.99) << axes << " axes, direction " << i;
            EXPECT_GE(slack_hi, l1 * texel * 0.99) << axes << " axes, direction " << i;
            EXPECT_LE(slack_lo, 1.5 * l1 * texel) << axes << " axes, direction " << i;
            EXPECT_LE(slack_hi, 1.5 * l1 * texel) << axes << " axes, direction " << i;
        }
    }
}
