// Block-compressed maps (--textures bc and astc, libbake/block_compression.h): the KTX2 bytes of the BC and
// ASTC formats against the specification written out by hand, each encoder's decode error within the bound its block
// layout allows (and why), masked texels left out of the fit, and an atlas baked with BC normals and albedo:
// what every reader decodes is what the bake derived its shader data from, the depth is untouched, the
// normals and albedo stay within their bounds of the PNG atlas's, bytes.gpu is the formula's, and files
// that do not fit the manifest are refused naming the file.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "analytic.h"
#include "baked.h"
#include "libbake/block_compression.h"
#include "libbake/error.h"
#include "libbake/gpu_bytes.h"
#include "libbake/ktx2.h"
#include "libbake/shader_data.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

uint32_t word(const std::string& b, size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}

nlohmann::json readJson(const fs::path& p) {
    std::ifstream f(p);
    return nlohmann::json::parse(f);
}

void writeJson(const fs::path& p, const nlohmann::json& j) { std::ofstream(p) << j.dump(2); }

double angleDeg(glm::vec3 a, glm::vec3 b) {
    return glm::degrees(std::acos(std::clamp(double(glm::dot(glm::normalize(a), glm::normalize(b))), -1.0, 1.0)));
}

libtrace::Mesh shape() {
    // Colours per face (albedo), a torus through a cube (several layers), off-centre.
    return analytic::merged(analytic::colouredCube(glm::dvec3(0.1, 0.0, 0.0), 0.5, 2),
                            analytic::torus(glm::dvec3(0.0, 0.2, 0.1), 0.6, 0.15, 48, 16));
}

// What both block encodings hold an atlas of shape() to against its PNG atlas (the bounds and their reasons
// at the callers): every axis's depth exact; normal error percentiles below `normal` (median, 95th, 99th,
// worst, degrees); at most 5 % of albedo texels off by more than 0.05 (per-face colours: a face's block is
// one colour); the shader data derived from what the reader decodes, the normals holding their own mips;
// bytes.gpu the formula's, depth as PNG's, the normals a little over a quarter of PNG's (the smallest mips
// take a whole 16-byte block each) and the albedo 1 / `albedo_share` of it.
void expectBlockAtlasNearPng(const fs::path& png_dir, const fs::path& block_dir, const double (&normal)[4],
                             int albedo_share) {
    const Atlas ap = readAtlas(png_dir.string()), ab = readAtlas(block_dir.string());
    ASSERT_EQ(ab.bakes.size(), 3u);
    for (size_t k = 0; k < 3; ++k) {
        const LayerStack p = readAtlasLayers(ap, k), b = readAtlasLayers(ab, k);
        ASSERT_EQ(p.layers, b.layers);
        EXPECT_TRUE(p.depth == b.depth) << "depth stays PNG, exact";
        std::vector<double> err;
        size_t albedo_bad = 0, covered = 0;
        for (size_t i = 0; i < p.depth.size(); ++i) {
            if (p.depth[i] >= 1.0f) continue;
            ++covered;
            err.push_back(angleDeg(p.normalAt(i), b.normalAt(i)));
            albedo_bad += glm::length(glm::vec3(p.albedoAt(i) - b.albedoAt(i))) > 0.05f;
        }
        ASSERT_GT(covered, 1000u);
        std::sort(err.begin(), err.end());
        EXPECT_LT(err[err.size() / 2], normal[0]) << "axis " << k;
        EXPECT_LT(err[err.size() * 95 / 100], normal[1]) << "axis " << k;
        EXPECT_LT(err[err.size() * 99 / 100], normal[2]) << "axis " << k;
        EXPECT_LT(err.back(), normal[3]) << "axis " << k;
        EXPECT_LT(double(albedo_bad), 0.05 * double(covered)) << "axis " << k << ": albedo off by more than 0.05";
    }
    const std::optional<ShaderData> stored = readShaderData(ab);
    ASSERT_TRUE(stored);
    EXPECT_TRUE(stored->normal_mips.levels.empty());
    glm::ivec3 layers, base;
    const LayerStack joined = joinAxes(ab, layers, base);
    const ShaderData computed = computeShaderData(ab, joined, layers, base);
    EXPECT_TRUE(stored->smooth_mask.levels == computed.smooth_mask.levels);
    EXPECT_TRUE(stored->pyramids.pyramid.levels == computed.pyramids.pyramid.levels);
    EXPECT_EQ(int(readBlockMap(ab, 1, "normal").levels.size()), 1 + normalMipCount(ab.width, ab.height));
    const nlohmann::json mp = readJson(png_dir / "manifest.json"), mb = readJson(block_dir / "manifest.json");
    std::vector<int> axis_layers;
    for (const AtlasAxis& a : ab.bakes) axis_layers.push_back(a.layers);
    const GpuBytes g = gpuBytes(ab.width, ab.height, ab.resolution, 1, axis_layers, ab.depth_format, true, true,
                                ab.normal_blocks, ab.albedo_blocks);
    EXPECT_EQ(mb["bytes"]["gpu"].get<uint64_t>(), g.total());
    EXPECT_EQ(mb["bytes"]["gpu_maps"]["depth"], mp["bytes"]["gpu_maps"]["depth"]);
    EXPECT_LT(mb["bytes"]["gpu_maps"]["normal"].get<uint64_t>() * 4, mp["bytes"]["gpu_maps"]["normal"].get<uint64_t>() * 101 / 100);
    EXPECT_EQ(mb["bytes"]["gpu_maps"]["albedo"].get<uint64_t>() * uint64_t(albedo_share),
              mp["bytes"]["gpu_maps"]["albedo"].get<uint64_t>());
}

}  // namespace

