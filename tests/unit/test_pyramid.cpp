// The data the hierarchical march walks: the occupancy pyramid and the multi-axis union grid must bound
// every column's solid (no GL).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "libbake/bake.h"
#include "libbake/layer_filters.h"
#include "libbake/bake_options.h"
#include "analytic.h"
#include <functional>

using namespace libbake;

namespace {


// A stack of `w` x `h` columns of up to 4 layers from a list per column (the rest the sentinel).
LayerStack stackOf(int w, int h, const std::vector<std::vector<float>>& columns) {
    LayerStack st;
    st.resolution = w;
    st.width = w;
    st.height = h;
    st.layers = 4;
    st.depth.assign(size_t(4 * w * h), 1.0f);
    for (size_t i = 0; i < columns.size(); ++i)
        for (size_t l = 0; l < columns[i].size(); ++l) st.depth[l * size_t(w * h) + i] = columns[i][l];
    return st;
}

bool meets(const std::array<uint16_t, 4>& r, float lo, float hi) {
    return (r[0] / 65535.0f <= hi && lo <= r[1] / 65535.0f) || (r[2] / 65535.0f <= hi && lo <= r[3] / 65535.0f);
}

}  // namespace

TEST(LayerFilters, OccupancyPyramidBoundsEveryColumnsSolid) {
    // 3 x 2 columns: empty; one layer (solid to the top); two; three; four with a gap; a layer just below
    // the sentinel; a third row empty (the stack covers the 3 x 3 tile, as an atlas's does). Level 0 is
    // the shape an older bake stored for a 3-wide tile, 4 wide (the next power of two), the rest empty; the
    // shape bakes store now (3 wide, one level) holds the same columns.
    const LayerStack st = stackOf(3, 3, {{}, {0.25f}, {0.1f, 0.3f}, {0.2f, 0.4f, 0.6f}, {0.1f, 0.2f, 0.7f, 0.9f},
                                         {0.5f, 65534.0f / 65535.0f}});
    AtlasLayout layout;
    layout.tile = 3;
    const OccupancyPyramid own = occupancyPyramid(st, layout, 0, 4, PyramidReach::Own, nullptr, pyramidShape(3, true));
    ASSERT_EQ(own.size, 4);
    ASSERT_EQ(own.levels, 3);
    const OccupancyPyramid exact = occupancyPyramid(st, layout, 0, 4, PyramidReach::Own);
    ASSERT_EQ(exact.size, 3);
    ASSERT_EQ(exact.levels, 1);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) EXPECT_EQ(exact.data[0][size_t(y * 3 + x)], own.data[0][size_t(y * 4 + x)]) << x << "," << y;
    auto at = [&](const OccupancyPyramid& p, int level, int x, int y) {
        const size_t side = size_t(p.size >> level);
        return p.data[size_t(level)][size_t(y) * side + size_t(x)];
    };
    using R = std::array<uint16_t, 4>;
    EXPECT_EQ(at(own, 0, 0, 0), (R{65535, 0, 65535, 0}));            // empty
    EXPECT_EQ(at(own, 0, 1, 0), (R{16383, 65535, 65535, 0}));        // 0.25 to the top (floor(0.25 * 65535))
    EXPECT_TRUE(meets(at(own, 0, 2, 0), 0.1f, 0.1f) && meets(at(own, 0, 2, 0), 0.3f, 0.3f));
    EXPECT_FALSE(meets(at(own, 0, 2, 0), 0.31f, 0.9f));
    EXPECT_TRUE(meets(at(own, 0, 0, 1), 0.95f, 0.99f));             // three layers: the last interval is open
    EXPECT_FALSE(meets(at(own, 0, 0, 1), 0.45f, 0.55f));            // the gap between 0.4 and 0.6 stays empty
    EXPECT_FALSE(meets(at(own, 0, 1, 1), 0.25f, 0.65f));            // and between 0.2 and 0.7
    EXPECT_TRUE(meets(at(own, 0, 1, 1), 0.85f, 0.85f));
    EXPECT_EQ(at(own, 0, 2, 1)[1], 65534);                          // a layer next to the sentinel, exact
    EXPECT_EQ(at(own, 0, 3, 0), (R{65535, 0, 65535, 0}));            // padding
    // Each level above bounds its four children.
    for (int level = 1; level < own.levels; ++level)
        for (int y = 0; y < own.size >> level; ++y)
            for (int x = 0; x < own.size >> level; ++x)
                for (int c = 0; c < 4; ++c) {
                    const R p = at(own, level, x, y), ch = at(own, level - 1, 2 * x + (c & 1), 2 * y + (c >> 1));
                    EXPECT_LE(p[0], ch[0]);
                    EXPECT_GE(p[1], ch[1]);
                    EXPECT_LE(p[2], ch[2]);
                    EXPECT_GE(p[3], ch[3]);
                }
    // Smooth: these footprints disagree (layers present in some texels and not others), so the filter reads
    // each column's own texel and the ranges are the nearest texel's.
    const OccupancyPyramid smooth = occupancyPyramid(st, layout, 0, 4, PyramidReach::Smooth);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) EXPECT_EQ(at(smooth, 0, x, y), at(own, 0, x, y)) << x << ", " << y;
    // Bilinear blends with the sentinel where neighbours disagree: the empty column may hold anything above
    // its neighbours' lowest layer.
    const OccupancyPyramid bilinear = occupancyPyramid(st, layout, 0, 4, PyramidReach::Bilinear);
    EXPECT_TRUE(meets(at(bilinear, 0, 0, 0), 0.8f, 0.8f));
}

