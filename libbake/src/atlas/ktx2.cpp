// KTX 2.0 containers (libbake/ktx2.h). Section numbers are the KTX 2.0 specification's; the data format
// descriptor is the Khronos Data Format Specification 1.3's basic block (section 5).
#include "libbake/ktx2.h"

#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <numeric>

#include "libbake/atlas.h"
#include "libbake/atomic_write.h"
#include "libbake/error.h"
#include "libbake/input_file.h"
#include "libbake/system.h"

namespace libbake {

namespace {

constexpr std::array<uint8_t, 12> kIdentifier = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
constexpr size_t kHeaderBytes = 80;  // identifier, nine uint32 fields, the index (3.1-3.2)
constexpr uint32_t kZstd = 2;        // supercompressionScheme (3.5)

// One channel of a format as the descriptor describes it (Data Format 1.3, 5.5).
struct Sample {
    uint16_t bit_offset;
    uint8_t bits;
    uint8_t channel;  // KHR_DF_CHANNEL_RGBSDA_*: R 0, G 1, B 2, A 15
    uint32_t lower, upper;
    uint8_t qualifiers;  // 0x80 float, 0x40 signed, 0x10 linear (an sRGB format's alpha)
};
struct FormatInfo {
    VkFormat format;
    const char* name;
    uint32_t texel_bytes, type_size;  // of a block, for a block format
    bool srgb;
    std::vector<Sample> samples;
    uint8_t model = 1;  // KHR_DF_MODEL_RGBSDA; BC1A 128, BC3 130, BC4 131, BC5 132, ASTC 162
    int block = 1;      // texels per block side
};

const std::vector<FormatInfo>& formats() {
    static const std::vector<FormatInfo> table = [] {
        constexpr uint32_t kOne = 0x3F800000u, kMinusOne = 0xBF800000u;  // 1.0f, -1.0f
        auto rgba = [](int bits, uint32_t lower, uint32_t upper, uint8_t q) {
            std::vector<Sample> s;
            const uint8_t ch[4] = {0, 1, 2, 15};
            for (int c = 0; c < 4; ++c) s.push_back({uint16_t(c * bits), uint8_t(bits), ch[c], lower, upper, q});
            return s;
        };
        std::vector<FormatInfo> t;
        t.push_back({VkFormat::R8_UNORM, "R8_UNORM", 1, 1, false, {{0, 8, 0, 0, 255, 0}}});
        t.push_back({VkFormat::R8G8B8A8_UNORM, "R8G8B8A8_UNORM", 4, 1, false, rgba(8, 0, 255, 0)});
        std::vector<Sample> srgb = rgba(8, 0, 255, 0);
        srgb[3].qualifiers = 0x10;  // alpha stays linear in an sRGB format
        t.push_back({VkFormat::R8G8B8A8_SRGB, "R8G8B8A8_SRGB", 4, 1, true, srgb});
        t.push_back({VkFormat::A2B10G10R10_UNORM_PACK32, "A2B10G10R10_UNORM_PACK32", 4, 4, false,
                     {{0, 10, 0, 0, 1023, 0}, {10, 10, 1, 0, 1023, 0}, {20, 10, 2, 0, 1023, 0}, {30, 2, 15, 0, 3, 0}}});
        t.push_back({VkFormat::R16_UNORM, "R16_UNORM", 2, 2, false, {{0, 16, 0, 0, 65535, 0}}});
        // Integer formats hold the value itself: sampleUpper 1 is the value that means 1.
        t.push_back({VkFormat::R16_UINT, "R16_UINT", 2, 2, false, {{0, 16, 0, 0, 1, 0}}});
        t.push_back({VkFormat::R16G16B16A16_UNORM, "R16G16B16A16_UNORM", 8, 2, false, rgba(16, 0, 65535, 0)});
        t.push_back({VkFormat::R16G16B16A16_SFLOAT, "R16G16B16A16_SFLOAT", 8, 2, false, rgba(16, kMinusOne, kOne, 0xC0)});
        t.push_back({VkFormat::R32G32B32A32_SFLOAT, "R32G32B32A32_SFLOAT", 16, 4, false, rgba(32, kMinusOne, kOne, 0xC0)});
        // Block formats (Data Format 1.3, 5.6 and chapters 20-21): one sample per 64-bit part of the block,
        // its channel the model's (BC1A: 1 = colour with punch-through alpha; BC3: 15 alpha, 0 colour; BC4
        // and BC5: 0 red, 1 green), the whole unsigned range; typeSize 1.
        constexpr uint32_t kAll = 0xFFFFFFFFu;
        t.push_back({VkFormat::BC1_RGBA_SRGB_BLOCK, "BC1_RGBA_SRGB_BLOCK", 8, 1, true, {{0, 64, 1, 0, kAll, 0}}, 128, 4});
        t.push_back({VkFormat::BC3_SRGB_BLOCK, "BC3_SRGB_BLOCK", 16, 1, true,
                     {{0, 64, 15, 0, kAll, 0x10}, {64, 64, 0, 0, kAll, 0}}, 130, 4});
        t.push_back({VkFormat::BC4_UNORM_BLOCK, "BC4_UNORM_BLOCK", 8, 1, false, {{0, 64, 0, 0, kAll, 0}}, 131, 4});
        t.push_back({VkFormat::BC5_UNORM_BLOCK, "BC5_UNORM_BLOCK", 16, 1, false,
                     {{0, 64, 0, 0, kAll, 0}, {64, 64, 1, 0, kAll, 0}}, 132, 4});
        // ASTC (Data Format 1.3, 5.6.8 and chapter 23): KHR_DF_MODEL_ASTC (162), one sample of the whole
        // 128-bit block, channel 0 (KHR_DF_CHANNEL_ASTC_DATA), the whole unsigned range.
        t.push_back({VkFormat::ASTC_4x4_UNORM_BLOCK, "ASTC_4x4_UNORM_BLOCK", 16, 1, false, {{0, 128, 0, 0, kAll, 0}}, 162, 4});
        t.push_back({VkFormat::ASTC_4x4_SRGB_BLOCK, "ASTC_4x4_SRGB_BLOCK", 16, 1, true, {{0, 128, 0, 0, kAll, 0}}, 162, 4});
        return t;
    }();
    return table;
}

const FormatInfo* formatInfo(uint32_t f) {
    for (const FormatInfo& i : formats())
        if (uint32_t(i.format) == f) return &i;
    return nullptr;
}

void put32(std::string& out, uint32_t v) {
    for (int b = 0; b < 4; ++b) out.push_back(char((v >> (8 * b)) & 0xFF));
}
void put64(std::string& out, uint64_t v) {
    put32(out, uint32_t(v));
    put32(out, uint32_t(v >> 32));
}
uint32_t get32(const std::string& in, size_t at) {
    uint32_t v = 0;
    for (int b = 0; b < 4; ++b) v |= uint32_t(uint8_t(in[at + size_t(b)])) << (8 * b);
    return v;
}
uint64_t get64(const std::string& in, size_t at) {
    return uint64_t(get32(in, at)) | (uint64_t(get32(in, at + 4)) << 32);
}
void set64(std::string& out, size_t at, uint64_t v) {
    for (int b = 0; b < 8; ++b) out[at + size_t(b)] = char((v >> (8 * b)) & 0xFF);
}

// The basic descriptor block (Data Format 1.3, 5.1-5.6): the format's colour model (RGBSDA for the
// uncompressed ones), BT.709 primaries, linear or sRGB transfer, straight alpha, a 1x1x1x1 texel block of
// texel_bytes (4x4x1x1 for a block format).
std::string descriptor(const FormatInfo& f) {
    std::string block;
    const uint32_t block_size = 24 + 16 * uint32_t(f.samples.size());
    put32(block, 4 + block_size);  // dfdTotalSize
    put32(block, 0);               // vendorId 0 (Khronos), descriptorType 0 (basic)
    put32(block, 2u | (block_size << 16));  // versionNumber 2 (1.3), descriptorBlockSize
    put32(block, uint32_t(f.model) | (1u << 8) | ((f.srgb ? 2u : 1u) << 16));  // model, BT709, transfer, flags 0
    const uint32_t side = uint32_t(f.block - 1);
    put32(block, side | (side << 8));  // texelBlockDimension0..3 (stored minus one): block x block x 1 x 1
    put32(block, f.texel_bytes);   // bytesPlane0; planes 1-3 empty
    put32(block, 0);               // bytesPlane4-7
    for (const Sample& s : f.samples) {
        put32(block, uint32_t(s.bit_offset) | (uint32_t(s.bits - 1) << 16) | (uint32_t(s.channel | s.qualifiers) << 24));
        put32(block, 0);  // samplePosition0..3
        put32(block, s.lower);
        put32(block, s.upper);
    }
    return block;
}

// Key/value data (3.11): KTXwriter only, NUL-terminated, padded to 4 bytes.
std::string keyValues() {
    const std::string kv = std::string("KTXwriter") + '\0' + "impostor " + version() + '\0';
    std::string out;
    put32(out, uint32_t(kv.size()));
    out += kv;
    while (out.size() % 4) out.push_back('\0');
    return out;
}

int halve(int n, int k) {
    return std::max(1, n >> k);
}

[[noreturn]] void bad(const std::string& name, const std::string& why) {
    throw Error(ErrorCode::BadAtlas, name, "is not a KTX2 texture we can read: " + why);
}

}  // namespace

const char* vkFormatName(uint32_t format) {
    const FormatInfo* f = formatInfo(format);
    return f ? f->name : nullptr;
}

uint32_t vkFormatTexelBytes(uint32_t format) {
    const FormatInfo* f = formatInfo(format);
    return f ? f->texel_bytes : 0;
}

int vkFormatBlockSide(uint32_t format) {
    const FormatInfo* f = formatInfo(format);
    return f ? f->block : 1;
}

int Ktx2Image::levelWidth(int k) const { return halve(width, k); }
int Ktx2Image::levelHeight(int k) const { return halve(height, k); }
int Ktx2Image::levelDepth(int k) const { return depth > 0 ? halve(depth, k) : 1; }

uint64_t Ktx2Image::levelBytes(int k) const {
    const int b = vkFormatBlockSide(vk_format);
    return uint64_t(vkFormatTexelBytes(vk_format)) * uint64_t((levelWidth(k) + b - 1) / b) *
           uint64_t((levelHeight(k) + b - 1) / b) * uint64_t(levelDepth(k)) * uint64_t(std::max(1, layers));
}

uint64_t Ktx2Image::bytes() const {
    uint64_t n = 0;
    for (int k = 0; k < int(levels.size()); ++k) n += levelBytes(k);
    return n;
}

std::string serializeKtx2(const Ktx2Image& image, int zstd_level) {
    const FormatInfo* f = formatInfo(image.vk_format);
    if (!f) throw Error(ErrorCode::Internal, "", "KTX2: vkFormat " + std::to_string(image.vk_format) + " is not one we write");
    if (image.width < 1 || image.height < 1 || image.levels.empty())
        throw Error(ErrorCode::Internal, "", "KTX2: an empty texture");
    const uint32_t level_count = uint32_t(image.levels.size());
    std::vector<std::string> data(level_count);
    for (uint32_t k = 0; k < level_count; ++k) {
        const std::vector<uint8_t>& raw = image.levels[k];
        if (raw.size() != image.levelBytes(int(k)))
            throw Error(ErrorCode::Internal, "", "KTX2: level " + std::to_string(k) + " holds " +
                                                     std::to_string(raw.size()) + " bytes, its size needs " +
                                                     std::to_string(image.levelBytes(int(k))));
        if (zstd_level > 0) {
            std::string z(ZSTD_compressBound(raw.size()), '\0');
            const size_t n = ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), zstd_level);
            if (ZSTD_isError(n)) throw Error(ErrorCode::Internal, "", std::string("Zstandard: ") + ZSTD_getErrorName(n));
            z.resize(n);
            data[k] = std::move(z);
        } else {
            data[k].assign(reinterpret_cast<const char*>(raw.data()), raw.size());
        }
    }
    const std::string dfd = descriptor(*f), kvd = keyValues();
    std::string out(kIdentifier.begin(), kIdentifier.end());
    put32(out, image.vk_format);
    put32(out, f->type_size);
    put32(out, uint32_t(image.width));
    put32(out, uint32_t(image.height));
    put32(out, uint32_t(image.depth));
    put32(out, uint32_t(image.layers));
    put32(out, 1);  // faceCount
    put32(out, level_count);
    put32(out, zstd_level > 0 ? kZstd : 0);
    const size_t dfd_at = kHeaderBytes + 24 * size_t(level_count);
    put32(out, uint32_t(dfd_at));
    put32(out, uint32_t(dfd.size()));
    put32(out, uint32_t(dfd_at + dfd.size()));
    put32(out, uint32_t(kvd.size()));
    put64(out, 0);  // no supercompression global data (Zstandard needs none)
    put64(out, 0);
    const size_t index_at = out.size();
    out.append(24 * size_t(level_count), '\0');
    out += dfd;
    out += kvd;
    // Levels from the smallest to level 0 (3.9, "mip padding"), each at a multiple of lcm(texel size, 4)
    // uncompressed, of 1 supercompressed.
    const size_t align = zstd_level > 0 ? 1 : std::lcm(size_t(f->texel_bytes), size_t(4));
    for (int k = int(level_count) - 1; k >= 0; --k) {
        while (out.size() % align) out.push_back('\0');
        const size_t at = index_at + 24 * size_t(k);
        set64(out, at, out.size());
        set64(out, at + 8, data[size_t(k)].size());
        set64(out, at + 16, image.levels[size_t(k)].size());
        out += data[size_t(k)];
    }
    return out;
}

