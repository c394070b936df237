// Block compression through libsquish (BC) and astcenc (ASTC) (libbake/block_compression.h).
#include "libbake/block_compression.h"

#include <astcenc.h>
#include <squish.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <cstring>

#include "libbake/encoding.h"
#include "libbake/error.h"
#include "libbake/layer_filters.h"

namespace libbake {

namespace {

int squishFlags(uint32_t vk_format) {
    switch (VkFormat(vk_format)) {
        case VkFormat::BC1_RGBA_SRGB_BLOCK: return squish::kDxt1 | squish::kColourClusterFit;
        case VkFormat::BC3_SRGB_BLOCK: return squish::kDxt5 | squish::kColourClusterFit;
        case VkFormat::BC4_UNORM_BLOCK: return squish::kBc4;
        case VkFormat::BC5_UNORM_BLOCK: return squish::kBc5;
        default: break;
    }
    throw Error(ErrorCode::Internal, "", "block compression: vkFormat " + std::to_string(vk_format) + " is not a BC or ASTC format");
}

// One BC4 block (RGTC1, Data Format 1.3 section 21.1) into 16 values, x fastest. libsquish 1.15 encodes BC4
// and BC5 but its Decompress reads every block as colour. A GPU interpolates in floats; this rounds to the
// nearest 8-bit value (at most half a unit off).
void decodeBc4(const uint8_t* b, uint8_t* out, int stride) {
    const int r0 = b[0], r1 = b[1];
    int pal[8] = {r0, r1, 0, 0, 0, 0, 0, 255};
    if (r0 > r1)
        for (int i = 1; i < 7; ++i) pal[i + 1] = ((7 - i) * r0 + i * r1 + 3) / 7;
    else
        for (int i = 1; i < 5; ++i) pal[i + 1] = ((5 - i) * r0 + i * r1 + 2) / 5;
    uint64_t bits = 0;
    for (int i = 0; i < 6; ++i) bits |= uint64_t(b[2 + i]) << (8 * i);
    for (int t = 0; t < 16; ++t) out[t * stride] = uint8_t(pal[(bits >> (3 * t)) & 7]);
}

// astcenc (Arm's encoder, Debian's libastcenc-dev): one single-threaded context per thread and format, made on
// first use and kept (a context holds tables that take a while to build, and codes one image at a time).
// ASTC_4x4_SRGB_BLOCK: RGBA, sRGB colour and linear alpha; ASTC_4x4_UNORM_BLOCK: two channels, R and G,
// coded as R, R, R, G (the luminance-alpha endpoint modes spend every bit on the two; a GPU then reads them
// as R and A, as astcenc's -normal mode does).
const float kAstcQuality = ASTCENC_PRE_MEDIUM;
const astcenc_swizzle kAstcRgba{ASTCENC_SWZ_R, ASTCENC_SWZ_G, ASTCENC_SWZ_B, ASTCENC_SWZ_A};
const astcenc_swizzle kAstcRrrg{ASTCENC_SWZ_R, ASTCENC_SWZ_R, ASTCENC_SWZ_R, ASTCENC_SWZ_G};
const astcenc_swizzle kAstcRa01{ASTCENC_SWZ_R, ASTCENC_SWZ_A, ASTCENC_SWZ_0, ASTCENC_SWZ_1};

void astcCheck(astcenc_error e, const char* what) {
    if (e != ASTCENC_SUCCESS)
        throw Error(ErrorCode::Internal, "", std::string("astcenc ") + what + ": " + astcenc_get_error_string(e));
}

astcenc_context* astcContext(uint32_t vk_format) {
    struct Free {
        void operator()(astcenc_context* c) const { astcenc_context_free(c); }
    };
    thread_local std::map<uint32_t, std::unique_ptr<astcenc_context, Free>> contexts;
    auto& c = contexts[vk_format];
    if (!c) {
        astcenc_config config;
        const bool srgb = vk_format == uint32_t(VkFormat::ASTC_4x4_SRGB_BLOCK);
        astcCheck(astcenc_config_init(srgb ? ASTCENC_PRF_LDR_SRGB : ASTCENC_PRF_LDR, 4, 4, 1, kAstcQuality, 0, &config),
                  "configuration");
        astcenc_context* made = nullptr;
        astcCheck(astcenc_context_alloc(&config, 1, &made), "context");
        c.reset(made);
    }
    return c.get();
}

// ASTC images are coded in strips of this many rows, in parallel: blocks are independent and stored row by
// row, so strips of whole block rows concatenate.
constexpr int kAstcStripRows = 64;

}  // namespace

uint64_t blockBytes(int w, int h, uint32_t vk_format) {
    Ktx2Image one;  // the block side and size live in ktx2.cpp's format table, once
    one.vk_format = vk_format, one.width = w, one.height = h;
    return one.levelBytes(0);
}

namespace {

// ASTC: texels `valid` leaves out take the mean of the valid ones in their block (astcenc fits every texel,
// so they cost the block no precision); a block without a valid texel is all (0, 0, 0, 0), a constant block.
std::vector<uint8_t> compressAstc(const uint8_t* rgba, int w, int h, uint32_t vk_format, const uint8_t* valid) {
    const int bx = (w + 3) / 4, by = (h + 3) / 4;
    std::vector<uint8_t> out(size_t(bx) * size_t(by) * 16, 0);
    const int strips = (h + kAstcStripRows - 1) / kAstcStripRows;
    const astcenc_swizzle& swz = vk_format == uint32_t(VkFormat::ASTC_4x4_UNORM_BLOCK) ? kAstcRrrg : kAstcRgba;
    tbb::parallel_for(0, strips, [&](int k) {
        const int y0 = k * kAstcStripRows, rows = std::min(kAstcStripRows, h - y0);
        std::vector<uint8_t> px(rgba + size_t(y0) * size_t(w) * 4, rgba + size_t(y0 + rows) * size_t(w) * 4);
        if (valid)
            for (int j0 = 0; j0 < rows; j0 += 4)
                for (int i0 = 0; i0 < w; i0 += 4) {
                    int sum[4] = {0, 0, 0, 0}, n = 0;
                    for (int j = j0; j < std::min(rows, j0 + 4); ++j)
                        for (int i = i0; i < std::min(w, i0 + 4); ++i)
                            if (valid[size_t(y0 + j) * size_t(w) + size_t(i)]) {
                                for (int c = 0; c < 4; ++c) sum[c] += px[(size_t(j) * size_t(w) + size_t(i)) * 4 + size_t(c)];
                                ++n;
                            }
                    for (int j = j0; j < std::min(rows, j0 + 4); ++j)
                        for (int i = i0; i < std::min(w, i0 + 4); ++i)
                            if (!valid[size_t(y0 + j) * size_t(w) + size_t(i)])
                                for (int c = 0; c < 4; ++c)
                                    px[(size_t(j) * size_t(w) + size_t(i)) * 4 + size_t(c)] = n ? uint8_t((sum[c] + n / 2) / n) : 0;
                }
        void* slice = px.data();
        astcenc_image img{unsigned(w), unsigned(rows), 1, ASTCENC_TYPE_U8, &slice};
        astcenc_context* ctx = astcContext(vk_format);
        uint8_t* dst = out.data() + size_t(y0 / 4) * size_t(bx) * 16;
        astcCheck(astcenc_compress_image(ctx, &img, &swz, dst, size_t((rows + 3) / 4) * size_t(bx) * 16, 0), "compression");
        astcCheck(astcenc_compress_reset(ctx), "reset");
    });
    return out;
}

std::vector<uint8_t> decompressAstc(const uint8_t* blocks, int w, int h, uint32_t vk_format) {
    const int bx = (w + 3) / 4;
    std::vector<uint8_t> out(size_t(w) * size_t(h) * 4, 0);
    const int strips = (h + kAstcStripRows - 1) / kAstcStripRows;
    const astcenc_swizzle& swz = vk_format == uint32_t(VkFormat::ASTC_4x4_UNORM_BLOCK) ? kAstcRa01 : kAstcRgba;
    tbb::parallel_for(0, strips, [&](int k) {
        const int y0 = k * kAstcStripRows, rows = std::min(kAstcStripRows, h - y0);
        void* slice = out.data() + size_t(y0) * size_t(w) * 4;
        astcenc_image img{unsigned(w), unsigned(rows), 1, ASTCENC_TYPE_U8, &slice};
        astcenc_context* ctx = astcContext(vk_format);
        astcCheck(astcenc_decompress_image(ctx, blocks + size_t(y0 / 4) * size_t(bx) * 16,
                                           size_t((rows + 3) / 4) * size_t(bx) * 16, &img, &swz, 0),
                  "decompression");
        astcCheck(astcenc_decompress_reset(ctx), "reset");
    });
    return out;
}

}  // namespace

std::vector<uint8_t> compressBlocks(const uint8_t* rgba, int w, int h, uint32_t vk_format, const uint8_t* valid) {
    if (isAstcFormat(vk_format)) return compressAstc(rgba, w, h, vk_format, valid);
    const int flags = squishFlags(vk_format);
    const int bx = (w + 3) / 4, by = (h + 3) / 4;
    const size_t block = vkFormatTexelBytes(vk_format);
    std::vector<uint8_t> out(size_t(bx) * size_t(by) * block, 0);
    tbb::parallel_for(0, by, [&](int y0) {
        uint8_t px[64];
        for (int x0 = 0; x0 < bx; ++x0) {
            int mask = 0;
            std::memset(px, 0, sizeof px);
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) {
                    const int x = x0 * 4 + i, y = y0 * 4 + j;
                    if (x >= w || y >= h) continue;
                    const size_t t = size_t(y) * size_t(w) + size_t(x);
                    if (valid && !valid[t]) continue;
                    std::memcpy(px + 4 * (j * 4 + i), rgba + 4 * t, 4);
                    mask |= 1 << (j * 4 + i);
                }
            if (mask) squish::CompressMasked(px, mask, out.data() + (size_t(y0) * size_t(bx) + size_t(x0)) * block, flags);
        }
    });
    return out;
}