// The smooth filter as the shader reads a slice (impostor_sampling.glsl): at texel coordinate p of the tile
// (clamped to the texel centres), the 2 x 2 footprint from floor(p - 0.5), blended with weights
// fract(p - 0.5) (rounded to `weight_bits` bits, as a GPU's filter rounds them; 0: exact) where the mask
// says it agrees on the slice, else the nearest texel's layers.
std::vector<float> smoothRead(const LayerStack& st, const std::vector<uint16_t>& mask, int tile, double px, double py,
                              int weight_bits) {
    px = std::clamp(px, 0.5, tile - 0.5);
    py = std::clamp(py, 0.5, tile - 0.5);
    const int ix = int(std::floor(px - 0.5)), iy = int(std::floor(py - 0.5));
    double fx = px - 0.5 - ix, fy = py - 0.5 - iy;
    if (weight_bits > 0) {
        const double q = double(1 << weight_bits);
        fx = std::round(fx * q) / q;
        fy = std::round(fy * q) / q;
    }
    const int nx = std::min(int(std::floor(px)), tile - 1), ny = std::min(int(std::floor(py)), tile - 1);
    std::vector<float> out(size_t(st.layers));
    for (int l = 0; l < st.layers; ++l) {
        auto d = [&](int x, int y) { return st.depth[st.index(l, std::min(x, st.width - 1), std::min(y, st.height - 1))]; };
        if (mask[size_t(iy) * size_t(st.width) + size_t(ix)] >> (l / 4) & 1)
            out[size_t(l)] = float((1 - fx) * (1 - fy) * d(ix, iy) + fx * (1 - fy) * d(ix + 1, iy) +
                                   (1 - fx) * fy * d(ix, iy + 1) + fx * fy * d(ix + 1, iy + 1));
        else
            out[size_t(l)] = d(nx, ny);
    }
    return out;
}

