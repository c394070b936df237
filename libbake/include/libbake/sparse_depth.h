// Sparse layers (issue 23): how the reference preview stores the layers beyond each bake axis's first four
// (or two), and the normals and albedo of every layer. Slice 0 of an axis (its layers 0-3) holds every texel
// the axis sees and stays whole (the march reads it at every step). Where few texels have more than two
// boundaries on every axis (kWholePairsShare; 0.6 % of the one-axis duck's), only its layers 0-1 stay whole,
// two channels (`pairs`), the pair holding (1, 0) where a texel has more, which no texel can hold (an absent
// layer 0 has every layer absent), and that texel's layers 0-3 are read from a page; a later slice holds only
// the texels with more than four (eight, ...) boundaries, 0.3 % of the duck's. Such a slice is cut into 8 x 8 tiles,
// each read through a 9 x 9 page (the tile and the first column and row of the next one, so a nearest or
// bilinear read anchored in the tile reads its page alone), and only the pages where some of their 81 texels
// holds a layer of the slice are stored, in a pool of pages; a table per slice maps each tile to its page or
// to none (every depth there 1, the sentinel, which the shader returns unread). The shader reads a sparse
// slice only where the slice before it is full (impostor_sampling.glsl: a column stops at its first empty
// slice), so the table's read is paid where a column has more than four boundaries.
// The per-layer maps (PNG normals and albedo, where sparseMaps) are paged the same way for every pair of
// layers (kMapPageLayers), the first ones too, in a pool of their own: a normal or albedo read is then the
// table's read and one page read whatever the layer (a read that chose between a whole texture and a page
// ran both on llvmpipe). Pairs, not the depth's slices of four: most texels of a solid have one interval
// (the duck's 99 %), so a page of four layers held two absent ones wherever its tile had one interval.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "libbake/bake.h"