std::vector<uint8_t> decompressBlocks(const uint8_t* blocks, int w, int h, uint32_t vk_format) {
    if (isAstcFormat(vk_format)) return decompressAstc(blocks, w, h, vk_format);
    const int flags = squishFlags(vk_format);
    const int bx = (w + 3) / 4, by = (h + 3) / 4;
    const size_t block = vkFormatTexelBytes(vk_format);
    std::vector<uint8_t> out(size_t(w) * size_t(h) * 4, 0);
    tbb::parallel_for(0, by, [&](int y0) {
        uint8_t px[64];
        for (int x0 = 0; x0 < bx; ++x0) {
            const uint8_t* b = blocks + (size_t(y0) * size_t(bx) + size_t(x0)) * block;
            if (flags & (squish::kBc4 | squish::kBc5)) {
                for (int t = 0; t < 16; ++t) px[4 * t + 1] = px[4 * t + 2] = 0, px[4 * t + 3] = 255;
                decodeBc4(b, px, 4);
                if (flags & squish::kBc5) decodeBc4(b + 8, px + 1, 4);
            } else {
                squish::Decompress(px, b, flags);
            }
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) {
                    const int x = x0 * 4 + i, y = y0 * 4 + j;
                    if (x >= w || y >= h) continue;
                    uint8_t* t = out.data() + 4 * (size_t(y) * size_t(w) + size_t(x));
                    std::memcpy(t, px + 4 * (j * 4 + i), 4);
                }
        }
    });
    return out;
}