TEST(LayerFilters, SmoothReachBoundsWhatTheSmoothFilterReads) {
    // A smooth slope: every column two layers, the entry rising 0.04 a texel along x and 0.01 along y, the
    // exit flat; resolution 64 so that the footprints agree (within 32 texels, no interval under 1.5).
    const int n = 4;
    std::vector<std::vector<float>> columns(size_t(n * n));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) columns[size_t(y * n + x)] = {0.2f + 0.04f * float(x) + 0.01f * float(y), 0.6f};
    LayerStack st = stackOf(n, n, columns);
    st.resolution = 64;
    AtlasLayout layout;
    layout.tile = n;
    const OccupancyPyramid smooth = occupancyPyramid(st, layout, 0, 4, PyramidReach::Smooth);
    auto at0 = [&](int x, int y) { return smooth.data[0][size_t(y) * size_t(smooth.size) + size_t(x)]; };
    // Column (1, 1): entry 0.25. A read inside its texel blends at most half-way (plus the weights' rounding
    // allowance) towards its neighbours: down to 0.25 - 0.53125 * (0.04 + 0.01) = 0.2234 or so, never to the
    // neighbour's 0.2 itself (the reach of the eight neighbours' whole ranges went there).
    EXPECT_TRUE(meets(at0(1, 1), 0.224f, 0.226f));
    EXPECT_FALSE(meets(at0(1, 1), 0.20f, 0.222f));
    // The gap above the exit stays empty.
    EXPECT_FALSE(meets(at0(1, 1), 0.61f, 0.99f));

    // Conservative: on a stack with agreeing and disagreeing footprints (some columns empty, some with four
    // layers), every layer the filter reads anywhere inside a column's texel lies in that column's ranges,
    // with exact weights and with 8-bit ones.
    std::vector<std::vector<float>> mixed(size_t(n * n));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const float b = 0.1f + 0.05f * float((x * 7 + y * 3) % 5);
            if ((x + 2 * y) % 7 == 3) continue;  // empty: its footprints disagree
            mixed[size_t(y * n + x)] = (x + y) % 3 == 0 ? std::vector<float>{b, b + 0.2f, b + 0.4f, b + 0.6f}
                                                        : std::vector<float>{b, b + 0.3f};
        }
    LayerStack ms = stackOf(n, n, mixed);
    ms.resolution = 64;
    const std::vector<uint16_t> mask = smoothFootprints(ms);
    const OccupancyPyramid reach = occupancyPyramid(ms, layout, 0, 4, PyramidReach::Smooth);
    int checked = 0, blended = 0;
    for (int bits : {0, 8})
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                for (int sy = 0; sy <= 16; ++sy)
                    for (int sx = 0; sx <= 16; ++sx) {
                        const double px = x + (sx + 0.001) / 16.002, py = y + (sy + 0.001) / 16.002;
                        const std::vector<float> d = smoothRead(ms, mask, n, px, py, bits);
                        const auto r = reach.data[0][size_t(y) * size_t(reach.size) + size_t(x)];
                        blended += d[0] != ms.depth[ms.index(0, x, y)];
                        for (float v : d) {
                            if (!(v < 1.0f)) break;
                            ++checked;
                            EXPECT_TRUE(meets(r, v, v)) << "column " << x << ", " << y << " at " << px << ", " << py
                                                        << ": a layer read at " << v << " outside its ranges";
                        }
                    }
    EXPECT_GT(blended, 100);  // the filter does blend here
    EXPECT_GT(checked, 1000);
}

