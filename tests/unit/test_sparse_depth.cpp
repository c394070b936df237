// Sparse depth (libbake/sparse_depth.h): the pages hold exactly the dense slices' texels, a tile without a
// page holds nothing but the sentinel, and every read the shader makes (the nearest texel, a bilinear
// footprint) lies in the page of the tile it looks up; the pool's shape and bytes.gpu's depth figure.
#include <gtest/gtest.h>

#include <random>

#include "libbake/gpu_bytes.h"
#include "libbake/ktx2.h"
#include "libbake/sparse_depth.h"

using namespace libbake;

namespace {

// A joined stack of `axes` axes with `layers` each (bases at multiples of 4), `width` x `height`: every
// texel's boundaries increasing from 0, most texels few, one in `rare` up to `layers`, unused layers 1.
LayerStack randomStack(int width, int height, int axes, int layers, glm::ivec3& base, unsigned seed, unsigned rare = 40) {
    LayerStack st;
    st.width = width, st.height = height, st.resolution = width;
    int total = 0;
    for (int k = 0; k < axes; ++k) {
        base[k] = k ? (total + 3) / 4 * 4 : 0;
        total = base[k] + layers;
    }
    st.layers = total;
    const size_t plane = size_t(width) * size_t(height);
    st.depth.assign(plane * size_t(total), 1.0f);
    std::mt19937 rng(seed);
    for (int k = 0; k < axes; ++k)
        for (size_t i = 0; i < plane; ++i) {
            // 0-2 boundaries mostly; one texel in `rare` has up to `layers`.
            const int n = rng() % rare == 0 ? int(rng() % unsigned(layers + 1)) : int(rng() % 3);
            float d = 0.0f;
            for (int l = 0; l < n; ++l) {
                d += 0.5f / float(layers) * (0.2f + float(rng() % 100) / 100.0f);
                st.depth[size_t(base[k] + l) * plane + i] = d;
            }
        }
    return st;
}

// Whether stored page p of `pool` holds something: holds(pool slice, x, y) for some texel of its page.
template <class Holds>
bool pageHolds(const SparsePool& pool, uint64_t p, Holds holds) {
    const uint32_t e = pageEntry(pool, p);
    const size_t col = e & 255u, row = (e >> 8) & 255u, layer = e >> 16;
    for (int y = 0; y < pool.page; ++y)
        for (int x = 0; x < pool.page; ++x)
            if (holds(layer, col * size_t(pool.page) + size_t(x), row * size_t(pool.page) + size_t(y))) return true;
    return false;
}

// The maps' pages of `s` for `st` (PagesHoldExactlyTheDenseTexels); map_reads: the reads checked.
void expectMapPagesHoldTheLayers(const LayerStack& st, const SparseDepth& s, uint64_t& map_reads) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    // The maps' pages, every pair of layers' (kMapPageLayers): each read of every layer (the nearest texel,
    // a bilinear footprint) through the table's layer l / 2, G, and the map pool equals the dense layer's;
    // page 0 holds the absent value. The table's R in layer 2 s is slice s's depth page, 0 in odd layers.
    std::vector<uint32_t> value(st.depth.size());
    for (size_t i = 0; i < value.size(); ++i) value[i] = st.depth[i] < 1.0f ? uint32_t(st.depth[i] * 1e6f) + 7u : 3u;
    const std::vector<uint32_t> maps = sparseLayerTexels<uint32_t>(st, s, [&](int l, size_t i) { return value[size_t(l) * plane + i]; }, 3u);
    const int ms = s.map_pool.side;
    ASSERT_EQ(s.map_slices, (st.layers + 1) / 2);
    ASSERT_EQ(maps.size(), size_t(ms) * size_t(ms) * size_t(s.map_pool.layers) * 2);
    const std::vector<uint32_t> tiles = s.tileTexels(true);
    ASSERT_EQ(s.tableLayers(true), s.map_slices);
    ASSERT_EQ(tiles.size(), size_t(s.map_slices) * size_t(s.tiles_x * s.tiles_y) * 2);
    const std::vector<uint32_t> plain = s.tileTexels(false);  // without paged maps: a layer per slice
    ASSERT_EQ(plain.size(), size_t(s.slices) * size_t(s.tiles_x * s.tiles_y));
    map_reads = 0;
    for (int slice = 0; slice < s.slices; ++slice)
        for (int qy = 2; qy <= 2 * st.height - 1; ++qy)
            for (int qx = 2; qx <= 2 * st.width - 1; ++qx) {
                const float x = float(qx) / 2.0f, y = float(qy) / 2.0f;
                const int tx = int(std::floor(x - 0.5f)) / kSparseTile, ty = int(std::floor(y - 0.5f)) / kSparseTile;
                const size_t n = size_t(s.tiles_x * s.tiles_y), i = size_t(ty) * size_t(s.tiles_x) + size_t(tx);
                auto texel = [&](int layer) { return (size_t(layer) * n + i) * 2; };
                EXPECT_EQ(plain[size_t(slice) * n + i], tiles[texel(2 * slice)]);
                if (2 * slice + 1 < s.map_slices) EXPECT_EQ(tiles[texel(2 * slice + 1)], 0u);
                EXPECT_EQ(tiles[texel(2 * slice)], s.table[size_t(slice) * n + i]);
                const int ax[] = {int(std::floor(x)), int(std::floor(x - 0.5f)), int(std::floor(x - 0.5f)) + 1};
                const int ay[] = {int(std::floor(y)), int(std::floor(y - 0.5f)), int(std::floor(y - 0.5f)) + 1};
                for (int a = 0; a < 3; ++a)
                    for (int b = 0; b < 3; ++b) {
                        const int lx = ax[a] - tx * kSparseTile, ly = ay[b] - ty * kSparseTile;
                        const int cx = std::min(ax[a], st.width - 1), cy = std::min(ay[b], st.height - 1);
                        for (int c = 0; c < 4; ++c) {
                            const int m = (4 * slice + c) / 2;
                            const uint32_t e = m < s.map_slices ? tiles[texel(m) + 1] : 0u;
                            const size_t col = e & 255u, row = (e >> 8) & 255u, layer = e >> 16;
                            const int l = 4 * slice + c;
                            const uint32_t want = l < st.layers ? value[size_t(l) * plane + size_t(cy) * size_t(st.width) + size_t(cx)] : 3u;
                            const uint32_t got = maps[((size_t(2 * layer + size_t(c & 1)) * size_t(ms) + row * kSparsePage + size_t(ly)) * size_t(ms) +
                                                       col * kSparsePage + size_t(lx))];
                            ASSERT_EQ(got, want) << "map, slice " << slice << " at " << x << ", " << y << (e ? " (page)" : " (page 0)");
                            ++map_reads;
                        }
                    }
            }
    // Later slices' first map pages are the depth's tiles; the first slices and the later pairs add theirs.
    EXPECT_GT(s.map_pages, s.pages);
    EXPECT_LT(s.map_pages, uint64_t(s.map_slices * s.tiles_x * s.tiles_y));
    // A map page is stored only where its pair holds a layer: page p holds a texel of its pair's first
    // layer (its value not the absent one), in one of its two pool slices.
    for (uint64_t p = 1; p <= s.map_pages; ++p)
        EXPECT_TRUE(pageHolds(s.map_pool, p, [&](size_t layer, size_t x, size_t y) {
            return maps[((2 * layer) * size_t(ms) + y) * size_t(ms) + x] != 3u;
        })) << "map page " << p;
}

}  // namespace

