// Sparse depth slices (libbake/sparse_depth.h).
#include "libbake/sparse_depth.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "libbake/atlas.h"
#include "libbake/encoding.h"
#include "libbake/gpu_bytes.h"
#include "libbake/ktx2.h"
#include "libbake/shader_data.h"

namespace libbake {

SparsePool sparsePool(uint64_t pages, int page) {
    SparsePool p;
    p.page = page;
    if (!pages) return p;
    // A power-of-two side, so a pool coordinate times the side is the texel coordinate exactly (a bilinear
    // read's weights are then a dense read's, bit for bit): of the sides from 16 to 2048, the one whose
    // slices hold the pages in the fewest texels (a row holds side / page pages, the rest unused), in at most
    // kMaxPoolSlices slices (a map's pool has kMapPageLayers slices per slice; GL 3.3 guarantees 256); 2048 where none
    // does.
    constexpr uint64_t kMaxPoolSlices = 64;
    uint64_t best = 0;
    for (int side = 2048; side >= 16; side /= 2) {
        const uint64_t per = uint64_t(side / page) * uint64_t(side / page);
        const uint64_t layers = (pages + per - 1) / per, texels = uint64_t(side) * uint64_t(side) * layers;
        if ((layers <= kMaxPoolSlices || side == 2048) && (!best || texels < best)) {
            best = texels;
            p.side = side;
            p.layers = int(layers);
        }
    }
    p.cols = p.rows = p.side / page;
    return p;
}

uint32_t pageEntry(const SparsePool& pool, uint64_t p) {
    const uint64_t per = uint64_t(pool.cols) * uint64_t(pool.rows);
    return uint32_t(p % uint64_t(pool.cols)) | uint32_t((p % per) / uint64_t(pool.cols)) << 8 | uint32_t(p / per) << 16;
}

SparseDepth sparseDepth(const LayerStack& joined, int axes, const glm::ivec3& base, int map_page) {
    SparseDepth s;
    s.map_page = map_page;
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
    // Which tiles of a slice (from layer `from` on) hold a layer, for pages `page` texels a side: the tiles
    // whose page holds a texel where layer `from` is present (its own tile's, and the tiles before whose page
    // reaches it).
    const size_t tiles = size_t(s.tiles_x) * size_t(s.tiles_y), plane = size_t(joined.width) * size_t(joined.height);
    auto mark = [&](int from, int page, uint32_t* out) {
        const float* first = joined.depth.data() + size_t(from) * plane;
        auto lo = [&](int v) { return v - page + 1 <= 0 ? 0 : (v - page + 1 + kSparseTile - 1) / kSparseTile; };
        for (int y = 0; y < joined.height; ++y)
            for (int x = 0; x < joined.width; ++x)
                if (first[size_t(y) * size_t(joined.width) + size_t(x)] < 1.0f)
                    for (int ty = lo(y); ty <= y / kSparseTile; ++ty)
                        for (int tx = lo(x); tx <= x / kSparseTile; ++tx) out[size_t(ty) * size_t(s.tiles_x) + size_t(tx)] = 1;
    };
    // The map pages (every map slice), the depth's (every slice: a later one's tiles are marked from its
    // layer 4 s, a whole one's from 4 s + 2, beyond its whole pair; each the tiles of the map slice that
    // starts there where the pages are the same size).
    s.map_slices = mapSlices(joined.layers);
    s.map_table.assign(size_t(s.map_slices) * tiles, 0);
    s.table.assign(size_t(s.slices) * tiles, 0);
    for (int m = 0; m < s.map_slices; ++m) mark(kMapPageLayers * m, map_page, s.map_table.data() + size_t(m) * tiles);
    // Pairs where every axis's texels with more than two boundaries are at most kWholePairsShare of those
    // with any (with sparse slices only: without them the preview keeps every slice whole, with no table).
    double share = 0.0;
    for (int k = 0; k < std::clamp(axes, 1, 3); ++k) {
        const int l0 = base[k], l2 = base[k] + 2;
        if (l0 >= joined.layers) continue;
        uint64_t seen = 0, more = 0;
        for (size_t i = 0; i < plane; ++i) {
            seen += joined.depth[size_t(l0) * plane + i] < 1.0f;
            more += l2 < joined.layers && joined.depth[size_t(l2) * plane + i] < 1.0f;
        }
        if (seen) share = std::max(share, double(more) / double(seen));
    }
    s.pairs = s.sparse > 0 && share <= kWholePairsShare;
    for (int slice = 0; slice < s.slices; ++slice) {
        const bool whole = s.code[size_t(slice)] >= 0;
        if (whole && !s.pairs) continue;
        const int from = 4 * slice + (whole ? 2 : 0);
        if (from >= joined.layers) continue;
        uint32_t* depth = s.table.data() + size_t(slice) * tiles;
        if (map_page == kSparsePage) std::copy_n(s.map_table.data() + size_t(from / kMapPageLayers) * tiles, tiles, depth);
        else mark(from, kSparsePage, depth);
    }
    auto place = [](std::vector<uint32_t>& table, uint64_t& pages, SparsePool& pool, int side) {
        for (uint32_t e : table) pages += e != 0;
        pool = sparsePool(pages + 1, side);  // and page 0, the empty one
        uint64_t page = 0;
        for (uint32_t& e : table)
            if (e) e = pageEntry(pool, ++page);
    };
    place(s.table, s.pages, s.pool, kSparsePage);
    place(s.map_table, s.map_pages, s.map_pool, map_page);
    return s;
}

std::vector<uint32_t> SparseDepth::tileTexels(bool maps) const {
    constexpr int kPerSlice = 4 / kMapPageLayers;
    const size_t tiles = size_t(tiles_x) * size_t(tiles_y), per = maps ? 2 : 1;
    const int layers = tableLayers(maps);
    std::vector<uint32_t> t(size_t(layers) * tiles * per, 0);
    for (int m = 0; m < layers; ++m) {
        // Table layer m: slice m's depth page, or with maps map slice m's page and, where m is a slice's first
        // map slice, that slice's depth page.
        const int slice = maps ? m / kPerSlice : m;
        const bool depth = !maps || m % kPerSlice == 0;
        for (size_t i = 0; i < tiles; ++i) {
            const size_t at = (size_t(m) * tiles + i) * per;
            if (depth) t[at] = table[size_t(slice) * tiles + i];
            if (maps) t[at + 1] = map_table[size_t(m) * tiles + i];
        }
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

namespace {

// One block map's pool (blockMapPools): `axes` its level-0 blocks per axis (axis k's layers from base[k]).
std::optional<std::vector<uint8_t>> blockPool(const SparseDepth& s, int width, int height, const std::vector<Ktx2Image>& axes,
                                              const glm::ivec3& base, uint32_t vk_format) {
    const size_t block = vkFormatTexelBytes(vk_format);
    const int bx = (width + 3) / 4, by = (height + 3) / 4;
    // Joined layer l's block (x, y), clamped to the map; null where no axis holds layer l (an axis's layers
    // end before the next axis's base, a multiple of 4).
    auto at = [&](int l, int x, int y) -> const uint8_t* {
        int k = -1;
        for (int j = 0; j < int(axes.size()) && j < 3; ++j)
            if (l >= base[j]) k = j;
        if (k < 0) return nullptr;
        const Ktx2Image& img = axes[size_t(k)];
        const int local = l - base[k];
        if (local >= std::max(1, img.layers) || img.levels.empty()) return nullptr;
        const size_t i = (size_t(local) * size_t(by) + size_t(std::min(y, by - 1))) * size_t(bx) + size_t(std::min(x, bx - 1));
        return (i + 1) * block <= img.levels[0].size() ? img.levels[0].data() + i * block : nullptr;
    };
    const size_t tiles = size_t(s.tiles_x) * size_t(s.tiles_y);
    constexpr int kBlocks = kBlockPage / 4;
    const uint8_t* empty = nullptr;
    constexpr int n = kMapPageLayers;
    for (int slice = 0; slice < s.map_slices; ++slice)
        for (size_t t = 0; t < tiles; ++t) {
            if (s.map_table[size_t(slice) * tiles + t]) continue;
            const int tx = int(t % size_t(s.tiles_x)), ty = int(t / size_t(s.tiles_x));
            for (int c = 0; c < n; ++c)
                for (int j = 0; j < kBlocks; ++j)
                    for (int i = 0; i < kBlocks; ++i) {
                        const uint8_t* b = at(n * slice + c, 2 * tx + i, 2 * ty + j);
                        if (!b) continue;
                        if (!empty) empty = b;
                        else if (std::memcmp(b, empty, block) != 0) return std::nullopt;
                    }
        }
    const SparsePool& pool = s.map_pool;
    const size_t side = size_t(pool.side / 4);  // blocks a pool row
    std::vector<uint8_t> out(side * side * size_t(pool.layers) * n * block, 0);
    if (empty)
        for (size_t o = 0; o < out.size(); o += block) std::memcpy(out.data() + o, empty, block);
    for (int slice = 0; slice < s.map_slices; ++slice)
        for (size_t t = 0; t < tiles; ++t) {
            const uint32_t e = s.map_table[size_t(slice) * tiles + t];
            if (!e) continue;
            const int tx = int(t % size_t(s.tiles_x)), ty = int(t / size_t(s.tiles_x));
            const size_t col = e & 255u, row = (e >> 8) & 255u, layer = e >> 16;
            for (int c = 0; c < n; ++c)
                for (int j = 0; j < kBlocks; ++j)
                    for (int i = 0; i < kBlocks; ++i)
                        if (const uint8_t* b = at(n * slice + c, 2 * tx + i, 2 * ty + j))
                            std::memcpy(out.data() + (((layer * n + size_t(c)) * side + row * kBlocks + size_t(j)) * side +
                                                      col * kBlocks + size_t(i)) * block,
                                        b, block);
        }
    return out;
}

}  // namespace

std::optional<BlockPools> blockMapPools(const Atlas& a, const SparseDepth& s, const glm::ivec3& base) {
    const bool normals = a.has_normal && a.normal_blocks, albedo = a.has_albedo && a.albedo_blocks;
    if (s.map_page != kBlockPage || s.sparse == 0 || (!normals && !albedo) || (a.has_normal && !normals) ||
        (a.has_albedo && !albedo))
        return std::nullopt;
    BlockPools p;
    for (const char* map : {"normal", "albedo"}) {
        const bool normal = map[0] == 'n';
        if (!(normal ? normals : albedo)) continue;
        std::optional<std::vector<uint8_t>> pool =
            blockPool(s, a.width, a.height, readBlockMaps(a, map), base, normal ? a.normal_blocks : a.albedo_blocks);
        if (!pool) return std::nullopt;
        (normal ? p.normal : p.albedo) = std::move(*pool);
    }
    return p;
}

std::optional<PagedMaps> pagedMaps(const Atlas& a, const LayerStack& joined, const SparseDepth& s, const glm::ivec3& base) {
    std::vector<int> axis_layers;
    for (const AtlasAxis& ax : a.bakes) axis_layers.push_back(ax.layers);
    if (!pagedMapsSave(a.width, a.height, a.resolution, a.frameCount(), axis_layers, a.depth_format, a.has_normal,
                       a.has_albedo, a.normal_blocks, a.albedo_blocks, int64_t(s.pages), int64_t(s.map_pages)))
        return std::nullopt;
    PagedMaps p;
    if (a.normal_blocks || a.albedo_blocks) {
        p.blocks = blockMapPools(a, s, base);
        if (!p.blocks) return std::nullopt;
    } else {
        const std::optional<SparseMaps> values = sparseMaps(joined, s, false);
        if (!values) return std::nullopt;
        p.values = *values;
    }
    return p;
}

}  // namespace libbake