TEST(BlockCompression, Ktx2HeaderAndDescriptorOfEachBlockFormatAreTheSpecifications) {
    // Data Format 1.3 section 5 (basic block) with the values chapter 20-21 and KTX 2.0's vkFormat table give:
    // model BC1A 128, BC3 130, BC4 131, BC5 132; texelBlockDimension 3,3 (4 x 4 stored minus one); bytesPlane0
    // the block's bytes; one sample per 64-bit half: bitLength 63, the model's channel, upper 0xFFFFFFFF.
    struct Want {
        VkFormat f;
        uint32_t model, transfer, block;
        std::vector<uint32_t> channels;  // channelType byte per sample (channel | qualifiers)
    };
    const Want wants[] = {{VkFormat::BC1_RGBA_SRGB_BLOCK, 128, 2, 8, {1}},
                          {VkFormat::BC3_SRGB_BLOCK, 130, 2, 16, {15 | 0x10, 0}},
                          {VkFormat::BC4_UNORM_BLOCK, 131, 1, 8, {0}},
                          {VkFormat::BC5_UNORM_BLOCK, 132, 1, 16, {0, 1}}};
    for (const Want& w : wants) {
        Ktx2Image img;
        img.vk_format = uint32_t(w.f);
        img.width = 10, img.height = 6, img.layers = 3;  // 3 x 2 blocks a layer: partial blocks round up
        img.levels.emplace_back(size_t(3 * 2 * 3) * w.block, uint8_t(7));
        img.levels.emplace_back(size_t(2 * 1 * 3) * w.block, uint8_t(9));  // 5 x 3
        ASSERT_EQ(img.levelBytes(0), 3u * 2u * 3u * w.block);
        const std::string b = serializeKtx2(img, 0);
        EXPECT_EQ(word(b, 12), uint32_t(w.f));
        EXPECT_EQ(word(b, 16), 1u) << "typeSize of a block format";
        const uint32_t dfd = word(b, 48);
        const size_t samples = w.channels.size();
        EXPECT_EQ(word(b, dfd), 4 + 24 + 16 * samples);                       // dfdTotalSize
        EXPECT_EQ(word(b, dfd + 4), 0u);                                      // Khronos, basic
        EXPECT_EQ(word(b, dfd + 8), 2u | uint32_t(24 + 16 * samples) << 16);  // version 2, block size
        EXPECT_EQ(word(b, dfd + 12), w.model | 1u << 8 | w.transfer << 16);
        EXPECT_EQ(word(b, dfd + 16), 0x0303u);
        EXPECT_EQ(word(b, dfd + 20), w.block);
        for (size_t s = 0; s < samples; ++s) {
            const size_t at = dfd + 28 + 16 * s;
            EXPECT_EQ(word(b, at), uint32_t(64 * s) | 63u << 16 | w.channels[s] << 24) << vkFormatName(uint32_t(w.f));
            EXPECT_EQ(word(b, at + 8), 0u);
            EXPECT_EQ(word(b, at + 12), 0xFFFFFFFFu);
        }
        // Level 1 (uncompressed) starts at a multiple of lcm(block, 4) and both read back, with and without
        // Zstandard.
        EXPECT_EQ(word(b, 80 + 24) % w.block, 0u);
        for (int z : {0, 5}) {
            const Ktx2Image back = parseKtx2(serializeKtx2(img, z), "bc.ktx2");
            EXPECT_EQ(back.vk_format, img.vk_format);
            EXPECT_TRUE(back.levels == img.levels);
        }
    }
}