TEST(SparseDepth, PagesHoldExactlyTheDenseTexels) {
    // Stacks where one texel in 200 has more than two boundaries (about 0.5 % of those with any: each axis's
    // first slice kept whole as its pair, SparseDepth::pairs) and one in 10 (about 12 %: kept whole).
    for (const glm::ivec4 shape : {glm::ivec4(64, 64, 3, 200), glm::ivec4(37, 29, 1, 200), glm::ivec4(90, 45, 2, 200),
                                   glm::ivec4(64, 64, 3, 10), glm::ivec4(37, 29, 1, 10)}) {
        glm::ivec3 base(0);
        const LayerStack st = randomStack(shape.x, shape.y, shape.z, 10, base, unsigned(shape.x), unsigned(shape.w));
        const SparseDepth s = sparseDepth(st, shape.z, base);
        EXPECT_EQ(s.pairs, shape.w == 200) << shape.w;
        ASSERT_EQ(s.slices, (st.layers + 3) / 4);
        ASSERT_EQ(s.dense, shape.z);
        ASSERT_EQ(s.sparse, s.slices - shape.z);
        ASSERT_GT(s.pages, 0u);
        const std::vector<float> pool = sparsePoolTexels<float>(st, s, [](float d) { return d; }, 1.0f);
        const size_t plane = size_t(st.width) * size_t(st.height);
        const int pw = s.pool.width(), ph = s.pool.height();
        uint64_t read = 0;
        for (int slice = 0; slice < s.slices; ++slice) {
            const bool whole = s.code[size_t(slice)] >= 0;
            const size_t tiles = size_t(s.tiles_x) * size_t(s.tiles_y);
            if (whole) {
                EXPECT_EQ(base[s.code[size_t(slice)]], 4 * slice) << "a whole slice is its axis's first";
                if (!s.pairs) {
                    EXPECT_EQ(std::count(s.table.begin() + std::ptrdiff_t(size_t(slice) * tiles),
                                         s.table.begin() + std::ptrdiff_t(size_t(slice + 1) * tiles), 0u),
                              std::ptrdiff_t(tiles)) << "four layers whole: no pages";
                    continue;
                }
            }
            const int j = slice;
            // Every sample position the shader may be asked for, on a quarter-texel grid: texel centres from
            // 0.5 to size - 0.5 (atlasUv clamps to them).
            for (int qy = 2; qy <= 4 * st.height - 2; ++qy)
                for (int qx = 2; qx <= 4 * st.width - 2; ++qx) {
                    const float x = float(qx) / 4.0f, y = float(qy) / 4.0f;
                    const int tx = int(std::floor(x - 0.5f)) / kSparseTile, ty = int(std::floor(y - 0.5f)) / kSparseTile;
                    const uint32_t e = s.table[(size_t(j) * size_t(s.tiles_y) + size_t(ty)) * size_t(s.tiles_x) + size_t(tx)];
                    // The texels a read touches: the nearest one, and the bilinear footprint.
                    const int ax[] = {int(std::floor(x)), int(std::floor(x - 0.5f)), int(std::floor(x - 0.5f)) + 1};
                    const int ay[] = {int(std::floor(y)), int(std::floor(y - 0.5f)), int(std::floor(y - 0.5f)) + 1};
                    for (int a = 0; a < 3; ++a)
                        for (int b = 0; b < 3; ++b) {
                            const int lx = ax[a] - tx * kSparseTile, ly = ay[b] - ty * kSparseTile;
                            ASSERT_TRUE(lx >= 0 && lx < kSparsePage && ly >= 0 && ly < kSparsePage) << x << ", " << y;
                            const int cx = std::min(ax[a], st.width - 1), cy = std::min(ay[b], st.height - 1);
                            for (int c = 0; c < 4; ++c) {
                                const int l = 4 * slice + c;
                                const float want = l < st.layers ? st.depth[size_t(l) * plane + size_t(cy) * size_t(st.width) + size_t(cx)] : 1.0f;
                                if (whole && !e) {  // the texel reads its pair: it has no layer 2
                                    if (c == 2) ASSERT_EQ(want, 1.0f) << "a texel with more than its pair has a page";
                                    continue;
                                }
                                float got = 1.0f;
                                if (e) {
                                    const size_t col = e & 255u, row = (e >> 8) & 255u, layer = e >> 16;
                                    got = pool[((layer * size_t(ph) + row * kSparsePage + size_t(ly)) * size_t(pw) +
                                                col * kSparsePage + size_t(lx)) * 4 + size_t(c)];
                                }
                                ASSERT_EQ(got, want) << "slice " << slice << " at " << x << ", " << y << (e ? " (page)" : " (no page)");
                                ++read;
                            }
                        }
                }
        }
        // Pages are stored only where they hold something: every page has a texel below the sentinel.
        for (uint64_t p = 1; p <= s.pages; ++p)
            EXPECT_TRUE(pageHolds(s.pool, p, [&](size_t layer, size_t x, size_t y) {
                return pool[((layer * size_t(ph) + y) * size_t(pw) + x) * 4] < 1.0f;
            })) << "page " << p;
        uint64_t map_reads = 0;
        expectMapPagesHoldTheLayers(st, s, map_reads);
        std::printf("%d x %d, %d axes: %d sparse slices, %llu pages of %d tiles, %llu map pages; %llu + %llu reads checked\n",
                    st.width, st.height, shape.z, s.sparse, (unsigned long long)s.pages, s.slices * s.tiles_x * s.tiles_y,
                    (unsigned long long)s.map_pages, (unsigned long long)read, (unsigned long long)map_reads);
        EXPECT_LT(s.pages, uint64_t(s.slices * s.tiles_x * s.tiles_y));
    }
}