TEST(LayerFilters, PyramidShapeHoldsTheTileInAFewTopBlocks) {
    // Every tile side up to 4096 against a brute force over the top level: level 0 holds the tile, halves
    // exactly up to the top, which has at most kPyramidTopBlocks blocks a side, none of them empty; no
    // smaller such level 0 exists, and none as small with more top blocks (a lower top). A power of two
    // keeps its side. The legacy shape (what bakes stored before 2026-12-25) is the next power of two with
    // its full mip chain.
    for (int tile = 1; tile <= 4096; ++tile) {
        const PyramidShape p = pyramidShape(tile), legacy = pyramidShape(tile, true);
        ASSERT_GE(p.levels, 1) << tile;
        const int block = 1 << (p.levels - 1), top = p.size / block;
        ASSERT_GE(p.size, tile) << tile;
        ASSERT_EQ(p.size % block, 0) << tile;
        ASSERT_LE(top, kPyramidTopBlocks) << tile;
        ASSERT_LT(p.size - tile, block) << tile;  // no top block is empty
        for (int k = 0; k < 14; ++k) {
            const int b = 1 << k, n = (tile + b - 1) / b;
            if (n > kPyramidTopBlocks) continue;
            ASSERT_TRUE(n * b > p.size || (n * b == p.size && n <= top)) << tile << ": top level " << k << " is better";
        }
        ASSERT_LE(p.size, legacy.size) << tile;
        ASSERT_EQ(legacy.size, 1 << (legacy.levels - 1)) << tile;
        ASSERT_TRUE(legacy.size >= tile && legacy.size < 2 * tile) << tile;
        if ((tile & (tile - 1)) == 0) ASSERT_EQ(p.size, tile) << tile;
    }
    EXPECT_EQ(pyramidShape(512), (PyramidShape{512, 6}));   // 16 x 32 (10 levels before: one block of 512)
    EXPECT_EQ(pyramidShape(384), (PyramidShape{384, 6}));   // 12 x 32 (512 before: 1.8 times the texels)
    EXPECT_EQ(pyramidShape(272), (PyramidShape{288, 6}));   // 9 x 32 (512 before)
    EXPECT_EQ(pyramidShape(480), (PyramidShape{480, 6}));   // 15 x 32
    EXPECT_EQ(pyramidShape(1000), (PyramidShape{1024, 7})); // 16 x 64
    EXPECT_EQ(pyramidShape(384, true), (PyramidShape{512, 10}));
    EXPECT_EQ(pyramidShape(512, true), (PyramidShape{512, 10}));
    // The union grid on a level of it, 128 a side at most, a level up where the frames would not fit.
    EXPECT_EQ(unionGridSide({384, 6}, 1), 96);
    EXPECT_EQ(unionGridSide({384, 6}, 30), 48);
    EXPECT_EQ(unionGridSide({512, 6}, 1), 128);
    EXPECT_EQ(unionGridSide({512, 10}, 1), 128);
    EXPECT_EQ(unionGridSide({48, 5}, 1), 48);
    EXPECT_EQ(unionGridSide({24, 4}, 1000), 0);  // 3 blocks a side at the top: too few
}

TEST(LayerFilters, PyramidLevelsOfATileThatIsNoPowerOfTwo) {
    // A 48-wide tile (12 top blocks of 4): level 0 is the tile itself, levels 1 and 2 twenty-four and twelve
    // blocks a side, each bounding its four children; a union grid over two such axes has the pyramid's three
    // levels.
    std::vector<std::vector<float>> cols(48 * 48);
    for (size_t i = 0; i < cols.size(); i += 5) cols[i] = {0.05f * float(i % 7), 0.05f * float(i % 7) + 0.3f};
    AtlasLayout layout;
    layout.tile = 48;
    const OccupancyPyramid p = occupancyPyramid(stackOf(48, 48, cols), layout, 0, 4);
    ASSERT_EQ(p.size, 48);
    ASSERT_EQ(p.levels, 3);
    for (int level = 1; level < 3; ++level) {
        const int side = 48 >> level, below = side * 2;
        ASSERT_EQ(p.data[size_t(level)].size(), size_t(side * side));
        for (int y = 0; y < side; ++y)
            for (int x = 0; x < side; ++x)
                for (int c = 0; c < 4; ++c) {
                    const auto& par = p.data[size_t(level)][size_t(y * side + x)];
                    const auto& ch = p.data[size_t(level - 1)][size_t((2 * y + (c >> 1)) * below + 2 * x + (c & 1))];
                    EXPECT_LE(par[0], ch[0]);
                    EXPECT_GE(par[1], ch[1]);
                    EXPECT_LE(par[2], ch[2]);
                    EXPECT_GE(par[3], ch[3]);
                }
    }
    const UnionGrid g = unionGrid({p, p}, {glm::ivec3(0, 1, 2), glm::ivec3(2, 0, 1)}, 48, unionGridSide({p.size, p.levels}, 1));
    ASSERT_EQ(g.size, 48);
    ASSERT_EQ(g.data.size(), 3u);
    EXPECT_EQ(g.data[2].size(), 1728u);
}

