// The atlas's layers as the textures the impostor shader reads (render/atlas_textures.h).
#include "render/atlas_textures.h"

#include <algorithm>
#include <cstring>

#include "libbake/encoding.h"
#include "libbake/layer_filters.h"

namespace libpreview {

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

void uploadLevels(GLenum target, GLenum internal, GLenum format, GLenum type, const libbake::Ktx2Image& img,
                  int first_level) {
    const int levels = first_level + int(img.levels.size());
    const GLsizei w = GLsizei(img.width << first_level), h = GLsizei(img.height << first_level);
    if (target == GL_TEXTURE_2D) glTexStorage2D(target, levels, internal, w, h);
    else glTexStorage3D(target, levels, internal, w, h, target == GL_TEXTURE_3D ? GLsizei(img.depth) : GLsizei(img.layers));
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);  // odd widths of 1- and 2-byte texels: rows are packed tightly
    for (int k = 0; k < int(img.levels.size()); ++k) {
        const void* data = img.levels[size_t(k)].data();
        if (target == GL_TEXTURE_2D)
            glTexSubImage2D(target, first_level + k, 0, 0, img.levelWidth(k), img.levelHeight(k), format, type, data);
        else
            glTexSubImage3D(target, first_level + k, 0, 0, 0, img.levelWidth(k), img.levelHeight(k),
                            target == GL_TEXTURE_3D ? img.levelDepth(k) : img.layers, format, type, data);
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
}

// The smooth filter's footprints and the bilinear sampler it reads through.
void uploadSmoothMask(GLuint& mask_tex, GLuint& sampler, const libbake::Ktx2Image& mask) {
    glGenTextures(1, &mask_tex);
    glBindTexture(GL_TEXTURE_2D, mask_tex);
    uploadLevels(GL_TEXTURE_2D, GL_R16UI, GL_RED_INTEGER, GL_UNSIGNED_SHORT, mask);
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
int uploadNormals(GLuint& tex, const libbake::LayerStack& st, const libbake::Ktx2Image& mips) {
    const int levels = 1 + int(mips.levels.size());
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    // RGB10_A2, each component as n * 0.5 + 0.5 (impostor_sampling.glsl's normalAt decodes): 4 bytes a texel
    // against RGBA16F's 8, within 0.06 degrees of the stored normal, and linear, so bilinear filtering blends
    // the vectors as floats would.
    std::vector<uint32_t> n(size_t(st.width) * size_t(st.height) * size_t(st.layers));
    for (size_t i = 0; i < n.size(); ++i) n[i] = libbake::packNormal10(st.normalAt(i));
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, levels, GL_RGB10_A2, st.width, st.height, st.layers);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0, st.width, st.height, st.layers, GL_RGBA,
                    GL_UNSIGNED_INT_2_10_10_10_REV, n.data());
    for (int k = 0; k < int(mips.levels.size()); ++k)
        glTexSubImage3D(GL_TEXTURE_2D_ARRAY, k + 1, 0, 0, 0, mips.levelWidth(k), mips.levelHeight(k), st.layers, GL_RGBA,
                        GL_UNSIGNED_INT_2_10_10_10_REV, mips.levels[size_t(k)].data());
    return levels;
}

int uploadBlockArray(GLuint& tex, GLenum internal, int layers, const std::vector<libbake::Ktx2Image>& axes,
                     const glm::ivec3& base) {
    const libbake::Ktx2Image& first = axes.at(0);
    const int levels = int(first.levels.size());
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, levels, internal, first.width, first.height, layers);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    for (size_t k = 0; k < axes.size() && k < 3; ++k)
        for (int l = 0; l < levels; ++l) {
            const libbake::Ktx2Image& img = axes[k];
            glCompressedTexSubImage3D(GL_TEXTURE_2D_ARRAY, l, 0, 0, base[int(k)], img.levelWidth(l), img.levelHeight(l),
                                      std::max(1, img.layers), internal, GLsizei(img.levelBytes(l)), img.levels[size_t(l)].data());
        }
    return levels;
}

}  // namespace libpreview