TEST(SparseDepth, WholePairsMarkTheTexelsWithMore) {
    // wholePairs: a texel's layers 0-1 where it has no layer 2, else (1, 0), which no texel's pair can be
    // (layers increase, and an absent layer 0 has every layer absent).
    for (const glm::ivec2 shape : {glm::ivec2(3, 10), glm::ivec2(1, 200)}) {
        glm::ivec3 base(0);
        const LayerStack st = randomStack(41, 23, shape.x, 10, base, 7u, unsigned(shape.y));
        std::vector<int> first;
        for (int k = 0; k < shape.x; ++k) first.push_back(base[k] / 4);
        const std::vector<float> pairs = wholePairs<float>(st, first, [](float d) { return d; });
        const size_t n = size_t(st.width) * size_t(st.height);
        size_t marked = 0;
        for (size_t k = 0; k < first.size(); ++k)
            for (size_t i = 0; i < n; ++i) {
                const float* d = st.depth.data() + size_t(4 * first[k]) * n + i;
                const bool more = d[2 * n] < 1.0f;
                marked += more;
                ASSERT_EQ(pairs[(k * n + i) * 2], more ? 1.0f : d[0]);
                ASSERT_EQ(pairs[(k * n + i) * 2 + 1], more ? 0.0f : d[n]);
                ASSERT_TRUE(more || d[0] <= d[n]) << "a pair the mark could be taken for";
            }
        EXPECT_GT(marked, 0u);
    }
}