TEST(LayerFilters, UnionGridMarksWhatAnyAxisMayHold) {
    // Two axes over a 4-voxel tile: the primary holds one column (0, 0) with solid from w 0.3 to 0.45;
    // the second (its u, v, w = the primary's w, u, v) one column at its (0, 3) from 0.8 to 1.
    AtlasLayout layout;
    layout.tile = 4;
    std::vector<std::vector<float>> a(16), b(16);
    a[0] = {0.3f, 0.45f};
    b[3 * 4 + 0] = {0.8f, 1.0f - 1.0f / 65535.0f};
    // The full mip chain up to one block (the older shape: the default one of a 4-wide tile is a single
    // level of four top blocks).
    const PyramidShape chain = pyramidShape(4, true);
    const std::vector<OccupancyPyramid> axes = {occupancyPyramid(stackOf(4, 4, a), layout, 0, 4, PyramidReach::Own, nullptr, chain),
                                               occupancyPyramid(stackOf(4, 4, b), layout, 0, 4, PyramidReach::Own, nullptr, chain)};
    const UnionGrid g = unionGrid(axes, {glm::ivec3(0, 1, 2), glm::ivec3(2, 0, 1)}, 4, 4);
    ASSERT_EQ(g.first_level, 0);
    ASSERT_EQ(g.data.size(), 3u);
    auto marked = [&](int level, int i, int j, int m) {
        const int s = 4 >> level;
        return g.data[size_t(level)][size_t((m * s + j) * s + i)] != 0;
    };
    // Primary: voxel (0, 0, 1) (w 0.25 to 0.5) only.
    EXPECT_TRUE(marked(0, 0, 0, 1));
    EXPECT_FALSE(marked(0, 0, 0, 2));
    EXPECT_FALSE(marked(0, 0, 0, 0));
    // Second axis: its column (u', v') = (0, 3) is the primary's (w, u) = (0, 3), along v from 0.8: the
    // primary's voxel (3, 3, 0).
    EXPECT_TRUE(marked(0, 3, 3, 0));
    EXPECT_FALSE(marked(0, 3, 2, 0));
    EXPECT_FALSE(marked(0, 2, 2, 2));
    EXPECT_TRUE(marked(1, 1, 1, 0));  // the parent of (3, 3, 0)
    EXPECT_FALSE(marked(1, 1, 1, 1));
    EXPECT_TRUE(marked(2, 0, 0, 0));
}

// The occluder ball (occlusion culling): inside the solid, with its radius near the largest that fits, on
// closed forms baked along one axis and along three (the stacks joined as a renderer joins them).
// The empty-space leaps' distances against a brute force: random sparse marks in two tiles of 12^3 (each
// tile on its own: the second's marks never reach the first), the cap, a tile with no mark.
TEST(LayerFilters, ChessboardDistanceIsExactPerTile) {
    const int n = 12, tiles = 3, cells = n * n * n;
    std::vector<uint8_t> marks(size_t(cells * tiles), 0);
    uint32_t seed = 12345;
    auto rnd = [&] { return (seed = seed * 1664525u + 1013904223u) >> 8; };
    for (int i = 0; i < cells; ++i) marks[size_t(i)] = rnd() % 97 == 0;      // tile 0: a few marks
    marks[size_t(cells + (5 * n + 6) * n + 7)] = 1;                           // tile 1: one mark
    // tile 2: none
    for (int cap : {127, 3}) {
        const std::vector<uint8_t> d = chessboardDistance(marks, n, tiles, cap);
        ASSERT_EQ(d.size(), marks.size());
        for (int t = 0; t < tiles; ++t)
            for (int z = 0; z < n; ++z)
                for (int y = 0; y < n; ++y)
                    for (int x = 0; x < n; ++x) {
                        int best = cap;
                        for (int i = 0; i < cells; ++i)
                            if (marks[size_t(t * cells + i)]) {
                                const int mx = i % n, my = (i / n) % n, mz = i / (n * n);
                                best = std::min(best, std::max({std::abs(mx - x), std::abs(my - y), std::abs(mz - z)}));
                            }
                        ASSERT_EQ(int(d[size_t(t * cells + (z * n + y) * n + x)]), best)
                            << "tile " << t << " cell " << x << "," << y << "," << z << " cap " << cap;
                    }
    }
    EXPECT_TRUE(chessboardDistance(marks, n, tiles + 1, 127).empty());  // sizes that do not match
}