namespace {

uint8_t unorm8(float v) {
    return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

// Layer l's boundaries: texels whose depth is below the sentinel.
std::vector<uint8_t> boundaries(const LayerStack& st, int l) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    std::vector<uint8_t> valid(plane);
    for (size_t i = 0; i < plane; ++i) valid[i] = st.depth[size_t(l) * plane + i] < 1.0f;
    return valid;
}

void put(Ktx2Image& img, size_t level, const std::vector<uint8_t>& blocks) {
    img.levels[level].insert(img.levels[level].end(), blocks.begin(), blocks.end());
}

void checkBlocks(const Ktx2Image& img, const LayerStack& st, bool normal, const std::string& name) {
    const bool format_ok = normal ? isNormalBlockFormat(img.vk_format) : isAlbedoBlockFormat(img.vk_format);
    if (!format_ok || img.width != st.width || img.height != st.height || img.depth != 0 ||
        std::max(1, img.layers) != st.layers || img.levels.empty())
        throw Error(ErrorCode::BadAtlas, name,
                    std::string("is a ") + (vkFormatName(img.vk_format) ? vkFormatName(img.vk_format) : "?") + " texture of " +
                        std::to_string(img.width) + " x " + std::to_string(img.height) + " x " +
                        std::to_string(img.layers) + " layers; the manifest says " +
                        (normal ? "BC5_UNORM_BLOCK or ASTC_4x4_UNORM_BLOCK"
                                : "BC1_RGBA_SRGB_BLOCK, BC3_SRGB_BLOCK or ASTC_4x4_SRGB_BLOCK") +
                        " of " + std::to_string(st.width) + " x " + std::to_string(st.height) + " x " +
                        std::to_string(st.layers));
}

}  // namespace