namespace libbake {

constexpr int kSparseTile = 8;   // texels per side of a tile
constexpr int kSparsePage = 9;   // texels per side of its page: the tile and the next tile's first column and row
constexpr int kBlockPage = 12;   // a block map's page (--textures bc, astc): 3 x 3 blocks of 4 x 4 texels, the tile
                                 // and the next tile's first four columns and rows (whole blocks)
constexpr int kMapPageLayers = 2;  // layers per map page: map slice m holds layers 2 m and 2 m + 1 (since 2026-12-25;
                                   // before, the depth's slices of 4)
// The map slices of a stack of J layers: ceil(J / kMapPageLayers), each holding kMapPageLayers layers.
constexpr int mapSlices(int layers) { return (layers + kMapPageLayers - 1) / kMapPageLayers; }
// The pool's shape for `pages` pages of `page` texels a side: a 2D array of `layers` slices of side x side
// texels (a power of two, 16 to 2048), each holding cols x rows pages (side / page a side, the rest of a row
// unused).
struct SparsePool {
    int side = 0, cols = 0, rows = 0, layers = 0, page = kSparsePage;
    int width() const { return side; }
    int height() const { return side; }
};
SparsePool sparsePool(uint64_t pages, int page = kSparsePage);

// The largest share of an axis's texels (those with a layer) with more than two boundaries at which each
// axis's first slice keeps only its pair whole: such a texel's column reads its first slice's page, two
// fetches more, and those columns lie where parts overlap, which rays cross often. Measured at 512^2 on
// llvmpipe, verify's 28 views: the one-axis duck, 0.6 %, fetches 26.61 -> 26.93 per pixel (+1.2 %), the frame
// the same within noise, for 1 MiB less; the one-axis bunny_closed, 3.4 %, 28.26 -> 31.81 (+12.6 %, the most
// 455 -> 695) and its frame 79-89 -> 86-96 ms, for 0.9 MiB; the three-axis duck, up to 29.8 % (its y axis),
// 38.8 -> 43.2 and 3 % slower, for 2.5 MiB.
constexpr double kWholePairsShare = 0.01;

struct SparseDepth {
    int slices = 0;                   // ceil(J / 4): the joined stack's RGBA slices
    bool pairs = false;               // each axis's first slice whole as its pair (wholePairs), its four layers in
                                      // pages where a texel has more (sparse slices and kWholePairsShare only)
    std::vector<int> code;            // per slice: >= 0 its slice in the whole (dense) texture; -(j + 1): sparse slice j
    int dense = 0;                    // slices stored whole (one per axis)
    int sparse = 0;                   // slices stored as pages
    int tiles_x = 0, tiles_y = 0;     // tiles per row and column of the atlas
    std::vector<uint32_t> table;      // [slice][ty][tx], every slice: its page's place in the pool, column | row << 8 |
                                      // pool slice << 16 (pageEntry), 0 (page 0's place) where no texel of its page holds a
                                      // layer of the slice (of a whole slice, with `pairs`: a layer 4 s + 2, beyond the pair)
    uint64_t pages = 0;               // stored pages (1 to pages; the pool also holds page 0, the empty one), the
                                      // whole slices' and the later ones'
    SparsePool pool;
    // The per-layer maps' pages: every map slice's (kMapPageLayers layers; the first ones too) by the same
    // rule, in a pool of their own, map_page texels a side (kSparsePage; kBlockPage for block maps, whose
    // page holds whole blocks).
    int map_page = kSparsePage;
    int map_slices = 0;               // ceil(J / kMapPageLayers)
    std::vector<uint32_t> map_table;  // [map slice][ty][tx]: its map page's place in map_pool (pageEntry), 0 none
    uint64_t map_pages = 0;           // stored map pages
    SparsePool map_pool;
    // The tile table as the preview uploads it, one texel per tile and layer of the table (tableLayers):
    // without `maps`, layer s holds slice s's depth page (R32UI); with them, layer m holds
    // map slice m's page in G and, in R, the depth page of the slice it begins where it begins one (m = 2 s;
    // RG32UI). A texel of 8 bytes, not 12 with both map pages of a slice in one: on llvmpipe that table made
    // the duck's frame 2-3 % slower.
    std::vector<uint32_t> tileTexels(bool maps) const;
    int tableLayers(bool maps) const { return maps ? map_slices : slices; }
};

// Which tiles of which slices hold layers, for the joined stack (libbake::joinAxes) of `axes` axes whose
// first layers are `base` (multiples of 4). A slice holds a layer at a texel where its first layer's depth
// is below the sentinel (1): layers increase, so the others are 1 there too; with `pairs` a whole slice (an
// axis's first) has a page where its layer 2 is (beyond the whole pair, wholePairs). A tile's page is stored where
// some texel it holds (the tile and, for a map_page of kBlockPage, the next tile's first four columns and
// rows) holds a layer of the slice.
SparseDepth sparseDepth(const LayerStack& joined, int axes, const glm::ivec3& base, int map_page = kSparsePage);

// What a per-layer map holds (value(texel index of the stack)) at every absent layer, where that is one
// value (the map's page 0 then holds it); none where it differs.
std::optional<uint32_t> absentValue(const LayerStack& joined, const std::function<uint32_t(size_t)>& value);
// The normals as the preview uploads them (RGB10_A2 of the decoded normal) and the albedo (SRGB8_ALPHA8, the
// packed word); where both (those the stack has) hold one value at every absent layer, the preview pages
// them (IMPOSTOR_SPARSE_MAPS), with those values in page 0; else they stay whole. PNG maps only: block maps
// are paged by blockMapPools. Only with sparse slices (more than four layers on some axis): without, the
// preview stores every layer whole (paging them through a table of their own took the Box's 40.1 MiB to 28.4
// but its frame 3-13 % slower on llvmpipe: not kept). And only where the pages take less memory than the
// whole maps (libbake::pagedMapsSave).
uint32_t previewNormalTexel(const LayerStack& joined, size_t i);
struct SparseMaps {
    uint32_t normal_empty = 0, albedo_empty = 0;  // page 0's texels
};
std::optional<SparseMaps> sparseMaps(const LayerStack& joined, const SparseDepth& sparse, bool block_maps);

// Block maps (--textures bc, astc) paged, from a SparseDepth made with map_page kBlockPage: each map's pool as
// a compressed 2D array holds it (map_pool.layers x 2 slices of side / 4 x side / 4 blocks; slice 2 L + c is
// layer c of the map pages in pool slice L), every stored page its tile's 3 x 3 blocks copied from level 0
// of its axis's map, page 0 and the unused rest the block that every region without a page holds. The
// encoders fit a block only to its texels that hold a boundary and code a block without any as one fixed
// block (BC: zeros; ASTC: its code for black), and a region goes without a page only where none of its
// texels holds a boundary, so a read through the pages decodes to what the whole map decodes to. None where
// such a region holds some other block (a renderer then keeps the maps whole), or the atlas has no block
// maps (or PNG ones beside them). `normal` or `albedo` is empty where the atlas has no such map.
struct BlockPools {
    std::vector<uint8_t> normal, albedo;
};
struct Atlas;
std::optional<BlockPools> blockMapPools(const Atlas& atlas, const SparseDepth& s, const glm::ivec3& base);

// Whether and how the normals and albedo of `atlas` are paged (the one decision, the manifest's sparse_maps at
// the bake and the preview's at load): where the pages take less GPU memory than the whole maps
// (pagedMapsSave) and sparseMaps (PNG maps) or blockMapPools (block maps, whose pools it returns) allows;
// none otherwise. `s` is sparseDepth's for `joined` with kBlockPage for block maps.
struct PagedMaps {
    SparseMaps values;                // PNG maps: what page 0 holds
    std::optional<BlockPools> blocks;  // block maps: their pools
};
std::optional<PagedMaps> pagedMaps(const Atlas& atlas, const LayerStack& joined, const SparseDepth& s, const glm::ivec3& base);

// Page p's place in the pool as the table stores it: column | row << 8 | pool slice << 16 (the shader takes
// them apart with shifts: integer division made llvmpipe's frame 30 % slower). Page 0's is 0.
uint32_t pageEntry(const SparsePool& pool, uint64_t p);

// Calls f(pool_layer, pool_x, pool_y, slice, atlas_x, atlas_y) for every texel of every stored page (the
// depth's, or with `maps` the maps', `slice` then a map slice): its texel (i, j) is the slice's texel (8 tx + i, 8 ty + j), clamped to
// the atlas. Page 0 is no tile's: it stands for every tile without one (where nothing of the slice is
// present) and holds what the maps hold there.
template <class F>
void forEachPageTexel(const LayerStack& joined, const SparseDepth& s, F f, bool maps = false) {
    for (int slice = 0; slice < (maps ? s.map_slices : s.slices); ++slice) {
        const size_t j = size_t(slice);
        const std::vector<uint32_t>& table = maps ? s.map_table : s.table;
        for (int ty = 0; ty < s.tiles_y; ++ty)
            for (int tx = 0; tx < s.tiles_x; ++tx) {
                const uint32_t e = table[(j * size_t(s.tiles_y) + size_t(ty)) * size_t(s.tiles_x) + size_t(tx)];
                if (!e) continue;
                const int col = int(e & 255u), row = int((e >> 8) & 255u), layer = int(e >> 16);
                const int page = maps ? s.map_page : kSparsePage;
                for (int y = 0; y < page; ++y)
                    for (int x = 0; x < page; ++x)
                        f(layer, col * page + x, row * page + y, slice,
                          std::min(tx * kSparseTile + x, joined.width - 1), std::min(ty * kSparseTile + y, joined.height - 1));
            }
    }
}

// The whole slices (slices[k], each an axis's first) as the preview uploads them, two channels a texel: the
// slice's layers 0 and 1 where the texel has no layer 2, else (one, zero), the mark that its layers are in
// the slice's page. pack(depth) is the stored value; one = pack(1), zero = pack(0).
template <class T, class Pack>
std::vector<T> wholePairs(const LayerStack& joined, const std::vector<int>& slices, Pack pack) {
    const size_t plane = size_t(joined.width) * size_t(joined.height);
    std::vector<T> texels(plane * slices.size() * 2, pack(1.0f));
    for (size_t k = 0; k < slices.size(); ++k)
        for (size_t i = 0; i < plane; ++i) {
            auto at = [&](int c) {
                const int l = 4 * slices[k] + c;
                return l < joined.layers ? joined.depth[size_t(l) * plane + i] : 1.0f;
            };
            T* out = texels.data() + (k * plane + i) * 2;
            const bool more = at(2) < 1.0f;
            out[0] = pack(more ? 1.0f : at(0));
            out[1] = pack(more ? 0.0f : at(1));
        }
    return texels;
}
// The depth pool: RGBA = the slice's four layers, as `pack` turns a depth into the stored value; `fill`
// (the sentinel) elsewhere, page 0 included.
template <class T, class Pack>
std::vector<T> sparsePoolTexels(const LayerStack& joined, const SparseDepth& s, Pack pack, T fill) {
    const size_t side = size_t(s.pool.side), plane = size_t(joined.width) * size_t(joined.height);
    std::vector<T> texels(side * side * size_t(s.pool.layers) * 4, fill);
    forEachPageTexel(joined, s, [&](int layer, int px, int py, int slice, int ax, int ay) {
        const size_t out = ((size_t(layer) * side + size_t(py)) * side + size_t(px)) * 4;
        for (int c = 0; c < 4; ++c) {
            const int l = 4 * slice + c;
            texels[out + size_t(c)] = l < joined.layers ? pack(joined.depth[size_t(l) * plane + size_t(ay) * size_t(joined.width) + size_t(ax)]) : fill;
        }
    });
    return texels;
}

// A per-layer map's pool (normals, albedo: one T a texel and layer): pool slice 2 L + c holds layer c of
// the map slice of the map pages in map pool slice L, value(layer, atlas texel index) as the dense texture
// holds it; `empty` elsewhere, page 0 included (what the dense texture holds where a layer is absent).
template <class T, class Value>
std::vector<T> sparseLayerTexels(const LayerStack& joined, const SparseDepth& s, Value value, T empty) {
    const size_t side = size_t(s.map_pool.side);
    constexpr size_t n = kMapPageLayers;
    std::vector<T> texels(side * side * size_t(s.map_pool.layers) * n, empty);
    forEachPageTexel(joined, s, [&](int layer, int px, int py, int slice, int ax, int ay) {
        for (size_t c = 0; c < n; ++c) {
            const int l = int(n) * slice + int(c);
            if (l < joined.layers)
                texels[((size_t(layer) * n + c) * side + size_t(py)) * side + size_t(px)] =
                    value(l, size_t(ay) * size_t(joined.width) + size_t(ax));
        }
    }, true);
    return texels;
}

}  // namespace libbake
