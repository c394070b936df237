// KTX2 containers (libbake/ktx2.h): the bytes against the specification written out by hand, round trips
// of every format we write (2D, arrays, 3D, mip levels, with and without Zstandard), and files that lie:
// every truncation, flipped bytes, absurd sizes. Each is refused with BadAtlas naming the file, never a
// crash or a runaway allocation.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <unistd.h>

#include "libbake/atlas.h"
#include "libbake/error.h"
#include "libbake/ktx2.h"

using namespace libbake;
namespace fs = std::filesystem;

namespace {

uint32_t word(const std::string& b, size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}
uint64_t word64(const std::string& b, size_t at) {
    uint64_t v = 0;
    std::memcpy(&v, b.data() + at, 8);
    return v;
}
void setWord(std::string& b, size_t at, uint32_t v) { std::memcpy(b.data() + at, &v, 4); }

Ktx2Image image(VkFormat f, int w, int h, int d, int layers, int levels, uint32_t seed) {
    Ktx2Image img;
    img.vk_format = uint32_t(f);
    img.width = w, img.height = h, img.depth = d, img.layers = layers;
    std::mt19937 rng(seed);
    for (int k = 0; k < levels; ++k) {
        img.levels.emplace_back(img.levelBytes(k));
        for (uint8_t& b : img.levels.back()) b = uint8_t(rng() % 7 == 0 ? rng() : 0);  // compressible, not trivial
    }
    return img;
}

// The BadAtlas message parsing `bytes` gives, or "" when it parses.
std::string refusal(const std::string& bytes) {
    try {
        parseKtx2(bytes, "t.ktx2");
    } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::BadAtlas) << e.what();
        EXPECT_EQ(e.file(), "t.ktx2");
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Ktx2, HeaderIndexDescriptorAndKeysAreTheSpecificationsBytes) {
    const Ktx2Image img = image(VkFormat::R8_UNORM, 3, 2, 0, 0, 1, 1);
    const std::string b = serializeKtx2(img, 0);
    const unsigned char id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    ASSERT_GT(b.size(), 80u);
    EXPECT_EQ(std::memcmp(b.data(), id, 12), 0);  // «KTX 20»\r\n\x1A\n (section 3.1)
    EXPECT_EQ(word(b, 12), 9u);   // vkFormat VK_FORMAT_R8_UNORM
    EXPECT_EQ(word(b, 16), 1u);   // typeSize
    EXPECT_EQ(word(b, 20), 3u);   // pixelWidth
    EXPECT_EQ(word(b, 24), 2u);   // pixelHeight
    EXPECT_EQ(word(b, 28), 0u);   // pixelDepth: 2D
    EXPECT_EQ(word(b, 32), 0u);   // layerCount: not an array
    EXPECT_EQ(word(b, 36), 1u);   // faceCount
    EXPECT_EQ(word(b, 40), 1u);   // levelCount
    EXPECT_EQ(word(b, 44), 0u);   // supercompressionScheme: none
    // Index (3.2): the descriptor right after the one-entry level index, the key/value data after it.
    EXPECT_EQ(word(b, 48), 80u + 24u);
    EXPECT_EQ(word(b, 52), 44u);  // one basic block with one sample: 4 + 24 + 16
    EXPECT_EQ(word(b, 56), 148u);
    const std::string kv = std::string("KTXwriter") + '\0' + "impostor " + version() + '\0';
    const uint32_t kv_len = uint32_t((4 + kv.size() + 3) / 4 * 4);
    EXPECT_EQ(word(b, 60), kv_len);
    EXPECT_EQ(word64(b, 64), 0u);  // no supercompression global data
    EXPECT_EQ(word64(b, 72), 0u);
    // Level index (3.3): level 0 after the key/value data, aligned to lcm(texel size 1, 4) = 4.
    const uint64_t level_at = (148u + kv_len + 3) / 4 * 4;
    EXPECT_EQ(word64(b, 80), level_at);
    EXPECT_EQ(word64(b, 88), 6u);  // 3 x 2 bytes
    EXPECT_EQ(word64(b, 96), 6u);  // uncompressed the same
    // Data format descriptor (Khronos Data Format 1.3, section 5): total size, vendor 0 / type 0, version 2
    // with block size 40, RGBSDA / BT709 / linear / straight alpha, a 1x1x1x1 block, bytesPlane0 1, one
    // sample: bit offset 0, 8 bits (stored as 7), channel R, position 0, lower 0, upper 255.
    const uint32_t dfd[] = {44, 0, 2u | (40u << 16), 1u | (1u << 8) | (1u << 16), 0, 1, 0, 7u << 16, 0, 0, 255};
    for (size_t i = 0; i < std::size(dfd); ++i) EXPECT_EQ(word(b, 104 + 4 * i), dfd[i]) << "descriptor word " << i;
    // Key/value pair (3.11): its byte length, then KTXwriter\0impostor <version>\0, padded.
    EXPECT_EQ(word(b, 148), uint32_t(kv.size()));
    EXPECT_EQ(b.compare(152, kv.size(), kv), 0);
    EXPECT_EQ(b.size(), level_at + 6);
    EXPECT_EQ(b.compare(size_t(level_at), 6, std::string(img.levels[0].begin(), img.levels[0].end())), 0);
}