bool isAstcFormat(uint32_t f) {
    return f == uint32_t(VkFormat::ASTC_4x4_UNORM_BLOCK) || f == uint32_t(VkFormat::ASTC_4x4_SRGB_BLOCK);
}
bool isNormalBlockFormat(uint32_t f) {
    return f == uint32_t(VkFormat::BC5_UNORM_BLOCK) || f == uint32_t(VkFormat::ASTC_4x4_UNORM_BLOCK);
}
bool isAlbedoBlockFormat(uint32_t f) {
    return f == uint32_t(VkFormat::BC1_RGBA_SRGB_BLOCK) || f == uint32_t(VkFormat::BC3_SRGB_BLOCK) ||
           f == uint32_t(VkFormat::ASTC_4x4_SRGB_BLOCK);
}
uint32_t normalBlockFormat(TextureEncoding t) {
    return uint32_t(t == TextureEncoding::Astc ? VkFormat::ASTC_4x4_UNORM_BLOCK : VkFormat::BC5_UNORM_BLOCK);
}
uint32_t albedoBlockFormat(TextureEncoding t, bool opaque) {
    if (t == TextureEncoding::Astc) return uint32_t(VkFormat::ASTC_4x4_SRGB_BLOCK);
    return uint32_t(opaque ? VkFormat::BC1_RGBA_SRGB_BLOCK : VkFormat::BC3_SRGB_BLOCK);
}

