// Sparse depth (issue 23): how the reference preview stores the depth slices beyond each bake axis's first.
// Slice 0 of an axis (its layers 0-3) holds every texel the axis sees and stays whole; a later slice holds
// only the texels with more than four (eight, ...) boundaries, 0.3 % of the duck's. Such a slice is cut into
// 8 x 8 tiles, each read through a 9 x 9 page (the tile and the first column and row of the next one, so a
// nearest or bilinear read anchored in the tile reads its page alone), and only the pages where some of
// their 81 texels holds a layer of the slice are stored, in a pool of pages; a table per slice maps each
// tile to its page or to none (every depth there 1, the sentinel, which the shader returns unread). The shader reads a sparse slice only where the slice before it is full
// (impostor_sampling.glsl: a column stops at its first empty slice), so the table's read is paid where a
// column has more than four boundaries.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "libbake/bake.h"

namespace libbake {

constexpr int kSparseTile = 8;   // texels per side of a tile
constexpr int kSparsePage = 9;   // texels per side of its page: the tile and the next tile's first column and row
// The pool's shape for `pages` pages: a 2D array of `layers` slices of side x side texels (a power of two,
// 16 to 2048), each holding cols x rows pages (side / 9 a side, the rest of a row unused).
struct SparsePool {
    int side = 0, cols = 0, rows = 0, layers = 0;
    int width() const { return side; }
    int height() const { return side; }
};
SparsePool sparsePool(uint64_t pages);

struct SparseDepth {
    int slices = 0;                   // ceil(J / 4): the joined stack's RGBA slices
    std::vector<int> code;            // per slice: >= 0 its slice in the whole (dense) texture; -(j + 1): sparse slice j
    int dense = 0;                    // slices stored whole (one per axis)
    int sparse = 0;                   // slices stored as pages
    int tiles_x = 0, tiles_y = 0;     // tiles per row and column of the atlas
    std::vector<uint32_t> table;      // [j][ty][tx]: page + 1, 0 where no texel of its page holds a layer of the slice
    uint64_t pages = 0;
    SparsePool pool;
};

// Which tiles of which slices hold layers, for the joined stack (libbake::joinAxes) of `axes` axes whose
// first layers are `base` (multiples of 4). A slice holds a layer at a texel where its first layer's depth
// is below the sentinel (1): layers increase, so the others are 1 there too.
SparseDepth sparseDepth(const LayerStack& joined, int axes, const glm::ivec3& base);

// The pool's texels for one channel type: page p's texel (i, j) is the slice's texel (8 tx + i, 8 ty + j)
// (clamped to the atlas), RGBA = its four layers, as `pack` turns a depth into the stored value; `fill`
// where the pool has no page.
template <class T, class Pack>
std::vector<T> sparsePoolTexels(const LayerStack& joined, const SparseDepth& s, Pack pack, T fill) {
    const int pw = s.pool.width(), ph = s.pool.height();
    std::vector<T> texels(size_t(pw) * size_t(ph) * size_t(s.pool.layers) * 4, fill);
    const size_t plane = size_t(joined.width) * size_t(joined.height);
    for (int slice = 0; slice < s.slices; ++slice) {
        if (s.code[size_t(slice)] >= 0) continue;
        const int j = -s.code[size_t(slice)] - 1;
        for (int ty = 0; ty < s.tiles_y; ++ty)
            for (int tx = 0; tx < s.tiles_x; ++tx) {
                const uint32_t e = s.table[(size_t(j) * size_t(s.tiles_y) + size_t(ty)) * size_t(s.tiles_x) + size_t(tx)];
                if (!e) continue;
                const uint64_t p = e - 1, per = uint64_t(s.pool.cols) * uint64_t(s.pool.rows);
                const size_t layer = size_t(p / per), row = size_t((p % per) / uint64_t(s.pool.cols)), col = size_t(p % uint64_t(s.pool.cols));
                for (int y = 0; y < kSparsePage; ++y)
                    for (int x = 0; x < kSparsePage; ++x) {
                        const int ax = std::min(tx * kSparseTile + x, joined.width - 1);
                        const int ay = std::min(ty * kSparseTile + y, joined.height - 1);
                        const size_t out = ((layer * size_t(ph) + row * kSparsePage + size_t(y)) * size_t(pw) +
                                            col * kSparsePage + size_t(x)) * 4;
                        for (int c = 0; c < 4; ++c) {
                            const int l = 4 * slice + c;
                            texels[out + size_t(c)] =
                                l < joined.layers ? pack(joined.depth[size_t(l) * plane + size_t(ay) * size_t(joined.width) + size_t(ax)]) : fill;
                        }
                    }
            }
    }
    return texels;
}

}  // namespace libbake