TEST(BlockCompression, DecodeErrorStaysWithinWhatEachBlockLayoutAllows) {
    std::mt19937 rng(23);
    // BC4 / BC5: per channel 8 values evenly between two 8-bit endpoints (half a step: range / 14), or 6 and
    // the exact 0 and 255 (half a step: range / 10); libsquish keeps the mode of lower squared error, so a
    // texel is at most range / 10 from its value, plus the endpoints' own rounding (1): random blocks of
    // every range.
    for (int trial = 0; trial < 400; ++trial) {
        uint8_t px[64];
        const int lo = int(rng() % 256), span = int(rng() % (256 - lo));
        int mn[2] = {255, 255}, mx[2] = {0, 0};
        for (int t = 0; t < 16; ++t)
            for (int c = 0; c < 4; ++c) {
                px[4 * t + c] = uint8_t(c < 2 ? lo + int(rng() % uint32_t(span + 1)) : 0);
                if (c < 2) mn[c] = std::min(mn[c], int(px[4 * t + c])), mx[c] = std::max(mx[c], int(px[4 * t + c]));
            }
        for (VkFormat f : {VkFormat::BC4_UNORM_BLOCK, VkFormat::BC5_UNORM_BLOCK}) {
            const std::vector<uint8_t> blocks = compressBlocks(px, 4, 4, uint32_t(f));
            ASSERT_EQ(blocks.size(), vkFormatTexelBytes(uint32_t(f)));
            const std::vector<uint8_t> back = decompressBlocks(blocks.data(), 4, 4, uint32_t(f));
            for (int c = 0; c < (f == VkFormat::BC5_UNORM_BLOCK ? 2 : 1); ++c) {
                const double bound = (mx[c] - mn[c]) / 10.0 + 1.0;
                for (int t = 0; t < 16; ++t)
                    ASSERT_LE(std::abs(int(back[4 * t + c]) - int(px[4 * t + c])), bound)
                        << vkFormatName(uint32_t(f)) << " channel " << c << " range " << mn[c] << ".." << mx[c];
            }
            EXPECT_EQ(back[3], 255);
        }
    }
    // BC1 / BC3 colour: one colour per block is the layout's best case, 565 endpoints and their thirds:
    // within 4 of 255 per channel (a 5-bit step is 8.2); BC3's alpha is a BC4 block (exact for one value).
    for (int trial = 0; trial < 200; ++trial) {
        uint8_t px[64];
        const uint8_t c[4] = {uint8_t(rng()), uint8_t(rng()), uint8_t(rng()), uint8_t(rng() % 255)};
        for (int t = 0; t < 16; ++t) std::memcpy(px + 4 * t, c, 4);
        for (VkFormat f : {VkFormat::BC1_RGBA_SRGB_BLOCK, VkFormat::BC3_SRGB_BLOCK}) {
            if (f == VkFormat::BC1_RGBA_SRGB_BLOCK)
                for (int t = 0; t < 16; ++t) px[4 * t + 3] = 255;
            const std::vector<uint8_t> back = decompressBlocks(compressBlocks(px, 4, 4, uint32_t(f)).data(), 4, 4, uint32_t(f));
            for (int t = 0; t < 16; ++t) {
                for (int k = 0; k < 3; ++k) ASSERT_LE(std::abs(int(back[4 * t + k]) - int(px[4 * t + k])), 4) << vkFormatName(uint32_t(f));
                ASSERT_EQ(back[4 * t + 3], px[4 * t + 3]) << vkFormatName(uint32_t(f));
            }
        }
    }
    // Masked texels are left out of the fit: a block half one colour, half "no boundary" holding another,
    // decodes the valid half as if alone (the other half's colour would cost the fit up to half the range).
    uint8_t px[64], valid[16];
    for (int t = 0; t < 16; ++t) {
        const bool v = t % 2 == 0;
        valid[t] = v;
        px[4 * t] = v ? 200 : 0, px[4 * t + 1] = v ? 40 : 255, px[4 * t + 2] = v ? 90 : 0, px[4 * t + 3] = 255;
    }
    const std::vector<uint8_t> back =
        decompressBlocks(compressBlocks(px, 4, 4, uint32_t(VkFormat::BC1_RGBA_SRGB_BLOCK), valid).data(), 4, 4,
                         uint32_t(VkFormat::BC1_RGBA_SRGB_BLOCK));
    for (int t = 0; t < 16; t += 2)
        for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(int(back[4 * t + k]) - int(px[4 * t + k])), 4);
    // Partial blocks at the edges: a 6 x 5 image is 2 x 2 blocks, every texel decoded where it was.
    std::vector<uint8_t> img(6 * 5 * 4);
    for (size_t i = 0; i < img.size(); ++i) img[i] = uint8_t(i % 4 == 0 ? 17 * (i / 4 % 6) : 0);
    const std::vector<uint8_t> b = compressBlocks(img.data(), 6, 5, uint32_t(VkFormat::BC4_UNORM_BLOCK));
    EXPECT_EQ(b.size(), 4u * 8u);
    const std::vector<uint8_t> d = decompressBlocks(b.data(), 6, 5, uint32_t(VkFormat::BC4_UNORM_BLOCK));
    for (size_t t = 0; t < 30; ++t) EXPECT_LE(std::abs(int(d[4 * t]) - int(img[4 * t])), 85 / 14 + 1) << t;
}

