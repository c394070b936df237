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
    // read's weights are then a dense read's, bit for bit): of the sides from 16 to 2048, the one whose
    // slices hold the pages in the fewest texels (a row holds side / 9 pages, the rest unused), in at most
    // kMaxPoolSlices slices (a map's pool has 4 slices per slice; GL 3.3 guarantees 256); 2048 where none
    // does.
    constexpr uint64_t kMaxPoolSlices = 64;
    uint64_t best = 0;
    for (int side = 2048; side >= 16; side /= 2) {
        const uint64_t per = uint64_t(side / kSparsePage) * uint64_t(side / kSparsePage);
        const uint64_t layers = (pages + per - 1) / per, texels = uint64_t(side) * uint64_t(side) * layers;
        if ((layers <= kMaxPoolSlices || side == 2048) && (!best || texels < best)) {
            best = texels;
            p.side = side;
            p.layers = int(layers);
        }
    }
    p.cols = p.rows = p.side / kSparsePage;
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
    // Which tiles of every slice hold a layer: the map pages (every slice), the depth's (the later slices).
    const size_t tiles = size_t(s.tiles_x) * size_t(s.tiles_y), plane = size_t(joined.width) * size_t(joined.height);
    s.map_table.assign(size_t(s.slices) * tiles, 0);
    for (int slice = 0; slice < s.slices; ++slice) {
        const float* first = joined.depth.data() + size_t(4 * slice) * plane;
        uint32_t* mark = s.map_table.data() + size_t(slice) * tiles;
        for (int y = 0; y < joined.height; ++y)
            for (int x = 0; x < joined.width; ++x)
                if (first[size_t(y) * size_t(joined.width) + size_t(x)] < 1.0f)
                    // The pages holding it: its tile's, and the tile's before where it is a first column or row
                    // (the apron of that page).
                    for (int ty = y / kSparseTile - (y % kSparseTile == 0 && y > 0); ty <= y / kSparseTile; ++ty)
                        for (int tx = x / kSparseTile - (x % kSparseTile == 0 && x > 0); tx <= x / kSparseTile; ++tx)
                            mark[size_t(ty) * size_t(s.tiles_x) + size_t(tx)] = 1;
    }
    s.table.assign(size_t(s.sparse) * tiles, 0);
    for (int slice = 0; slice < s.slices; ++slice)
        if (s.code[size_t(slice)] < 0)
            std::copy_n(s.map_table.data() + size_t(slice) * tiles, tiles, s.table.data() + size_t(-s.code[size_t(slice)] - 1) * tiles);
    auto place = [](std::vector<uint32_t>& table, uint64_t& pages, SparsePool& pool) {
        for (uint32_t e : table) pages += e != 0;
        pool = sparsePool(pages + 1);  // and page 0, the empty one
        uint64_t page = 0;
        for (uint32_t& e : table)
            if (e) e = pageEntry(pool, ++page);
    };
    place(s.table, s.pages, s.pool);
    place(s.map_table, s.map_pages, s.map_pool);
    return s;
}

std::vector<uint32_t> SparseDepth::tileTexels(bool maps) const {
    const size_t tiles = size_t(tiles_x) * size_t(tiles_y), per = maps ? 2 : 1;
    std::vector<uint32_t> t(size_t(slices) * tiles * per, 0);
    for (int slice = 0; slice < slices; ++slice)
        for (size_t i = 0; i < tiles; ++i) {
            const size_t at = (size_t(slice) * tiles + i) * per;
            if (code[size_t(slice)] < 0) t[at] = table[size_t(-code[size_t(slice)] - 1) * tiles + i];
            if (maps) t[at + 1] = map_table[size_t(slice) * tiles + i];
        }
    return t;
}

std::optional<uint32_t> absentValue(const LayerStack& st, const std::function<uint32_t(size_t)>& value) {
    std::optional<uint32_t> v;
    for (size_t at = 0; at < st.depth.size(); ++at) {
        if (st.depth[at] < 1.0f) continue;
        const uint32_t here = value(at);
        if (v && *v != here) return std::nullopt;
        v = here;
    }
    return v ? v : std::optional<uint32_t>(value(0));  // every texel holds every layer: page 0 is never read
}

uint32_t previewNormalTexel(const LayerStack& joined, size_t i) { return packNormal10(joined.normalAt(i)); }

std::optional<SparseMaps> sparseMaps(const LayerStack& joined, const SparseDepth& sparse, bool block_maps) {
    if (block_maps || sparse.sparse == 0 || (joined.normal.empty() && joined.albedo.empty())) return std::nullopt;
    SparseMaps m;
    if (!joined.normal.empty()) {
        const std::optional<uint32_t> v = absentValue(joined, [&](size_t i) { return previewNormalTexel(joined, i); });
        if (!v) return std::nullopt;
        m.normal_empty = *v;
    }
    if (!joined.albedo.empty()) {
        const std::optional<uint32_t> v = absentValue(joined, [&](size_t i) { return joined.albedo[i]; });
        if (!v) return std::nullopt;
        m.albedo_empty = *v;
    }
    return m;
}

}  // namespace libbake
