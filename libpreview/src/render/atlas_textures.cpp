// The atlas's layers as the textures the impostor shader reads (render/atlas_textures.h).
#include "render/atlas_textures.h"

#include <algorithm>
#include <cstring>

#include "libbake/encoding.h"
#include "libbake/layer_filters.h"

namespace libpreview {

// Every bake axis's layers in one stack (the texture arrays the shader reads): axis k's layers start at
// base[k], a multiple of 4 so that each depth slice (4 layers) belongs to one axis; the gaps hold the
// sentinel. One axis: its stack as it is.
libbake::LayerStack joinAxes(const libbake::Atlas& a, glm::ivec3& layers, glm::ivec3& base) {
    libbake::LayerStack joined = libbake::readAtlasLayers(a, 0);
    layers = glm::ivec3(joined.layers, 0, 0);
    base = glm::ivec3(0);
    for (size_t k = 1; k < a.bakes.size(); ++k) {
        const libbake::LayerStack st = libbake::readAtlasLayers(a, k);
        const int at = (joined.layers + 3) / 4 * 4;
        const size_t plane = size_t(st.width) * size_t(st.height);
        layers[int(k)] = st.layers;
        base[int(k)] = at;
        joined.layers = at + st.layers;
        joined.depth.resize(plane * size_t(at), 1.0f);
        joined.depth.insert(joined.depth.end(), st.depth.begin(), st.depth.end());
        if (!joined.normal.empty()) {
            joined.normal.resize(plane * size_t(at), 0u);
            joined.normal.insert(joined.normal.end(), st.normal.begin(), st.normal.end());
        }
        if (!joined.albedo.empty()) {
            joined.albedo.resize(plane * size_t(at), 0u);
            joined.albedo.insert(joined.albedo.end(), st.albedo.begin(), st.albedo.end());
        }
    }
    return joined;
}

// An RGBA (or sRGB) 2D array texture of `count` slices, clamped at the edges.
void makeArray(GLuint& tex, GLenum internal, int w, int h, int count, GLenum format, GLenum type, const void* data) {
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, internal, w, h, count);
    glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0, w, h, count, format, type, data);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

// Depth: 4 layers per RGBA slice, sentinel 1.0 in unused channels.
// Depths as the files store them: 16-bit unsigned normalised where the atlas is u8 or u16 (exact, half the
// memory traffic of floats: the march is bound by it), else 32-bit floats.
void uploadDepth(GLuint& tex, const libbake::LayerStack& st, libbake::DepthFormat format) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    const int slices = (st.layers + 3) / 4;
    auto at = [&](int l, size_t i) { return (size_t(l / 4) * plane + i) * 4 + size_t(l % 4); };
    if (format == libbake::DepthFormat::U8 || format == libbake::DepthFormat::U16) {
        std::vector<uint16_t> depth(plane * 4 * size_t(slices), 65535);
        for (int l = 0; l < st.layers; ++l)
            for (size_t i = 0; i < plane; ++i) depth[at(l, i)] = libbake::toUnorm16(st.depth[size_t(l) * plane + i]);
        makeArray(tex, GL_RGBA16, st.width, st.height, slices, GL_RGBA, GL_UNSIGNED_SHORT, depth.data());
        return;
    }
    std::vector<float> depth(plane * 4 * size_t(slices), 1.0f);
    for (int l = 0; l < st.layers; ++l)
        for (size_t i = 0; i < plane; ++i) depth[at(l, i)] = st.depth[size_t(l) * plane + i];
    makeArray(tex, GL_RGBA32F, st.width, st.height, slices, GL_RGBA, GL_FLOAT, depth.data());
}

// The smooth filter's footprints (libbake::smoothFootprints) and the bilinear sampler it reads through.
void uploadSmoothMask(GLuint& mask_tex, GLuint& sampler, const libbake::LayerStack& st) {
    const std::vector<uint16_t> mask = libbake::smoothFootprints(st);
    glGenTextures(1, &mask_tex);
    glBindTexture(GL_TEXTURE_2D, mask_tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_R16UI, st.width, st.height);
    // Rows of 2-byte texels are packed tightly: with GL's default 4-byte row alignment an odd width read
    // past the mask's end (AddressSanitizer, March.* on a 3-texel-wide atlas) and skewed its rows.
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, st.width, st.height, GL_RED_INTEGER, GL_UNSIGNED_SHORT, mask.data());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glGenSamplers(1, &sampler);
    glSamplerParameteri(sampler, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    glSamplerParameteri(sampler, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glSamplerParameteri(sampler, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glSamplerParameteri(sampler, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

// Normals: level 0 as baked, then libbake's normal mip levels (for --normal-lod, the paper's remedy).
// Returns the number of levels.
int uploadNormals(GLuint& tex, const libbake::LayerStack& st) {
    const std::vector<std::vector<glm::vec3>> mips = libbake::normalMipLevels(st, 6);
    const int levels = 1 + int(mips.size());
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    // RGB10_A2, each component as n * 0.5 + 0.5 (impostor_sampling.glsl's normalAt decodes): 4 bytes a texel
    // against RGBA16F's 8, within 0.06 degrees of the stored normal, and linear, so bilinear filtering blends
    // the vectors as floats would.
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, levels, GL_RGB10_A2, st.width, st.height, st.layers);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    for (int k = 0; k < levels; ++k) {
        const int w = std::max(1, st.width >> k), h = std::max(1, st.height >> k);
        const size_t count = size_t(w) * size_t(h) * size_t(st.layers);
        std::vector<uint32_t> n(count, 0u);
        auto unorm10 = [](float c) { return uint32_t(std::lround(std::clamp(c * 0.5f + 0.5f, 0.0f, 1.0f) * 1023.0f)); };
        for (size_t i = 0; i < count; ++i) {
            const glm::vec3 v = k == 0 ? st.normalAt(i) : mips[size_t(k - 1)][i];
            n[i] = unorm10(v.x) | (unorm10(v.y) << 10) | (unorm10(v.z) << 20) | (3u << 30);
        }
        glTexSubImage3D(GL_TEXTURE_2D_ARRAY, k, 0, 0, 0, w, h, st.layers, GL_RGBA, GL_UNSIGNED_INT_2_10_10_10_REV,
                        n.data());
    }
    return levels;
}

}  // namespace libpreview