TEST(BlockCompression, AnAtlasWithBlockMapsReadsBackWithinItsBoundsOfThePngAtlas) {
    BakeSettings s;
    s.resolution = 64;
    s.axes_count = 3;
    auto png = bakeWith(shape(), s, "bc-png");
    s.textures = TextureEncoding::Bc;
    auto bc = bakeWith(shape(), s, "bc-bc");
    const Atlas ap = readAtlas(png->dir.string()), ab = readAtlas(bc->dir.string());
    EXPECT_EQ(ap.version, 3) << "PNG atlases stay readable by version-3 readers";
    EXPECT_EQ(ab.version, 4);
    EXPECT_EQ(ab.normal_blocks, uint32_t(VkFormat::BC5_UNORM_BLOCK));
    EXPECT_EQ(ab.albedo_blocks, uint32_t(VkFormat::BC1_RGBA_SRGB_BLOCK)) << "an opaque asset's albedo is BC1";
    // Normals: 8-bit octahedral coordinates (up to 0.45 degrees: half a step of 2/255 where the map
    // stretches most) and BC5 (up to a tenth of a block's range of coordinates): on these flat faces and
    // the smooth torus, median within half a degree (measured 0.23-0.32). The worst are texels of blocks
    // at a crease, where a block spans two or three faces (or a face and the torus) and its range is much
    // of the map: at 64^2 such blocks hold a few percent of the texels (measured: 95th percentile 2.9-3.7
    // degrees, 99th 4.2-7.5, worst 17.3); at a finer bake their share falls with the texel size. Without
    // the entry layers' z flip (normalBlocks) the z axis measured 14.7 at the 99th percentile. Albedo: BC1
    // is an eighth of the PNG atlas's SRGB8_ALPHA8.
    expectBlockAtlasNearPng(png->dir, bc->dir, {0.5, 5.0, 10.0, 25.0}, 8);
    const nlohmann::json mb = readJson(bc->dir / "manifest.json");
    EXPECT_EQ(mb["normal"]["compression"], "bc");
    EXPECT_EQ(mb["albedo"]["files"][0]["format"], "BC1_RGBA_SRGB_BLOCK");
}

