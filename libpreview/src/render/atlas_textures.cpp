// The atlas's layers as the textures the impostor shader reads (render/atlas_textures.h).
#include "render/atlas_textures.h"

#include <algorithm>
#include <cstring>
#include <functional>
#include <optional>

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
    std::vector<int> all((st.layers + 3) / 4);
    for (size_t s = 0; s < all.size(); ++s) all[s] = int(s);
    uploadDepthSlices(tex, st, format, all);
}

void uploadDepthSlices(GLuint& tex, const libbake::LayerStack& st, libbake::DepthFormat format, const std::vector<int>& slices) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    auto fill = [&](auto& depth, auto pack) {
        for (size_t k = 0; k < slices.size(); ++k)
            for (int c = 0; c < 4; ++c) {
                const int l = 4 * slices[k] + c;
                if (l >= st.layers) continue;
                for (size_t i = 0; i < plane; ++i) depth[(k * plane + i) * 4 + size_t(c)] = pack(st.depth[size_t(l) * plane + i]);
            }
    };
    if (format == libbake::DepthFormat::U8 || format == libbake::DepthFormat::U16) {
        std::vector<uint16_t> depth(plane * 4 * slices.size(), 65535);
        fill(depth, [](float d) { return libbake::toUnorm16(d); });
        makeArray(tex, GL_RGBA16, st.width, st.height, int(slices.size()), GL_RGBA, GL_UNSIGNED_SHORT, depth.data());
        return;
    }
    std::vector<float> depth(plane * 4 * slices.size(), 1.0f);
    fill(depth, [](float d) { return d; });
    makeArray(tex, GL_RGBA32F, st.width, st.height, int(slices.size()), GL_RGBA, GL_FLOAT, depth.data());
}

void uploadWholeSlices(GLuint& tex, const libbake::LayerStack& st, libbake::DepthFormat format,
                       const std::vector<int>& whole, bool pairs) {
    if (!pairs) {
        uploadDepthSlices(tex, st, format, whole);
    } else if (format == libbake::DepthFormat::U8 || format == libbake::DepthFormat::U16) {
        const std::vector<uint16_t> texels = libbake::wholePairs<uint16_t>(st, whole, [](float d) { return libbake::toUnorm16(d); });
        makeArray(tex, GL_RG16, st.width, st.height, int(whole.size()), GL_RG, GL_UNSIGNED_SHORT, texels.data());
    } else {
        const std::vector<float> texels = libbake::wholePairs<float>(st, whole, [](float d) { return d; });
        makeArray(tex, GL_RG32F, st.width, st.height, int(whole.size()), GL_RG, GL_FLOAT, texels.data());
    }
}

void uploadSparseDepth(GLuint* tex, GLuint& pages, GLuint& table, const libbake::LayerStack& st,
                       const libbake::SparseDepth& sparse, libbake::DepthFormat format, bool maps) {
    // Each axis's first slice (none where `tex` is null).
    if (tex) uploadWholeSlices(*tex, st, format, denseSlices(sparse), sparse.pairs);
    const libbake::SparsePool& pool = sparse.pool;
    if (format == libbake::DepthFormat::U8 || format == libbake::DepthFormat::U16) {
        const std::vector<uint16_t> texels = libbake::sparsePoolTexels<uint16_t>(
            st, sparse, [](float d) { return libbake::toUnorm16(d); }, uint16_t(65535));
        makeArray(pages, GL_RGBA16, pool.width(), pool.height(), pool.layers, GL_RGBA, GL_UNSIGNED_SHORT, texels.data());
    } else {
        const std::vector<float> texels = libbake::sparsePoolTexels<float>(st, sparse, [](float d) { return d; }, 1.0f);
        makeArray(pages, GL_RGBA32F, pool.width(), pool.height(), pool.layers, GL_RGBA, GL_FLOAT, texels.data());
    }
    glGenTextures(1, &table);
    glBindTexture(GL_TEXTURE_2D_ARRAY, table);
    const std::vector<uint32_t> tiles = sparse.tileTexels(maps);
    const int layers = sparse.tableLayers(maps);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, maps ? GL_RG32UI : GL_R32UI, sparse.tiles_x, sparse.tiles_y, layers);
    glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0, sparse.tiles_x, sparse.tiles_y, layers,
                    maps ? GL_RG_INTEGER : GL_RED_INTEGER, GL_UNSIGNED_INT, tiles.data());
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

std::vector<int> denseSlices(const libbake::SparseDepth& sparse) {
    std::vector<int> dense(size_t(sparse.dense));
    for (int s = 0; s < sparse.slices; ++s)
        if (sparse.code[size_t(s)] >= 0) dense[size_t(sparse.code[size_t(s)])] = s;
    return dense;
}

void uploadSparseLayers(GLuint& pages, GLenum internal, GLenum type, const libbake::LayerStack& st,
                        const libbake::SparseDepth& sparse, const std::function<uint32_t(size_t)>& value, uint32_t empty) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    const std::vector<uint32_t> pool = libbake::sparseLayerTexels<uint32_t>(
        st, sparse, [&](int l, size_t i) { return value(size_t(l) * plane + i); }, empty);
    makeArray(pages, internal, sparse.map_pool.width(), sparse.map_pool.height(), sparse.map_pool.layers * libbake::kMapPageLayers, GL_RGBA, type,
              pool.data());
}

void makeCompressedArray(GLuint& tex, GLenum internal, int w, int h, int count, const std::vector<uint8_t>& blocks) {
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, internal, w, h, count);
    glCompressedTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0, w, h, count, internal, GLsizei(blocks.size()), blocks.data());
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

std::string sparseDefines(const libbake::SparseDepth& sparse, bool maps) {
    // Each axis's first slice is whole (sliceCode in impostor_uniforms.glsl): axes 1 and 2's are named.
    std::vector<int> whole = denseSlices(sparse);
    whole.resize(3, 99);
    return "#define IMPOSTOR_SPARSE 1\n#define IMPOSTOR_WHOLE1 " + std::to_string(whole[1]) + "\n#define IMPOSTOR_WHOLE2 " +
           std::to_string(whole[2]) + "\n#define IMPOSTOR_POOL_SIDE " +
           std::to_string(sparse.pool.side) + ".0\n" + (sparse.pairs ? "#define IMPOSTOR_WHOLE_PAIRS 1\n" : "") +
           (maps ? "#define IMPOSTOR_SPARSE_MAPS 1\n#define IMPOSTOR_MAP_POOL_SIDE " + std::to_string(sparse.map_pool.side) +
                       ".0\n#define IMPOSTOR_MAP_PAGE " + std::to_string(sparse.map_page) + "\n"
                 : "");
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

// The smooth filter's footprints.
void uploadSmoothMask(GLuint& mask_tex, const libbake::Ktx2Image& mask) {
    glGenTextures(1, &mask_tex);
    glBindTexture(GL_TEXTURE_2D, mask_tex);
    uploadLevels(GL_TEXTURE_2D, GL_R16UI, GL_RED_INTEGER, GL_UNSIGNED_SHORT, mask);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

// The bilinear sampler the smooth filter and the pages' bilinear reads go through.
void linearSampler(GLuint& sampler) {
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
