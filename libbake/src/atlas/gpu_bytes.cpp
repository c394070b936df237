#include "libbake/gpu_bytes.h"

#include <algorithm>

#include "libbake/block_compression.h"
#include "libbake/layer_filters.h"
#include "libbake/sparse_depth.h"

namespace libbake {

GpuBytes gpuBytes(int width, int height, int resolution, int frames, const std::vector<int>& axis_layers,
                  DepthFormat depth_format, bool normals, bool albedo, uint32_t normal_blocks,
                  uint32_t albedo_blocks, int64_t depth_pages) {
    GpuBytes g;
    if (width < 1 || height < 1 || resolution < 1 || frames < 1 || axis_layers.empty()) return g;
    int joined = 0;
    for (size_t k = 0; k < axis_layers.size(); ++k) joined = (k ? (joined + 3) / 4 * 4 : 0) + axis_layers[k];
    const uint64_t plane = uint64_t(width) * uint64_t(height);
    const bool wide = depth_format == DepthFormat::F16 || depth_format == DepthFormat::F32;
    const uint64_t texel = wide ? 16 : 8;
    const uint64_t slices = uint64_t((joined + 3) / 4), dense = std::min<uint64_t>(slices, axis_layers.size());
    if (depth_pages < 0 || slices == dense) {
        g.depth = plane * slices * texel;
    } else {  // as libpreview's uploadSparseDepth: the whole slices, a pool of at least one page, the table
        const SparsePool pool = sparsePool(std::max<uint64_t>(1, uint64_t(depth_pages)));
        const uint64_t tiles = uint64_t((width + kSparseTile - 1) / kSparseTile) * uint64_t((height + kSparseTile - 1) / kSparseTile);
        g.depth = plane * dense * texel + uint64_t(pool.width()) * uint64_t(pool.height()) * uint64_t(pool.layers) * texel +
                  tiles * (slices - dense) * 4;
    }
    if (normals) {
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
    if (albedo) g.albedo = albedo_blocks ? blockBytes(width, height, albedo_blocks) * uint64_t(joined) : plane * uint64_t(joined) * 4;
    g.smooth_mask = plane * 2;
    int size = 1;
    while (size < resolution) size *= 2;
    uint64_t levels = 0;
    for (int s = size; s >= 1; s /= 2) levels += uint64_t(s) * uint64_t(s);
    g.pyramid = levels * 8 * uint64_t(frames) * axis_layers.size();
    if (axis_layers.size() > 1) {
        const int u = unionGridSide(size, frames);
        if (u > 0)
            for (int s = u; s >= 1; s /= 2) g.union_grid += uint64_t(s) * uint64_t(s) * uint64_t(s) * uint64_t(frames);
    }
    g.bounds = uint64_t(frames) * 3 * 16;
    return g;
}

}  // namespace libbake