void writeKtx2(const std::string& path, const Ktx2Image& image, int zstd_level) {
    std::string bytes;
    try {
        bytes = serializeKtx2(image, zstd_level);
    } catch (const Error& e) {
        throw Error(e.code(), path, e.what());
    }
    writeFileAtomically(path, [&](const std::string& tmp) {
        FILE* fp = std::fopen(tmp.c_str(), "wb");
        if (!fp) throw Error(ErrorCode::OutputFailed, path, "cannot be created");
        const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), fp) == bytes.size();
        if (std::fclose(fp) != 0 || !ok) throw Error(ErrorCode::OutputFailed, path, "cannot be written (disk full?)");
    });
}

Ktx2Image parseKtx2(const std::string& in, const std::string& name, int max_side, uint64_t max_bytes) {
    if (in.size() < kHeaderBytes || std::memcmp(in.data(), kIdentifier.data(), kIdentifier.size()) != 0)
        bad(name, in.size() < kHeaderBytes ? "shorter than a KTX2 header" : "no KTX2 identifier");
    Ktx2Image img;
    img.vk_format = get32(in, 12);
    const FormatInfo* f = formatInfo(img.vk_format);
    if (!f) bad(name, "vkFormat " + std::to_string(img.vk_format) + " is not one of the formats an atlas uses");
    if (get32(in, 16) != f->type_size) bad(name, "typeSize " + std::to_string(get32(in, 16)) + " does not match " + f->name);
    const uint32_t w = get32(in, 20), h = get32(in, 24), d = get32(in, 28), layers = get32(in, 32);
    const uint32_t faces = get32(in, 36), level_count = get32(in, 40), scheme = get32(in, 44);
    auto side = [&](uint32_t v, const char* what, bool zero_ok) {
        if ((v == 0 && !zero_ok) || v > uint32_t(max_side))
            bad(name, std::string(what) + " " + std::to_string(v) + " is outside 1.." + std::to_string(max_side));
    };
    side(w, "pixelWidth", false);
    side(h, "pixelHeight", false);
    side(d, "pixelDepth", true);
    side(layers, "layerCount", true);
    if (faces != 1) bad(name, "faceCount " + std::to_string(faces) + " (cube maps are not atlas textures)");
    if (scheme != 0 && scheme != kZstd) bad(name, "supercompression scheme " + std::to_string(scheme) + " (we read none and Zstandard)");
    img.width = int(w), img.height = int(h), img.depth = int(d), img.layers = int(layers);
    int full_chain = 1;
    while ((std::max({w, h, d}) >> full_chain) > 0) ++full_chain;
    if (level_count < 1 || level_count > uint32_t(full_chain))
        bad(name, "levelCount " + std::to_string(level_count) + " (1.." + std::to_string(full_chain) + " for its size)");
    if (in.size() < kHeaderBytes + 24 * size_t(level_count)) bad(name, "truncated in its level index");
    const uint32_t dfd_at = get32(in, 48), dfd_len = get32(in, 52);
    if (uint64_t(dfd_at) + dfd_len > in.size() || dfd_len < 28 + 16) bad(name, "its data format descriptor lies outside the file");
    const std::string expect = descriptor(*f);
    if (dfd_len != expect.size() || in.compare(dfd_at, dfd_len, expect) != 0)
        bad(name, std::string("its data format descriptor does not describe ") + f->name);
    uint64_t total = 0;
    for (uint32_t k = 0; k < level_count; ++k) total += img.levelBytes(int(k));
    if (total > max_bytes)
        bad(name, "its levels hold " + std::to_string(total) + " bytes, more than the " + std::to_string(max_bytes) + " expected");
    checkMemory(total, name, "the texture's levels");
    img.levels.resize(level_count);
    for (uint32_t k = 0; k < level_count; ++k) {
        const size_t at = kHeaderBytes + 24 * size_t(k);
        const uint64_t off = get64(in, at), len = get64(in, at + 8), raw = get64(in, at + 16);
        const uint64_t want = img.levelBytes(int(k));
        if (off > in.size() || len > in.size() - off) bad(name, "level " + std::to_string(k) + " lies outside the file");
        if (raw != want)
            bad(name, "level " + std::to_string(k) + " says " + std::to_string(raw) + " bytes, its size needs " + std::to_string(want));
        std::vector<uint8_t>& out = img.levels[k];
        out.resize(want);
        if (scheme == 0) {
            if (len != want) bad(name, "level " + std::to_string(k) + " holds " + std::to_string(len) + " bytes, not " + std::to_string(want));
            std::memcpy(out.data(), in.data() + off, want);
            continue;
        }
        const unsigned long long content = ZSTD_getFrameContentSize(in.data() + off, len);
        if (content != want) bad(name, "level " + std::to_string(k) + " is not one Zstandard frame of " + std::to_string(want) + " bytes");
        const size_t n = ZSTD_decompress(out.data(), out.size(), in.data() + off, len);
        if (ZSTD_isError(n) || n != want)
            bad(name, "level " + std::to_string(k) + " does not decompress: " + (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short"));
    }
    return img;
}

Ktx2Image readKtx2(const std::string& path, int max_side, const std::string& inside, uint64_t max_bytes) {
    InputRules rules;
    rules.what = "texture";
    rules.code = ErrorCode::BadAtlas;
    rules.inside = inside;
    if (!inside.empty()) rules.inside_name = "the atlas folder";
    return parseKtx2(readInputFile(path, rules), path, max_side, max_bytes);
}

}  // namespace libbake