TEST(LayerFilters, InnerBallLiesInsideTheSolid) {
    struct Shape {
        const char* name;
        libtrace::Mesh mesh;
        // The largest ball inside, and whether a ball of centre c (object space) and radius r is inside.
        double largest;
        std::function<bool(glm::dvec3, double)> inside;
    };
    const double eps = 1e-9;
    std::vector<Shape> shapes;
    shapes.push_back({"sphere", analytic::sphere(glm::dvec3(0.0), 0.8, 4), 0.8,
                      [&](glm::dvec3 c, double r) { return glm::length(c) + r <= 0.8 + eps; }});
    shapes.push_back({"torus", analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 96, 32), 0.25, [&](glm::dvec3 c, double r) {
                          const double ring = std::hypot(c.x, c.y) - 0.6;  // the torus lies in the xy plane
                          return std::hypot(ring, c.z) + r <= 0.25 + eps;
                      }});
    shapes.push_back({"hollow shell", analytic::merged(analytic::sphere(glm::dvec3(0.0), 0.8, 4),
                                                       analytic::sphere(glm::dvec3(0.0), 0.5, 4, true)),
                      0.15, [&](glm::dvec3 c, double r) {
                          return glm::length(c) + r <= 0.8 + eps && glm::length(c) - r >= 0.5 - eps;
                      }});
    for (const Shape& sh : shapes)
        for (const char* axes : {"z", "3"}) {
            BakeSettings s;
            s.resolution = 96;
            s.sphere = Sphere{glm::dvec3(0.0), 1.0};
            ASSERT_TRUE(parseAxes(axes, s));
            const BakeResult r = bake(sh.mesh, s);
            // Join the axes' stacks as the renderer does: each axis's layers from a multiple of 4.
            LayerStack joined = r.axes[0].frames[0];
            std::vector<glm::ivec3> ax{uvwAxes(r.axes[0].axis)};
            std::vector<int> first{0}, count{joined.layers};
            for (size_t a = 1; a < r.axes.size(); ++a) {
                const LayerStack& st = r.axes[a].frames[0];
                const int at = (joined.layers + 3) / 4 * 4;
                joined.depth.resize(size_t(st.width * st.height) * size_t(at), 1.0f);
                joined.depth.insert(joined.depth.end(), st.depth.begin(), st.depth.end());
                joined.layers = at + st.layers;
                ax.push_back(uvwAxes(r.axes[a].axis));
                first.push_back(at);
                count.push_back(st.layers);
            }
            AtlasLayout layout;
            layout.tile = 96;
            const double texel = 1.0 / 96, H = r.volume.half_size;
            const InnerBall b = innerBall(joined, layout, 0, ax, first, count, 1.5 * texel, 0.05);
            const glm::dvec3 c = (b.center - 0.5) * (2.0 * H);  // object space (the volume is centred at 0)
            const double radius = b.radius * 2.0 * H, inside = b.inside * 2.0 * H;
            std::printf("%s, axes %s: ball at (%.3f, %.3f, %.3f), radius %.3f drawn, %.3f inside (largest %.3f)\n",
                        sh.name, axes, c.x, c.y, c.z, radius, inside, sh.largest);
            EXPECT_TRUE(sh.inside(c, inside)) << sh.name << " " << axes;
            EXPECT_TRUE(sh.inside(c, radius)) << sh.name << " " << axes;
            EXPECT_NEAR(radius, 0.9 * inside, 1e-9);
            // Near the largest: within the margin, a texel each side and the candidates' spacing.
            EXPECT_GT(inside, sh.largest - 5.0 * texel * 2.0 * H) << sh.name << " " << axes;
        }
}