TEST(BlockCompression, BlockMapsThatDoNotFitTheManifestAreRefusedNamingTheFile) {
    BakeSettings s;
    s.resolution = 32;
    s.axes_count = 1;
    s.textures = TextureEncoding::Bc;
    auto bc = bakeWith(shape(), s, "bc-hostile");
    const fs::path mf = bc->dir / "manifest.json";
    const nlohmann::json good = readJson(mf);
    auto refused = [&](const std::function<void(nlohmann::json&)>& spoil, const std::string& key, bool layers_too) {
        nlohmann::json m = good;
        spoil(m);
        writeJson(mf, m);
        try {
            const Atlas a = readAtlas(bc->dir.string());
            if (layers_too) readAtlasLayers(a);
            ADD_FAILURE() << "accepted: " << key;
        } catch (const Error& e) {
            EXPECT_EQ(e.code(), ErrorCode::BadAtlas) << e.describe();
            EXPECT_NE(e.describe().find(key), std::string::npos) << e.describe();
        }
    };
    refused([](nlohmann::json& m) { m["normal"]["files"][0]["format"] = "BC1_RGBA_SRGB_BLOCK"; }, "normal.files[].format", false);
    refused([](nlohmann::json& m) { m["albedo"]["files"][0]["format"] = "BC7_SRGB_BLOCK"; }, "albedo.files[].format", false);
    refused([](nlohmann::json& m) { m["version"] = 3; }, "needs manifest version 4", false);
    refused([](nlohmann::json& m) { m["normal"]["compression"] = "zstd"; }, "normal.compression", false);
    refused([](nlohmann::json& m) { m["normal"]["compression"] = "astc"; }, "normal.files[].format", false);  // BC5 files
    refused([](nlohmann::json& m) { m["albedo"]["files"][0]["layers"].erase(0); }, "albedo.files[].layers", false);
    refused([](nlohmann::json& m) { m["albedo"]["files"][0]["file"] = "depth_0.png"; }, "must be a .ktx2 file", false);
    // The files: an albedo array where the normals' should be (its format), and a truncated one.
    writeJson(mf, good);
    fs::copy_file(bc->dir / "normal_layers.ktx2", bc->dir / "saved.ktx2");
    fs::copy_file(bc->dir / "albedo_layers.ktx2", bc->dir / "normal_layers.ktx2", fs::copy_options::overwrite_existing);
    refused([](nlohmann::json&) {}, "normal_layers.ktx2", true);
    {
        std::string bytes;
        {
            std::ifstream in(bc->dir / "saved.ktx2", std::ios::binary);
            bytes.assign(std::istreambuf_iterator<char>(in), {});
        }
        std::ofstream(bc->dir / "normal_layers.ktx2", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    refused([](nlohmann::json&) {}, "normal_layers.ktx2", true);
}

TEST(BlockCompression, Ktx2DescriptorOfTheAstcFormatsIsTheSpecifications) {
    // Data Format 1.3 section 5.6.8 and chapter 23: model KHR_DF_MODEL_ASTC (162), texelBlockDimension 3,3 (4 x 4
    // stored minus one), bytesPlane0 16; one sample of the whole 128-bit block: bitLength 127, channel
    // KHR_DF_CHANNEL_ASTC_DATA (0), lower 0, upper 0xFFFFFFFF; transfer linear (1) or sRGB (2). vkFormat 157
    // and 158 (VK_FORMAT_ASTC_4x4_UNORM_BLOCK, _SRGB_BLOCK).
    for (VkFormat f : {VkFormat::ASTC_4x4_UNORM_BLOCK, VkFormat::ASTC_4x4_SRGB_BLOCK}) {
        Ktx2Image img;
        img.vk_format = uint32_t(f);
        img.width = 10, img.height = 6, img.layers = 2;
        img.levels.emplace_back(size_t(3 * 2 * 2) * 16, uint8_t(7));
        const std::string b = serializeKtx2(img, 0);
        EXPECT_EQ(word(b, 12), uint32_t(f));
        EXPECT_EQ(uint32_t(f), f == VkFormat::ASTC_4x4_UNORM_BLOCK ? 157u : 158u);
        EXPECT_EQ(word(b, 16), 1u) << "typeSize of a block format";
        const uint32_t dfd = word(b, 48);
        EXPECT_EQ(word(b, dfd), 4u + 24u + 16u);
        EXPECT_EQ(word(b, dfd + 8), 2u | (24u + 16u) << 16);
        EXPECT_EQ(word(b, dfd + 12), 162u | 1u << 8 | (f == VkFormat::ASTC_4x4_SRGB_BLOCK ? 2u : 1u) << 16);
        EXPECT_EQ(word(b, dfd + 16), 0x0303u);
        EXPECT_EQ(word(b, dfd + 20), 16u);
        EXPECT_EQ(word(b, dfd + 28), 127u << 16);  // offset 0, bitLength 127, channel 0, no qualifiers
        EXPECT_EQ(word(b, dfd + 36), 0u);
        EXPECT_EQ(word(b, dfd + 40), 0xFFFFFFFFu);
        const Ktx2Image back = parseKtx2(serializeKtx2(img, 5), "astc.ktx2");
        EXPECT_EQ(back.vk_format, img.vk_format);
        EXPECT_TRUE(back.levels == img.levels);
        EXPECT_EQ(vkFormatBlockSide(uint32_t(f)), 4);
    }
}

TEST(BlockCompression, AstcDecodeErrorStaysWithinWhatItsBlocksAllow) {
    std::mt19937 rng(29);
    // One colour per block: ASTC's constant-colour blocks (void extent) store it in 16 bits a channel, so an
    // 8-bit colour comes back exact; sRGB and alpha alike.
    for (int trial = 0; trial < 100; ++trial) {
        uint8_t px[64];
        const uint8_t c[4] = {uint8_t(rng()), uint8_t(rng()), uint8_t(rng()), uint8_t(rng())};
        for (int t = 0; t < 16; ++t) std::memcpy(px + 4 * t, c, 4);
        for (VkFormat f : {VkFormat::ASTC_4x4_SRGB_BLOCK, VkFormat::ASTC_4x4_UNORM_BLOCK}) {
            const std::vector<uint8_t> blocks = compressBlocks(px, 4, 4, uint32_t(f));
            ASSERT_EQ(blocks.size(), 16u);
            const std::vector<uint8_t> back = decompressBlocks(blocks.data(), 4, 4, uint32_t(f));
            for (int t = 0; t < 16; ++t) {
                if (f == VkFormat::ASTC_4x4_SRGB_BLOCK) {
                    for (int k = 0; k < 4; ++k) ASSERT_EQ(back[4 * t + k], px[4 * t + k]) << "channel " << k;
                } else {  // two channels, R and G (coded as R, R, R, G)
                    ASSERT_EQ(back[4 * t], px[4 * t]);
                    ASSERT_EQ(back[4 * t + 1], px[4 * t + 1]);
                    ASSERT_EQ(back[4 * t + 3], 255);
                }
            }
        }
    }
    // Two channels along linear ramps (what octahedral coordinates of a smooth surface are within a block),
    // each in its own direction: one weight plane cannot follow both, so the fit needs ASTC's two planes (the
    // second for alpha, where G is coded), 32 weights and the endpoints in 128 bits: at least 2 bits a
    // weight (half a step an eighth of the range) beside endpoints of at least 5 bits (half a step 4).
    // astcenc's medium preset finds such fits (measured: at most 8 over ranges up to 105); its fast preset
    // did not (18 of 66), which is why the bake uses medium.
    for (int trial = 0; trial < 400; ++trial) {
        uint8_t px[64];
        const double r0 = double(rng() % 256), g0 = double(rng() % 256);
        const double rx = double(int(rng() % 41) - 20), ry = double(int(rng() % 41) - 20);
        const double gx = double(int(rng() % 41) - 20), gy = double(int(rng() % 41) - 20);
        int range[2] = {0, 0}, lo[2] = {255, 255}, hi[2] = {0, 0};
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) {
                const int t = y * 4 + x;
                px[4 * t] = uint8_t(std::clamp(r0 + rx * x + ry * y, 0.0, 255.0));
                px[4 * t + 1] = uint8_t(std::clamp(g0 + gx * x + gy * y, 0.0, 255.0));
                px[4 * t + 2] = 0, px[4 * t + 3] = 255;
                for (int c = 0; c < 2; ++c) lo[c] = std::min(lo[c], int(px[4 * t + c])), hi[c] = std::max(hi[c], int(px[4 * t + c]));
            }
        for (int c = 0; c < 2; ++c) range[c] = hi[c] - lo[c];
        const uint32_t f = uint32_t(VkFormat::ASTC_4x4_UNORM_BLOCK);
        const std::vector<uint8_t> back = decompressBlocks(compressBlocks(px, 4, 4, f).data(), 4, 4, f);
        for (int t = 0; t < 16; ++t)
            for (int c = 0; c < 2; ++c)
                ASSERT_LE(std::abs(int(back[4 * t + c]) - int(px[4 * t + c])), std::max(range[0], range[1]) / 8.0 + 4.0)
                    << "channel " << c << " ranges " << range[0] << ", " << range[1];
    }
    // Masked texels take the valid ones' mean (astcenc fits every texel): a block half one colour, half
    // "no boundary" holding another, decodes the valid half exactly, as a block of one colour.
    uint8_t px[64], valid[16];
    for (int t = 0; t < 16; ++t) {
        const bool v = t % 2 == 0;
        valid[t] = v;
        px[4 * t] = v ? 200 : 0, px[4 * t + 1] = v ? 40 : 255, px[4 * t + 2] = v ? 90 : 0, px[4 * t + 3] = 255;
    }
    const uint32_t srgb = uint32_t(VkFormat::ASTC_4x4_SRGB_BLOCK);
    const std::vector<uint8_t> back = decompressBlocks(compressBlocks(px, 4, 4, srgb, valid).data(), 4, 4, srgb);
    for (int t = 0; t < 16; t += 2)
        for (int k = 0; k < 4; ++k) EXPECT_EQ(back[4 * t + k], px[4 * t + k]);
    // Strips: an image taller than one strip (64 rows) and not a whole number of blocks decodes where it was.
    // Each block is a ramp of 3 a row (range 9: within 3 by the ramp bound above); a strip decoded into the
    // wrong rows would be off by 64 rows' worth, 192.
    std::vector<uint8_t> img(9 * 70 * 4);
    for (size_t i = 0; i < img.size(); ++i) img[i] = i % 4 == 3 ? 255 : uint8_t(i / 4 / 9 * 3);  // rows of one colour
    const std::vector<uint8_t> b = compressBlocks(img.data(), 9, 70, srgb);
    EXPECT_EQ(b.size(), size_t(3 * 18 * 16));
    const std::vector<uint8_t> d = decompressBlocks(b.data(), 9, 70, srgb);
    for (size_t t = 0; t < 9 * 70; ++t) EXPECT_LE(std::abs(int(d[4 * t]) - int(img[4 * t])), 3) << t;
}

TEST(BlockCompression, AnAtlasWithAstcMapsReadsBackWithinItsBoundsOfThePngAtlas) {
    BakeSettings s;
    s.resolution = 64;
    s.axes_count = 3;
    auto png = bakeWith(shape(), s, "astc-png");
    s.textures = TextureEncoding::Astc;
    auto astc = bakeWith(shape(), s, "astc-astc");
    const Atlas aa = readAtlas(astc->dir.string());
    EXPECT_EQ(aa.version, 4);
    EXPECT_EQ(aa.normal_blocks, uint32_t(VkFormat::ASTC_4x4_UNORM_BLOCK));
    EXPECT_EQ(aa.albedo_blocks, uint32_t(VkFormat::ASTC_4x4_SRGB_BLOCK));
    // Normals: 8-bit octahedral coordinates as with BC5 (up to 0.45 degrees) and ASTC's fit; as with BC5
    // the worst texels are in blocks at a crease, which span much of the map (measured on this shape at
    // 64^2: median 0.23-0.32 degrees, 95th percentile 2.1-2.7, 99th 4.4-6.2, worst 9.2-14.6; BC5: 0.23-0.32,
    // 2.9-3.7, 4.2-7.5, 17.3). The bounds are BC5's; no albedo texel was off by more than 0.05. ASTC 4x4 is
    // a byte a texel: the albedo a quarter of the PNG atlas's.
    expectBlockAtlasNearPng(png->dir, astc->dir, {0.5, 5.0, 10.0, 25.0}, 4);
    const nlohmann::json ma = readJson(astc->dir / "manifest.json");
    EXPECT_EQ(ma["normal"]["compression"], "astc");
    EXPECT_EQ(ma["normal"]["files"][0]["format"], "ASTC_4x4_UNORM_BLOCK");
    EXPECT_EQ(ma["albedo"]["files"][0]["format"], "ASTC_4x4_SRGB_BLOCK");
}