TEST(Ktx2, DescriptorsNameEachFormatsChannels) {
    // RGB10_A2 as Vulkan packs it (A2B10G10R10): R in the low bits; 4-byte texels, typeSize 4.
    std::string b = serializeKtx2(image(VkFormat::A2B10G10R10_UNORM_PACK32, 2, 2, 0, 3, 2, 2), 0);
    EXPECT_EQ(word(b, 16), 4u);
    const size_t d = word(b, 48);
    EXPECT_EQ(word(b, d), 4u + 24u + 4u * 16u);
    EXPECT_EQ(word(b, d + 20), 4u);  // bytesPlane0
    const uint32_t first[] = {0u | (9u << 16) | (0u << 24), 10u | (9u << 16) | (1u << 24), 20u | (9u << 16) | (2u << 24),
                              30u | (1u << 16) | (15u << 24)};
    for (int s = 0; s < 4; ++s) EXPECT_EQ(word(b, d + 28 + 16 * size_t(s)), first[s]) << "sample " << s;
    EXPECT_EQ(word(b, d + 28 + 12), 1023u);  // upper of R
    // Integers hold themselves: R16_UINT's sampleUpper is 1. sRGB: transfer 2, alpha marked linear.
    b = serializeKtx2(image(VkFormat::R16_UINT, 2, 2, 0, 0, 1, 3), 0);
    EXPECT_EQ(word(b, word(b, 48) + 28 + 12), 1u);
    b = serializeKtx2(image(VkFormat::R8G8B8A8_SRGB, 2, 2, 0, 1, 1, 4), 0);
    EXPECT_EQ((word(b, word(b, 48) + 12) >> 16) & 0xFF, 2u);
    EXPECT_EQ(word(b, word(b, 48) + 28 + 3 * 16) >> 24, 0x1Fu);  // channel A (15) | linear (0x10)
    // Floats: the float and signed qualifiers, -1 and 1 as bounds.
    b = serializeKtx2(image(VkFormat::R16G16B16A16_SFLOAT, 2, 2, 0, 0, 1, 5), 0);
    EXPECT_EQ(word(b, word(b, 48) + 28) >> 24, 0xC0u);
    EXPECT_EQ(word(b, word(b, 48) + 28 + 8), 0xBF800000u);
}

TEST(Ktx2, EveryFormatShapeAndCompressionRoundTrips) {
    const VkFormat formats[] = {VkFormat::R8_UNORM,           VkFormat::R8G8B8A8_UNORM, VkFormat::R8G8B8A8_SRGB,
                                VkFormat::A2B10G10R10_UNORM_PACK32, VkFormat::R16_UNORM,   VkFormat::R16_UINT,
                                VkFormat::R16G16B16A16_UNORM, VkFormat::R16G16B16A16_SFLOAT,
                                VkFormat::R32G32B32A32_SFLOAT};
    struct Shape { int w, h, d, layers, levels; };
    const Shape shapes[] = {{1, 1, 0, 0, 1}, {7, 5, 0, 0, 3}, {16, 16, 0, 6, 5}, {8, 8, 24, 0, 4}, {5, 3, 0, 1, 1}};
    uint32_t seed = 10;
    for (VkFormat f : formats)
        for (const Shape& s : shapes)
            for (int z : {0, 3}) {
                const Ktx2Image in = image(f, s.w, s.h, s.d, s.layers, s.levels, ++seed);
                const Ktx2Image out = parseKtx2(serializeKtx2(in, z), "t.ktx2");
                EXPECT_EQ(out.vk_format, in.vk_format);
                EXPECT_EQ(out.width, in.width);
                EXPECT_EQ(out.height, in.height);
                EXPECT_EQ(out.depth, in.depth);
                EXPECT_EQ(out.layers, in.layers);
                EXPECT_EQ(out.levels, in.levels) << vkFormatName(uint32_t(f)) << " " << s.w << "x" << s.h << " z" << z;
            }
    // Levels are stored smallest first (mip padding, 3.9) and each uncompressed one is 4-byte aligned.
    const std::string b = serializeKtx2(image(VkFormat::R8_UNORM, 7, 5, 0, 0, 3, 9), 0);
    EXPECT_LT(word64(b, 80 + 48), word64(b, 80 + 24));
    EXPECT_LT(word64(b, 80 + 24), word64(b, 80));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(word64(b, 80 + 24 * size_t(k)) % 4, 0u);
}

