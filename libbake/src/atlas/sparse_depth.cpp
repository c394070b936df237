// Sparse depth slices (libbake/sparse_depth.h).
#include "libbake/sparse_depth.h"

#include <algorithm>
#include <cmath>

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
        if (e) e = uint32_t(++s.pages);
    s.pool = sparsePool(s.pages);
    return s;
}

}  // namespace libbake
