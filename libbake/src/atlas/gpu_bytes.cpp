#include "libbake/gpu_bytes.h"

#include <algorithm>

#include "libbake/block_compression.h"
#include "libbake/layer_filters.h"
#include "libbake/shader_data.h"
#include "libbake/sparse_depth.h"

namespace libbake {

GpuBytes gpuBytes(int width, int height, int resolution, int frames, const std::vector<int>& axis_layers,
                  DepthFormat depth_format, bool normals, bool albedo, uint32_t normal_blocks,
                  uint32_t albedo_blocks, int64_t depth_pages, bool sparse_maps, int64_t map_pages,
                  PyramidShape pyramid, int whole_layers) {
    GpuBytes g;
    if (width < 1 || height < 1 || resolution < 1 || frames < 1 || axis_layers.empty()) return g;
    int joined = 0;
    for (size_t k = 0; k < axis_layers.size(); ++k) joined = (k ? (joined + 3) / 4 * 4 : 0) + axis_layers[k];
    const uint64_t plane = uint64_t(width) * uint64_t(height);
    const bool wide = depth_format == DepthFormat::F16 || depth_format == DepthFormat::F32;
    const uint64_t texel = wide ? 16 : 8;
    const uint64_t slices = uint64_t((joined + 3) / 4), dense = std::min<uint64_t>(slices, axis_layers.size());
    const bool sparse = depth_pages >= 0 && slices > dense;
    // As libpreview uploads them (uploadSparseDepth, uploadSparseLayers): the whole slices (whole_layers 2:
    // their pairs, two channels, libbake::wholePairs, and their four layers in pages where a texel has more;
    // 0: none, firstSliceInPyramid), the pool (page 0 the empty one), the table (a texel per tile and slice, R32UI; with paged maps one per map slice, RG32UI); a paged map
    // kMapPageLayers pool slices per map pool slice and nothing whole (no mips: --normal-lod uploads the normals whole on use;
    // block maps' pages are kBlockPage a side, blockMapPools).
    const SparsePool pool = sparsePool(sparse ? uint64_t(depth_pages) + 1 : 0);
    const uint64_t pool_texels = uint64_t(pool.side) * uint64_t(pool.side) * uint64_t(pool.layers);
    const bool maps = sparse && sparse_maps && map_pages >= 0;
    const SparsePool map_pool =
        sparsePool(maps ? uint64_t(map_pages) + 1 : 0, normal_blocks || albedo_blocks ? kBlockPage : kSparsePage);
    const uint64_t map_pool_texels =
        uint64_t(map_pool.side) * uint64_t(map_pool.side) * uint64_t(map_pool.layers) * kMapPageLayers;
    // A paged map's pool: 4 bytes a texel (PNG maps as RGB10_A2 and SRGB8_ALPHA8), or its blocks.
    auto pool_bytes = [&](uint32_t blocks) {
        return blocks ? blockBytes(map_pool.side, map_pool.side, blocks) * uint64_t(map_pool.layers) * kMapPageLayers
                      : map_pool_texels * 4;
    };
    if (!sparse) {
        // At most four layers, stored sparse: none where the pyramid holds the slice (firstSliceInPyramid).
        g.depth = depth_pages >= 0 && slices == 1 && whole_layers == 0 ? 0 : plane * slices * texel;
    } else {
        const uint64_t tiles = uint64_t((width + kSparseTile - 1) / kSparseTile) * uint64_t((height + kSparseTile - 1) / kSparseTile);
        const uint64_t table_layers = maps ? uint64_t(mapSlices(joined)) : slices;
        const uint64_t whole = plane * dense * texel * uint64_t(std::clamp(whole_layers, 0, 4)) / 4;  // RGBA, RG pairs or none
        g.depth = whole + pool_texels * texel + tiles * table_layers * (maps ? 8 : 4);
    }
    if (normals && maps) {
        g.normal = pool_bytes(normal_blocks);
    } else if (normals) {
        int w = width, h = height;
        auto level = [&](int lw, int lh) {
            return (normal_blocks ? blockBytes(lw, lh, normal_blocks) : uint64_t(lw) * uint64_t(lh) * 4) * uint64_t(joined);
        };
        g.normal = level(w, h);
        for (int k = 1; k <= normalMipCount(width, height); ++k) {
            w = std::max(1, w >> 1), h = std::max(1, h >> 1);
            g.normal += level(w, h);
        }
    }
    if (albedo)
        g.albedo = maps            ? pool_bytes(albedo_blocks)
                 : albedo_blocks ? blockBytes(width, height, albedo_blocks) * uint64_t(joined)
                                 : plane * uint64_t(joined) * 4;
    // The smooth filter's mask, where the default draw filters smoothly (defaultReach: several axes); one-axis
    // atlases draw nearest texels by default and upload it on first use.
    g.smooth_mask = defaultReach(true, int(axis_layers.size())) == PyramidReach::Smooth ? plane * 2 : 0;
    const PyramidShape shape = pyramid.size > 0 ? pyramid : pyramidShape(resolution);
    uint64_t levels = 0;
    for (int k = 0; k < shape.levels; ++k) levels += uint64_t(shape.size >> k) * uint64_t(shape.size >> k);
    g.pyramid = levels * 8 * uint64_t(frames) * axis_layers.size();
    if (axis_layers.size() > 1) {
        const int u = unionGridSide(shape, frames);
        int first = 0;
        while (u > 0 && (shape.size >> first) > u) ++first;
        for (int k = first; u > 0 && k < shape.levels; ++k) {
            const uint64_t s = uint64_t(shape.size >> k);
            g.union_grid += s * s * s * uint64_t(frames);
        }
    }
    g.bounds = uint64_t(frames) * 8 * 16;  // a row of 8 RGBA32F texels: the box, the ball, the 26-DOP's slabs
    return g;
}

bool firstSliceInPyramid(int axes, int layers, DepthFormat depth_format, bool pairs) {
    const bool unorm = depth_format == DepthFormat::U8 || depth_format == DepthFormat::U16;
    return axes == 1 && unorm && (layers <= 4 || pairs) && defaultReach(true, axes) == PyramidReach::Own;
}

int wholeDepthLayers(int axes, int layers, DepthFormat depth_format, bool pairs) {
    return firstSliceInPyramid(axes, layers, depth_format, pairs) ? 0 : pairs ? 2 : 4;
}

bool pagedMapsSave(int width, int height, int resolution, int frames, const std::vector<int>& axis_layers,
                   DepthFormat depth_format, bool normals, bool albedo, uint32_t normal_blocks, uint32_t albedo_blocks,
                   int64_t depth_pages, int64_t map_pages) {
    auto total = [&](bool paged) {
        return gpuBytes(width, height, resolution, frames, axis_layers, depth_format, normals, albedo, normal_blocks,
                        albedo_blocks, depth_pages, paged, paged ? map_pages : -1)
            .total();
    };
    return map_pages >= 0 && depth_pages >= 0 && total(true) < total(false);
}

}  // namespace libbake