TEST(SparseDepth, PoolShapeAndBytes) {
    // The pool: a power-of-two side holding side / 9 pages a row, from 16 (1 page a side) to 2048 (227),
    // the side whose slices hold the pages in the fewest texels, in at most 64 slices.
    EXPECT_EQ(sparsePool(0).layers, 0);
    const SparsePool one = sparsePool(1), some = sparsePool(125), many = sparsePool(60000), most = sparsePool(4000000);
    EXPECT_EQ(one.side, 16);
    EXPECT_EQ(one.cols * one.rows * one.layers, 1);
    EXPECT_EQ(some.side, 64);  // 3 x 49 pages in 3 x 64^2 texels (128: 196 pages in 128^2, 1.3 x the texels)
    EXPECT_EQ(some.cols, 7);
    EXPECT_EQ(some.layers, 3);
    EXPECT_EQ(many.side, 1024);  // 5 x 12769 pages (2048: 2 x 51529 in 1.6 x the texels; 256: 77 slices)
    EXPECT_EQ(many.cols, 113);
    EXPECT_EQ(many.layers, 5);
    EXPECT_EQ(most.side, 2048);  // beyond 64 slices at every side: 2048, 78 slices
    EXPECT_EQ(most.layers, 78);
    // bytes.gpu's depth: each axis's first slice whole, the pool and the table; -1 pages: all whole.
    const std::vector<int> layers = {6, 8, 8};
    const GpuBytes dense = gpuBytes(512, 512, 512, 1, layers, DepthFormat::U16, false, false);
    const GpuBytes sparse = gpuBytes(512, 512, 512, 1, layers, DepthFormat::U16, false, false, 0, 0, 125);
    EXPECT_EQ(dense.depth, 512ull * 512 * 6 * 8);
    // The table: a 4-byte texel per tile and slice of the stack (6 of them); with paged maps 8 bytes per tile
    // and pair of layers (12: the joined stack's 24 layers).
    EXPECT_EQ(sparse.depth, 512ull * 512 * 3 * 8 + 64ull * 64 * 3 * 8 + 64ull * 64 * 6 * 4);
    // With whole pairs (SparseDepth::pairs) the first slices take two channels, 4 bytes a texel.
    const GpuBytes pairs = gpuBytes(512, 512, 512, 1, layers, DepthFormat::U16, false, false, 0, 0, 125, false, -1, {}, 2);
    EXPECT_EQ(pairs.depth, 512ull * 512 * 3 * 4 + 64ull * 64 * 3 * 8 + 64ull * 64 * 6 * 4);
    // Read from the pyramid (firstSliceInPyramid, whole_depth_layers 0): the pages and the table alone; with at
    // most four layers (no sparse slices), nothing.
    const GpuBytes none = gpuBytes(512, 512, 512, 1, {6}, DepthFormat::U16, false, false, 0, 0, 125, false, -1, {}, 0);
    EXPECT_EQ(none.depth, 64ull * 64 * 3 * 8 + 64ull * 64 * 2 * 4);
    EXPECT_EQ(gpuBytes(512, 512, 512, 1, {4}, DepthFormat::U16, false, false, 0, 0, 0, false, -1, {}, 0).depth, 0u);
    EXPECT_EQ(gpuBytes(512, 512, 512, 1, {4}, DepthFormat::U16, false, false, 0, 0, -1, false, -1, {}, 0).depth,
              512ull * 512 * 8);  // --layer-storage dense keeps it
    // The rule: one axis, unorm depth, at most four layers or pairs.
    EXPECT_TRUE(firstSliceInPyramid(1, 4, DepthFormat::U16, false));
    EXPECT_TRUE(firstSliceInPyramid(1, 3, DepthFormat::U8, false));
    EXPECT_TRUE(firstSliceInPyramid(1, 6, DepthFormat::U16, true));
    EXPECT_FALSE(firstSliceInPyramid(1, 6, DepthFormat::U16, false));  // layer 3 of a texel with more is not in it
    EXPECT_FALSE(firstSliceInPyramid(1, 4, DepthFormat::F32, false));  // 16 bits do not hold a float's
    EXPECT_FALSE(firstSliceInPyramid(3, 4, DepthFormat::U16, false));  // the smooth filter's pyramid
    EXPECT_EQ(wholeDepthLayers(3, 12, DepthFormat::U16, true), 2);
    EXPECT_EQ(wholeDepthLayers(3, 12, DepthFormat::U16, false), 4);
    // Paged maps: the map pool's pages (2 layers each, 4 bytes a texel) and nothing whole, no mips; counted
    // whole where the map pages are not known (-1).
    const GpuBytes paged = gpuBytes(512, 512, 512, 1, layers, DepthFormat::U16, true, true, 0, 0, 125, true, 5000);
    EXPECT_EQ(paged.depth, 512ull * 512 * 3 * 8 + 64ull * 64 * 3 * 8 + 64ull * 64 * 12 * 8);
    EXPECT_EQ(sparsePool(5001).side, 128);  // 26 x 196 pages
    EXPECT_EQ(sparsePool(5001).layers, 26);
    EXPECT_EQ(paged.normal, 128ull * 128 * 26 * 2 * 4);
    EXPECT_EQ(paged.albedo, paged.normal);
    const GpuBytes unknown = gpuBytes(512, 512, 512, 1, layers, DepthFormat::U16, true, true, 0, 0, 125, true, -1);
    EXPECT_EQ(unknown.normal, gpuBytes(512, 512, 512, 1, layers, DepthFormat::U16, true, true).normal);
    // Four layers or fewer per axis: nothing beyond the first slices, the same bytes.
    const std::vector<int> few = {4, 2};
    EXPECT_EQ(gpuBytes(100, 100, 100, 1, few, DepthFormat::F32, false, false, 0, 0, 0).depth,
              gpuBytes(100, 100, 100, 1, few, DepthFormat::F32, false, false).depth);
}

