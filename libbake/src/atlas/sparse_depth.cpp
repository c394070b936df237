// Sparse depth slices (libbake/sparse_depth.h).
#include "libbake/sparse_depth.h"

#include <algorithm>
#include <cmath>

#include "libbake/encoding.h"
#include "libbake/shader_data.h"

namespace libbake {

SparsePool sparsePool(uint64_t pages) {
    SparsePool p;
    if (!pages) return p;
    // A power-of-two side, so a pool coordinate times the side is the texel coordinate exactly (a bilinear
    // read's weights are then a dense read's, bit for bit), holding as many pages as needed up to 2048.
    int side = 16;
    while (side < 2048 && uint64_t(side / kSparsePage) * uint64_t(side / kSparsePage) < pages) side *= 2;
    p.side = side;
    p.cols = p.rows = side / kSparsePage;
    const uint64_t per = uint64_t(p.cols) * uint64_t(p.rows);
    p.layers = int((pages + per - 1) / per);
    return p;
}

uint32_t pageEntry(const SparsePool& pool, uint64_t p) {
    const uint64_t per = uint64_t(pool.cols) * uint64_t(pool.rows);
    return uint32_t(p % uint64_t(pool.cols)) | uint32_t((p % per) / uint64_t(pool.cols)) << 8 | uint32_t(p / per) << 16;
}

SparseDepth sparseDepth(const LayerStack& joined, int axes, const glm::ivec3& base) {
    SparseDepth s;
    s.slices = (joined.layers + 3) / 4;
    s.code.assign(size_t(s.slices), 0);
    int sparse = 0;
    for (int slice = 0; slice < s.slices; ++slice) {
        int dense = -1;
        for (int k = 0; k < std::clamp(axes, 1, 3); ++k)
            if (base[k] / 4 == slice) dense = k;
        if (dense >= 0) {
            s.code[size_t(slice)] = dense;
            ++s.dense;
        } else {
            s.code[size_t(slice)] = -(++sparse);
        }
    }
    s.sparse = sparse;
    s.tiles_x = (joined.width + kSparseTile - 1) / kSparseTile;
    s.tiles_y = (joined.height + kSparseTile - 1) / kSparseTile;
    s.table.assign(size_t(s.sparse) * size_t(s.tiles_x) * size_t(s.tiles_y), 0);
    const size_t plane = size_t(joined.width) * size_t(joined.height);
    for (int slice = 0; slice < s.slices; ++slice) {
        if (s.code[size_t(slice)] >= 0) continue;
        const size_t j = size_t(-s.code[size_t(slice)] - 1);
        const float* first = joined.depth.data() + size_t(4 * slice) * plane;
        for (int y = 0; y < joined.height; ++y)
            for (int x = 0; x < joined.width; ++x)
                if (first[size_t(y) * size_t(joined.width) + size_t(x)] < 1.0f)
                    // The pages holding it: its tile's, and the tile's before where it is a first column or row
                    // (the apron of that page).
                    for (int ty = y / kSparseTile - (y % kSparseTile == 0 && y > 0); ty <= y / kSparseTile; ++ty)
                        for (int tx = x / kSparseTile - (x % kSparseTile == 0 && x > 0); tx <= x / kSparseTile; ++tx)
                            s.table[(j * size_t(s.tiles_y) + size_t(ty)) * size_t(s.tiles_x) + size_t(tx)] = 1;
    }
    for (uint32_t& e : s.table)
        if (e) ++s.pages;
    s.pool = sparsePool(s.pages + 1);  // and page 0, the empty one
    uint64_t page = 0;
    for (uint32_t& e : s.table)
        if (e) e = pageEntry(s.pool, ++page);
    return s;
}

std::optional<uint32_t> absentValue(const LayerStack& st, const SparseDepth& sparse,
                                    const std::function<uint32_t(size_t)>& value) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    std::optional<uint32_t> v;
    for (int s = 0; s < sparse.slices; ++s) {
        if (sparse.code[size_t(s)] >= 0) continue;
        for (int l = 4 * s; l < std::min(4 * s + 4, st.layers); ++l)
            for (size_t i = 0; i < plane; ++i) {
                const size_t at = size_t(l) * plane + i;
                if (st.depth[at] < 1.0f) continue;
                const uint32_t here = value(at);
                if (v && *v != here) return std::nullopt;
                v = here;
            }
    }
    return v ? v : std::optional<uint32_t>(value(0));  // every texel holds every layer: page 0 is never read
}

uint32_t previewNormalTexel(const LayerStack& joined, size_t i) { return packNormal10(joined.normalAt(i)); }

bool sparseMaps(const LayerStack& joined, const SparseDepth& sparse, bool block_maps) {
    if (block_maps || sparse.sparse == 0 || (joined.normal.empty() && joined.albedo.empty())) return false;
    if (!joined.normal.empty() && !absentValue(joined, sparse, [&](size_t i) { return previewNormalTexel(joined, i); })) return false;
    if (!joined.albedo.empty() && !absentValue(joined, sparse, [&](size_t i) { return joined.albedo[i]; })) return false;
    return true;
}

}  // namespace libbake