TEST(Ktx2, WritesAFileAndReadsItBack) {
    const fs::path p = fs::temp_directory_path() / ("impostor-ktx2-" + std::to_string(getpid()) + ".ktx2");
    const Ktx2Image in = image(VkFormat::R16G16B16A16_UNORM, 32, 32, 0, 3, 6, 77);
    writeKtx2(p.string(), in);
    EXPECT_EQ(readKtx2(p.string()).levels, in.levels);
    fs::remove(p);
    try {
        readKtx2(p.string());
        FAIL() << "a missing file read";
    } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::BadAtlas);
    }
    Ktx2Image wrong = in;
    wrong.levels[2].pop_back();  // a level whose size disagrees with the dimensions is a bug, not a file
    try {
        writeKtx2(p.string(), wrong);
        FAIL() << "wrote a level of the wrong size";
    } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::Internal);
        EXPECT_FALSE(fs::exists(p));
    }
}

TEST(Ktx2, RefusesEveryTruncationAndFlippedBytesNeverCrash) {
    for (int z : {0, 3}) {
        const std::string good = serializeKtx2(image(VkFormat::R16G16B16A16_UNORM, 8, 8, 0, 2, 4, 5), z);
        for (size_t n = 0; n < good.size(); ++n)
            EXPECT_NE(refusal(good.substr(0, n)), "") << "a prefix of " << n << " bytes parsed";
        std::mt19937 rng(42);
        for (int t = 0; t < 2000; ++t) {  // parses (the byte was data) or is refused; never a crash
            std::string bad = good;
            bad[rng() % bad.size()] ^= char(1u << (rng() % 8));
            refusal(bad);
        }
    }
}

TEST(Ktx2, RefusesHeadersThatLie) {
    const std::string good = serializeKtx2(image(VkFormat::R8_UNORM, 8, 8, 0, 0, 4, 6), 0);
    auto with = [&](size_t at, uint32_t v) {
        std::string b = good;
        setWord(b, at, v);
        return refusal(b);
    };
    EXPECT_NE(with(12, 131).find("vkFormat 131"), std::string::npos);           // BC1: not a format we read
    EXPECT_NE(with(16, 2).find("typeSize"), std::string::npos);
    EXPECT_NE(with(20, 1000000).find("pixelWidth 1000000"), std::string::npos);  // refused before any allocation
    EXPECT_NE(with(24, 0).find("pixelHeight 0"), std::string::npos);
    EXPECT_NE(with(36, 6).find("faceCount 6"), std::string::npos);
    EXPECT_NE(with(40, 9).find("levelCount 9"), std::string::npos);             // 8 x 8 has 4 levels
    EXPECT_NE(with(44, 1).find("supercompression scheme 1"), std::string::npos);  // BasisLZ
    EXPECT_NE(with(48, 1u << 30).find("data format descriptor"), std::string::npos);
    EXPECT_NE(with(80, 1u << 30).find("level 0 lies outside"), std::string::npos);
    EXPECT_NE(with(96, 65).find("level 0 says 65 bytes"), std::string::npos);
    EXPECT_NE(with(32, 3).find("level 0 says 64 bytes, its size needs 192"), std::string::npos);  // 3 layers claimed
    EXPECT_NE(refusal("not a texture").find("shorter than a KTX2 header"), std::string::npos);
    try {  // what a reader expects bounds what it decompresses
        parseKtx2(good, "t.ktx2", 16384, 64);
        ADD_FAILURE() << "85 bytes of levels read where 64 were expected";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("more than the 64 expected"), std::string::npos) << e.what();
    }
    // A Zstandard level that says it holds more than its size.
    std::string z = serializeKtx2(image(VkFormat::R8_UNORM, 8, 8, 0, 0, 1, 7), 3);
    setWord(z, 80 + 16, 65);
    EXPECT_NE(refusal(z).find("level 0 says 65"), std::string::npos);
}