TEST(SparseDepth, BlockMapPagesHoldWholeBlocks) {
    // Block maps' pages (kBlockPage: 12 x 12 texels, 3 x 3 blocks): a tile has one where some texel of the
    // tile or of the next tile's first four columns and rows holds a layer of the slice, so every block a
    // read through a page touches lies whole in it; without one, none of those texels holds a layer (their
    // blocks are the encoder's fixed empty block). The depth's pages do not change with the maps'.
    for (const glm::ivec3 shape : {glm::ivec3(64, 64, 3), glm::ivec3(37, 29, 1), glm::ivec3(90, 45, 2)}) {
        glm::ivec3 base(0);
        const LayerStack st = randomStack(shape.x, shape.y, shape.z, 10, base, unsigned(shape.y));
        const SparseDepth png = sparseDepth(st, shape.z, base), blocks = sparseDepth(st, shape.z, base, kBlockPage);
        EXPECT_EQ(blocks.map_page, kBlockPage);
        EXPECT_EQ(blocks.table, png.table) << "the depth's pages";
        EXPECT_EQ(blocks.pages, png.pages);
        EXPECT_GE(blocks.map_pages, png.map_pages);
        EXPECT_EQ(blocks.map_pool.page, kBlockPage);
        EXPECT_EQ(blocks.map_pool.cols, blocks.map_pool.side / kBlockPage);
        EXPECT_EQ(blocks.map_pool.side % 4, 0) << "whole blocks";
        EXPECT_GE(uint64_t(blocks.map_pool.cols) * uint64_t(blocks.map_pool.rows) * uint64_t(blocks.map_pool.layers),
                  blocks.map_pages + 1);
        const size_t plane = size_t(st.width) * size_t(st.height), tiles = size_t(blocks.tiles_x) * size_t(blocks.tiles_y);
        ASSERT_EQ(blocks.map_slices, png.map_slices);
        for (int slice = 0; slice < blocks.map_slices; ++slice)
            for (int ty = 0; ty < blocks.tiles_y; ++ty)
                for (int tx = 0; tx < blocks.tiles_x; ++tx) {
                    bool holds = false;
                    for (int y = ty * kSparseTile; y < std::min(st.height, ty * kSparseTile + kBlockPage); ++y)
                        for (int x = tx * kSparseTile; x < std::min(st.width, tx * kSparseTile + kBlockPage); ++x)
                            holds |= st.depth[size_t(2 * slice) * plane + size_t(y) * size_t(st.width) + size_t(x)] < 1.0f;
                    const size_t t = size_t(slice) * tiles + size_t(ty) * size_t(blocks.tiles_x) + size_t(tx);
                    EXPECT_EQ(blocks.map_table[t] != 0, holds) << "map slice " << slice << ", tile " << tx << ", " << ty;
                    if (png.map_table[t]) {
                        EXPECT_NE(blocks.map_table[t], 0u) << "a PNG page's texels lie in the block page";
                    }
                }
    }
    // bytes.gpu counts a paged block map on its blocks: BC5 a byte a texel, BC1 half a byte, in 12 x 12 pages
    // of 2 layers.
    const std::vector<int> layers = {10};
    const GpuBytes bc = gpuBytes(64, 64, 64, 1, layers, DepthFormat::U16, true, true, uint32_t(VkFormat::BC5_UNORM_BLOCK),
                                 uint32_t(VkFormat::BC1_RGBA_SRGB_BLOCK), 5, true, 30);
    const SparsePool pool = sparsePool(31, kBlockPage);
    EXPECT_EQ(bc.normal, uint64_t(pool.side) * uint64_t(pool.side) * uint64_t(pool.layers) * 2);
    EXPECT_EQ(bc.albedo, bc.normal / 2);
}