Ktx2Image normalBlocks(const LayerStack& st, TextureEncoding t) {
    Ktx2Image img;
    img.vk_format = normalBlockFormat(t);
    img.width = st.width, img.height = st.height, img.layers = st.layers;
    const std::vector<std::vector<glm::vec3>> mips = normalMipLevels(st, kNormalMipLevels);
    img.levels.resize(1 + mips.size());
    const size_t plane = size_t(st.width) * size_t(st.height);
    // Even (entry) layers store n with z negated: an entry faces -w, and along z that is the octahedral map's
    // singular direction (-z maps to all four corners, so a block of nearly equal normals spans the map).
    auto oct = [](glm::vec3 n, uint8_t* px, int layer) {
        if (layer % 2 == 0) n.z = -n.z;
        const glm::vec2 e = octEncode(glm::normalize(n)) * 0.5f + 0.5f;
        px[0] = unorm8(e.x), px[1] = unorm8(e.y), px[2] = 0, px[3] = 255;
    };
    std::vector<uint8_t> rgba(plane * 4), valid;
    for (int l = 0; l < st.layers; ++l) {
        valid = boundaries(st, l);
        for (size_t i = 0; i < plane; ++i) {
            const uint32_t packed = st.normal[size_t(l) * plane + i];
            if (!packed) valid[i] = 0;
            else oct(unpackNormalOct16(packed), &rgba[i * 4], l);
        }
        put(img, 0, compressBlocks(rgba.data(), st.width, st.height, img.vk_format, valid.data()));
    }
    for (size_t k = 0; k < mips.size(); ++k) {
        const int w = img.levelWidth(int(k) + 1), h = img.levelHeight(int(k) + 1);
        const size_t n = size_t(w) * size_t(h);
        std::vector<uint8_t> px(n * 4), ok(n);
        for (int l = 0; l < st.layers; ++l) {
            for (size_t i = 0; i < n; ++i) {
                const glm::vec3 v = mips[k][size_t(l) * n + i];
                ok[i] = glm::dot(v, v) > 1e-12f;
                if (ok[i]) oct(v, &px[i * 4], l);
            }
            put(img, k + 1, compressBlocks(px.data(), w, h, img.vk_format, ok.data()));
        }
    }
    return img;
}

bool opaqueAlbedo(const std::vector<LayerStack>& stacks) {
    for (const LayerStack& st : stacks)
        for (size_t i = 0; i < st.albedo.size(); ++i)
            if (st.depth[i] < 1.0f && (st.albedo[i] >> 24) != 255) return false;
    return true;
}

Ktx2Image albedoBlocks(const LayerStack& st, bool opaque, TextureEncoding t) {
    Ktx2Image img;
    img.width = st.width, img.height = st.height, img.layers = st.layers;
    img.levels.resize(1);
    const size_t plane = size_t(st.width) * size_t(st.height);
    img.vk_format = albedoBlockFormat(t, opaque);
    for (int l = 0; l < st.layers; ++l) {
        const std::vector<uint8_t> valid = boundaries(st, l);
        put(img, 0, compressBlocks(reinterpret_cast<const uint8_t*>(st.albedo.data() + size_t(l) * plane), st.width,
                                   st.height, img.vk_format, valid.data()));
    }
    return img;
}

namespace {

// Level 0 decoded layer by layer (in parallel) into `out` (plane x layers, zero-filled); `put(l, i, px)` stores
// texel i of layer l from its decoded RGBA where that layer holds a boundary.
template <class Put>
void decodeLayers(const Ktx2Image& img, const LayerStack& st, std::vector<uint32_t>& out, const Put& put) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    const uint64_t layer_bytes = blockBytes(st.width, st.height, img.vk_format);
    out.assign(plane * size_t(st.layers), 0u);
    tbb::parallel_for(0, st.layers, [&](int l) {
        const std::vector<uint8_t> px =
            decompressBlocks(img.levels[0].data() + layer_bytes * uint64_t(l), st.width, st.height, img.vk_format);
        for (size_t i = 0; i < plane; ++i)
            if (st.depth[size_t(l) * plane + i] < 1.0f) out[size_t(l) * plane + i] = put(l, &px[i * 4]);
    });
}

}  // namespace

void decodeNormalBlocks(const Ktx2Image& img, LayerStack& st, const std::string& name) {
    checkBlocks(img, st, true, name);
    decodeLayers(img, st, st.normal, [](int l, const uint8_t* px) {
        glm::vec3 n = octDecode(glm::vec2(px[0] / 255.0f, px[1] / 255.0f) * 2.0f - 1.0f);
        if (l % 2 == 0) n.z = -n.z;  // entry layers: z negated (normalBlocks)
        return packNormalOct16(n);
    });
}

void decodeAlbedoBlocks(const Ktx2Image& img, LayerStack& st, const std::string& name) {
    checkBlocks(img, st, false, name);
    decodeLayers(img, st, st.albedo, [](int, const uint8_t* px) {
        uint32_t v;
        std::memcpy(&v, px, 4);
        return v;
    });
}

}  // namespace libbake
