// Filters over a baked layer stack, computed when an atlas is loaded: the normals' mip levels (the paper's
// remedy for stray refraction normals) and the smooth filter's footprint mask.
#include "libbake/layer_filters.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace libbake {

int normalMipCount(int width, int height) {
    int n = 0;
    for (int w = width, h = height; n < kNormalMipLevels && (w > 1 || h > 1); ++n) w = std::max(1, w >> 1), h = std::max(1, h >> 1);
    return n;
}

PyramidShape pyramidShape(int tile, bool legacy) {
    PyramidShape best;
    if (tile < 1) return best;
    if (legacy) {
        best = {1, 1};
        while (best.size < tile) best.size *= 2, ++best.levels;
        return best;
    }
    // Top blocks of 2^top voxels, as many as hold the tile (at most kPyramidTopBlocks a side): the smallest
    // level 0, then the most top blocks (the lowest top: the walk starts nearer the voxels).
    for (int top = 0; top < 15; ++top) {
        const int64_t block = int64_t(1) << top, blocks = (tile + block - 1) / block;
        if (blocks > kPyramidTopBlocks) continue;
        const int size = int(blocks * block);
        if (best.size == 0 || size < best.size) best = {size, top + 1};
        if (blocks == 1) break;
    }
    return best;
}

int unionGridSide(const PyramidShape& pyramid, int frames, int max_3d_size) {
    int first = 0;
    while (first + 1 < pyramid.levels && (pyramid.size >> first) > kUnionGridMaxSide) ++first;
    while (first + 1 < pyramid.levels && int64_t(pyramid.size >> first) * frames > max_3d_size) ++first;
    const int side = pyramid.size >> first;
    return side >= 4 && side <= kUnionGridMaxSide && int64_t(side) * frames <= max_3d_size ? side : 0;
}

std::vector<std::vector<glm::vec3>> normalMipLevels(const LayerStack& st, int levels) {
    std::vector<std::vector<glm::vec3>> out;
    if (st.normal.empty() || st.layers < 1 || st.width < 1 || st.height < 1) return out;
    std::vector<glm::ivec2> sizes;
    for (int k = 1, w = st.width, h = st.height; k <= levels && (w > 1 || h > 1); ++k) {
        w = std::max(1, w >> 1), h = std::max(1, h >> 1);
        sizes.push_back({w, h});
        out.emplace_back(size_t(st.layers) * size_t(w) * size_t(h), glm::vec3(0.0f));
    }
    // Layer by layer (in parallel): each level from the one below, within the layer's planes.
    tbb::parallel_for(0, st.layers, [&](int l) {
        int w = st.width, h = st.height;
        const size_t plane0 = size_t(w) * size_t(h);
        std::vector<glm::vec3> prev(plane0);
        for (size_t i = 0; i < plane0; ++i) {
            const uint32_t packed = st.normal[size_t(l) * plane0 + i];
            if (!packed) continue;
            const glm::vec3 n = unpackNormalOct16(packed);
            prev[i] = glm::dot(n, n) > 0.25f ? glm::normalize(n) : glm::vec3(0.0f);
        }
        for (size_t k = 0; k < sizes.size(); ++k) {
            const int nw = sizes[k].x, nh = sizes[k].y;
            glm::vec3* cur = &out[k][size_t(l) * size_t(nw) * size_t(nh)];
            for (int y = 0; y < nh; ++y)
                for (int x = 0; x < nw; ++x) {
                    glm::vec3 sum(0.0f);
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx) {
                            const int sx = std::min(2 * x + dx, w - 1), sy = std::min(2 * y + dy, h - 1);
                            sum += prev[size_t(sy) * size_t(w) + size_t(sx)];
                        }
                    if (glm::dot(sum, sum) > 1e-12f) cur[size_t(y) * size_t(nw) + size_t(x)] = glm::normalize(sum);
                }
            prev.assign(cur, cur + size_t(nw) * size_t(nh));
            w = nw, h = nh;
        }
    });
    return out;
}

}  // namespace libbake

namespace libbake {

std::vector<uint16_t> smoothFootprints(const LayerStack& st, float spread_texels, float thin_texels) {
    const int w = st.width, h = st.height;
    std::vector<uint16_t> mask(size_t(std::max(w, 0)) * size_t(std::max(h, 0)), 0);
    if (w < 1 || h < 1 || st.layers < 1 || st.resolution < 1) return mask;
    const float spread = spread_texels / float(st.resolution), thin = thin_texels / float(st.resolution);
    auto depth = [&](int l, int x, int y) {
        return l < st.layers ? st.depth[st.index(l, std::min(x, w - 1), std::min(y, h - 1))] : 1.0f;
    };
    const int slices = std::min((st.layers + 3) / 4, 16);
    for (int s = 0; s < slices; ++s)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                bool ok = true;
                for (int c = 0; c < 4 && ok; ++c) {
                    float lo = 2.0f, hi = -1.0f;
                    for (int k = 0; k < 4; ++k) {
                        const float v = depth(4 * s + c, x + (k & 1), y + (k >> 1));
                        lo = std::min(lo, v);
                        hi = std::max(hi, v);
                    }
                    ok = (lo < 1.0f) == (hi < 1.0f) && hi - lo <= spread;
                }
                for (int k = 0; k < 4 && ok; ++k)
                    for (int c = 0; c < 4 && ok; c += 2) {
                        const float d0 = depth(4 * s + c, x + (k & 1), y + (k >> 1)),
                                    d1 = depth(4 * s + c + 1, x + (k & 1), y + (k >> 1));
                        ok = !(d1 < 1.0f && d1 - d0 < thin);
                    }
                if (ok) mask[size_t(y) * size_t(w) + size_t(x)] |= uint16_t(1u << s);
            }
    return mask;
}

}  // namespace libbake

namespace libbake {

namespace {

using Ranges = std::array<uint16_t, 4>;
constexpr Ranges kEmptyRanges{65535, 0, 65535, 0};

// v in 16-bit unorm steps, rounded down (up) to contain it, except that a depth within 1/100 of a step of one
// (decoded from the 16 or 8 bits of the layer images, u / 65535 or u / 255) is that step, toUnorm16(v): the
// value the depth textures hold and the march compares (v * 65535 rounded down missed it by one where the
// float product fell below the integer), so level 0 of the columns' own ranges holds their layers exactly
// (libbake::firstSliceInPyramid reads the first slice from it). A float depth that close to a step may lie
// 1.5e-7 beyond it, far below the walk's nudges (a thousandth of a voxel).
float unitSteps(float v) { return (v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f) * 65535.0f; }  // NaN to 0
uint16_t roundDown(float v) {
    const float x = unitSteps(v), n = std::round(x);
    return uint16_t(std::abs(x - n) < 1e-2f ? n : std::floor(x));
}
uint16_t roundUp(float v) {
    const float x = unitSteps(v), n = std::round(x);
    return uint16_t(std::abs(x - n) < 1e-2f ? n : std::ceil(x));
}

void merge(Ranges& into, const Ranges& r) {
    into[0] = std::min(into[0], r[0]);
    into[1] = std::max(into[1], r[1]);
    into[2] = std::min(into[2], r[2]);
    into[3] = std::max(into[3], r[3]);
}

// One column's two ranges and how many layers it holds.
Ranges columnRanges(const LayerStack& st, int first, int layers, int x, int y, int& count) {
    float d[4] = {1.0f, 1.0f, 1.0f, 1.0f};
    count = 0;
    float last = 1.0f;
    for (int l = 0; l < layers; ++l) {
        const float v = st.depth[st.index(first + l, x, y)];
        if (!(v < 1.0f)) break;  // layers increase; the sentinel ends the column
        if (count < 3) d[count] = v;
        last = v;
        ++count;
    }
    Ranges r = kEmptyRanges;
    if (count == 0) return r;
    r[0] = roundDown(d[0]);
    r[1] = roundUp(count >= 2 ? d[1] : 1.0f);
    if (count >= 3) {
        r[2] = roundDown(d[2]);
        r[3] = roundUp(count % 2 == 1 ? 1.0f : last);
    }
    return r;
}

// The two ranges of a column given its layers' depths `d` (the sentinel 1 ends it): as columnRanges, with
// the second range from the least to the greatest of layers 2 and up, which a column blended in some slices
// and read nearest in others need not hold in order.
Ranges rangesOf(const float* d, int layers) {
    int count = 0;
    float lo = 2.0f, hi = -1.0f;
    for (int l = 0; l < layers && d[l] < 1.0f; ++l, ++count)
        if (l >= 2) lo = std::min(lo, d[l]), hi = std::max(hi, d[l]);
    Ranges r = kEmptyRanges;
    if (count == 0) return r;
    r[0] = roundDown(count >= 2 ? std::min(d[0], d[1]) : d[0]);
    r[1] = roundUp(count >= 2 ? std::max(d[0], d[1]) : 1.0f);
    if (count >= 3) {
        r[2] = roundDown(lo);
        r[3] = roundUp(count % 2 == 1 ? 1.0f : hi);
    }
    return r;
}

// The smooth filter's reach of column (x, y) of the tile at `o` (atlas texels): its own ranges `own`, and
// for each footprint holding it that agrees on one of the axis's slices (`slice_bits`), what a read inside
// the column's quadrant towards that footprint can return. Bilinear values over the quadrant lie, layer by
// layer, between those at its corners: the texel's centre (its own ranges), the middle of its edge towards
// each neighbour in the footprint, and the footprint's centre; each corner is taken a little past the
// quadrant (kQuadrant), for the rounding of a filter's weights. Layers in slices the footprint does not agree
// on are read from the nearest texel, the column's own. `scratch`: 3 x layers floats.
constexpr float kQuadrant = 0.5f + 1.0f / 32.0f;
Ranges smoothReach(const LayerStack& st, const std::vector<uint16_t>& mask, glm::ivec2 o, int tile, int first, int layers,
                   uint16_t slice_bits, int x, int y, Ranges r, float* scratch) {
    float *ex = scratch, *ey = scratch + layers, *ec = scratch + 2 * layers;
    for (int fy = std::max(0, y - 1); fy <= y; ++fy)
        for (int fx = std::max(0, x - 1); fx <= x; ++fx) {
            if (o.x + fx >= st.width || o.y + fy >= st.height) continue;  // a stack that does not cover the tile
            const uint16_t m = mask[size_t(o.y + fy) * size_t(st.width) + size_t(o.x + fx)];
            if (!(m & slice_bits)) continue;
            const int nx = std::clamp(fx == x ? x + 1 : x - 1, 0, tile - 1);
            const int ny = std::clamp(fy == y ? y + 1 : y - 1, 0, tile - 1);
            for (int l = 0; l < layers; ++l) {
                const int slice = (first + l) / 4;
                const float vc = st.depth[st.index(first + l, o.x + x, o.y + y)];
                if (slice >= 16 || !(m >> slice & 1)) {
                    ex[l] = ey[l] = ec[l] = vc;
                    continue;
                }
                const float vx = st.depth[st.index(first + l, o.x + nx, o.y + y)];
                const float vy = st.depth[st.index(first + l, o.x + x, o.y + ny)];
                const float vxy = st.depth[st.index(first + l, o.x + nx, o.y + ny)];
                const float q = kQuadrant;
                ex[l] = vc + q * (vx - vc);
                ey[l] = vc + q * (vy - vc);
                ec[l] = (1 - q) * (1 - q) * vc + q * (1 - q) * (vx + vy) + q * q * vxy;
            }
            merge(r, rangesOf(ex, layers));
            merge(r, rangesOf(ey, layers));
            merge(r, rangesOf(ec, layers));
        }
    return r;
}

}  // namespace

uint64_t OccupancyPyramid::bytes() const {
    uint64_t n = 0;
    for (const auto& level : data) n += uint64_t(level.size()) * sizeof(Ranges);
    return n;
}

OccupancyPyramid occupancyPyramid(const LayerStack& st, const AtlasLayout& layout, int first, int layers,
                                  PyramidReach reach, const std::vector<uint16_t>* smooth_mask, PyramidShape shape) {
    OccupancyPyramid p;
    const int tile = layout.tile;
    if (tile < 1 || layers < 1 || layout.frames < 1) return p;
    if (shape.size == 0) shape = pyramidShape(tile);
    if (shape.size < tile || shape.levels < 1 || shape.levels > 31 || shape.size % (1 << (shape.levels - 1)))
        return p;
    p.size = shape.size;
    p.levels = shape.levels;
    p.tiles = layout.frames;
    const size_t side = size_t(p.size);
    p.data.assign(1, std::vector<Ranges>(size_t(p.tiles) * side * side, kEmptyRanges));
    std::vector<Ranges> own(size_t(tile) * size_t(tile));
    std::vector<int> counts(own.size());
    // The smooth filter's footprints (libbake::smoothFootprints), and the bits of this axis's slices.
    std::vector<uint16_t> computed;
    if (reach == PyramidReach::Smooth && !smooth_mask) computed = smoothFootprints(st);
    const std::vector<uint16_t>& mask = smooth_mask ? *smooth_mask : computed;
    if (reach == PyramidReach::Smooth && mask.size() != size_t(st.width) * size_t(st.height)) return {};
    uint16_t slice_bits = 0;
    for (int sl = first / 4; sl <= (first + layers - 1) / 4 && sl < 16; ++sl) slice_bits |= uint16_t(1u << sl);
    for (int f = 0; f < p.tiles; ++f) {
        const glm::ivec2 o = layout.origin(f);
        for (int y = 0; y < tile; ++y)
            for (int x = 0; x < tile; ++x) {
                const size_t i = size_t(y) * size_t(tile) + size_t(x);
                own[i] = columnRanges(st, first, layers, o.x + x, o.y + y, counts[i]);
            }
        // Level 0: each column's ranges, with its neighbours' where a filtered read reaches them (clamped at
        // the tile's edge as the shader clamps its reads): the smooth filter's, smoothReach; the GPU's bilinear
        // filter, all eight always.
        if (reach == PyramidReach::Smooth) {
            tbb::parallel_for(0, tile, [&](int y) {
                std::vector<float> scratch(size_t(3 * layers));
                for (int x = 0; x < tile; ++x)
                    p.data[0][(size_t(f) * side + size_t(y)) * side + size_t(x)] = smoothReach(
                        st, mask, o, tile, first, layers, slice_bits, x, y, own[size_t(y) * size_t(tile) + size_t(x)], scratch.data());
            });
            continue;
        }
        for (int y = 0; y < tile; ++y)
            for (int x = 0; x < tile; ++x) {
                const size_t i = size_t(y) * size_t(tile) + size_t(x);
                Ranges r = own[i];
                bool disagree = false;
                for (int dy = -1; dy <= 1 && reach != PyramidReach::Own; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int sx = std::clamp(x + dx, 0, tile - 1), sy = std::clamp(y + dy, 0, tile - 1);
                        const size_t j = size_t(sy) * size_t(tile) + size_t(sx);
                        disagree = disagree || counts[j] != counts[i];
                        merge(r, own[j]);
                    }
                if (reach == PyramidReach::Bilinear && disagree) {  // a layer blended with the sentinel
                    r[0] = std::min(r[0], r[2]);
                    r[1] = 65535;
                }
                p.data[0][(size_t(f) * side + size_t(y)) * side + size_t(x)] = r;
            }
    }
    for (int k = 1; k < p.levels; ++k) {
        const size_t s = side >> k, ps = side >> (k - 1);
        const std::vector<Ranges>& prev = p.data.back();
        std::vector<Ranges> cur(size_t(p.tiles) * s * s, kEmptyRanges);
        for (size_t f = 0; f < size_t(p.tiles); ++f)
            for (size_t y = 0; y < s; ++y)
                for (size_t x = 0; x < s; ++x) {
                    Ranges& r = cur[(f * s + y) * s + x];
                    for (size_t c = 0; c < 4; ++c)
                        merge(r, prev[(f * ps + 2 * y + (c >> 1)) * ps + 2 * x + (c & 1)]);
                }
        p.data.push_back(std::move(cur));
    }
    return p;
}

}  // namespace libbake

namespace libbake {

uint64_t UnionGrid::bytes() const {
    uint64_t n = 0;
    for (const auto& level : data) n += level.size();
    return n;
}

UnionGrid unionGrid(const std::vector<OccupancyPyramid>& axes, const std::vector<glm::ivec3>& to_axis,
                    int resolution, int size) {
    UnionGrid g;
    if (axes.empty() || axes.size() != to_axis.size() || size < 1 || axes[0].size < size) return g;
    const OccupancyPyramid& p0 = axes[0];
    g.size = size;
    g.tiles = p0.tiles;
    while ((p0.size >> g.first_level) > size) ++g.first_level;
    if ((p0.size >> g.first_level) != size || g.first_level >= p0.levels) return UnionGrid{};  // not a level of it
    const size_t n = size_t(size);
    const double block = double(1 << g.first_level) / double(resolution);  // a block's side, texture units
    std::vector<uint8_t> cur(size_t(g.tiles) * n * n * n, 0);
    for (size_t f = 0; f < size_t(g.tiles); ++f)
        for (size_t m = 0; m < n; ++m)
            for (size_t j = 0; j < n; ++j)
                for (size_t i = 0; i < n; ++i) {
                    const size_t idx[3] = {i, j, m};
                    bool marked = false;
                    for (size_t a = 0; a < axes.size() && !marked; ++a) {
                        const glm::ivec3 t = to_axis[a];
                        const size_t x = idx[t.x], y = idx[t.y], z = idx[t.z];
                        const auto& r = axes[a].data[size_t(g.first_level)][(f * n + y) * n + x];
                        const double lo = double(z) * block, hi = double(z + 1) * block;
                        marked = (r[0] / 65535.0 <= hi && lo <= r[1] / 65535.0) ||
                                 (r[2] / 65535.0 <= hi && lo <= r[3] / 65535.0);
                    }
                    cur[((f * n + m) * n + j) * n + i] = marked ? 1 : 0;
                }
    g.data.push_back(cur);
    for (int k = g.first_level + 1; k < p0.levels; ++k) {  // up to the pyramid's top (its side a multiple of 2^k)
        const size_t s = size_t(p0.size >> k), ps = s * 2;
        const std::vector<uint8_t>& prev = g.data.back();
        std::vector<uint8_t> next(size_t(g.tiles) * s * s * s, 0);
        for (size_t f = 0; f < size_t(g.tiles); ++f)
            for (size_t m = 0; m < s; ++m)
                for (size_t j = 0; j < s; ++j)
                    for (size_t i = 0; i < s; ++i) {
                        uint8_t v = 0;
                        for (size_t c = 0; c < 8; ++c)
                            v |= prev[((f * ps + 2 * m + (c >> 2)) * ps + 2 * j + ((c >> 1) & 1)) * ps + 2 * i + (c & 1)];
                        next[((f * s + m) * s + j) * s + i] = v;
                    }
        g.data.push_back(std::move(next));
    }
    return g;
}

std::vector<uint8_t> chessboardDistance(const std::vector<uint8_t>& marks, int side, int tiles, int cap) {
    const size_t n = size_t(std::max(side, 0)), cells = n * n * n;
    cap = std::clamp(cap, 0, 255);
    if (marks.size() != cells * size_t(std::max(tiles, 0))) return {};
    std::vector<uint8_t> d(marks.size());
    for (size_t i = 0; i < d.size(); ++i) d[i] = marks[i] ? 0 : uint8_t(cap);
    // Two raster passes over the 26 neighbours with unit steps (a king's moves): the chessboard distance
    // exactly, each tile on its own.
    const long s = long(n);
    auto pass = [&](uint8_t* t, int dir) {
        const long first = dir > 0 ? 0 : s - 1, end = dir > 0 ? s : -1;
        for (long z = first; z != end; z += dir)
            for (long y = first; y != end; y += dir)
                for (long x = first; x != end; x += dir) {
                    uint8_t& v = t[(z * s + y) * s + x];
                    if (v == 0) continue;
                    // The neighbours the pass has already visited: the previous plane, the previous row of
                    // this plane, the previous cell of this row (in the pass's direction).
                    for (long dz = -1; dz <= 0; ++dz)
                        for (long dy = -1; dy <= 1; ++dy)
                            for (long dx = -1; dx <= 1; ++dx) {
                                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                                const long zz = z + dz * dir, yy = y + dy * dir, xx = x + dx * dir;
                                if (zz < 0 || zz >= s || yy < 0 || yy >= s || xx < 0 || xx >= s) continue;
                                const uint8_t u = t[(zz * s + yy) * s + xx];
                                if (u + 1 < v) v = uint8_t(u + 1);
                            }
                }
    };
    for (size_t f = 0; f < size_t(tiles); ++f) {
        pass(d.data() + f * cells, 1);
        pass(d.data() + f * cells, -1);
    }
    return d;
}

namespace {

// The largest radius about p (texture cube coordinates) that stays inside axis a's solid, at most r.
double insideRadius(const LayerStack& st, glm::ivec2 origin, int res, const glm::ivec3& axes, int first, int count,
                    const glm::dvec3& p, double r) {
    const double pu = p[axes.x], pv = p[axes.y], pw = p[axes.z];
    r = std::min({r, pu, 1.0 - pu, pv, 1.0 - pv});  // no solid beyond the tile
    if (r <= 0.0) return 0.0;
    const int cx = std::clamp(int(pu * res), 0, res - 1), cy = std::clamp(int(pv * res), 0, res - 1);
    // Rings of columns outwards from p's own, until a ring's nearest cell lies beyond r.
    for (int ring = 0; ring < res; ++ring) {
        if (double(ring - 1) / res >= r) break;
        for (int y = cy - ring; y <= cy + ring; ++y) {
            if (y < 0 || y >= res) continue;
            const bool edge_row = y == cy - ring || y == cy + ring;
            for (int x = cx - ring; x <= cx + ring; x += edge_row ? 1 : 2 * ring) {
                if (x < 0 || x >= res) {
                    if (ring == 0) break;
                    continue;
                }
                const double du = std::max({double(x) / res - pu, 0.0, pu - double(x + 1) / res});
                const double dv = std::max({double(y) / res - pv, 0.0, pv - double(y + 1) / res});
                const double d = std::sqrt(du * du + dv * dv);
                if (d >= r) continue;
                double bound = d;  // outside here: the ball must not reach this column
                for (int k = 0; k + 1 < count; k += 2) {
                    const float a = st.depth[st.index(first + k, origin.x + x, origin.y + y)];
                    const float b = st.depth[st.index(first + k + 1, origin.x + x, origin.y + y)];
                    if (a >= 1.0f) break;
                    if (a < pw && pw < b) {
                        const double h = std::min(pw - a, double(b) - pw);
                        bound = std::sqrt(d * d + h * h);
                        break;
                    }
                }
                r = std::min(r, bound);
                if (ring == 0) break;
            }
        }
    }
    return r;
}

}  // namespace

InnerBall innerBall(const LayerStack& st, const AtlasLayout& layout, int frame, const std::vector<glm::ivec3>& axes,
                    const std::vector<int>& first_layer, const std::vector<int>& layers, double margin,
                    double min_radius, int tries) {
    InnerBall best;
    if (axes.empty() || st.resolution < 1 || frame < 0 || frame >= layout.frames) return best;
    const int res = st.resolution;
    const glm::ivec2 origin = layout.origin(frame);
    // Candidates along the first axis: (upper bound on the radius: half the interval, point).
    std::vector<std::pair<double, glm::dvec3>> candidates;
    const int grid = std::min(16, res);
    for (int j = 0; j < grid; ++j)
        for (int i = 0; i < grid; ++i) {
            const int x = (2 * i + 1) * res / (2 * grid), y = (2 * j + 1) * res / (2 * grid);
            for (int k = 0; k + 1 < layers[0]; k += 2) {
                const float a = st.depth[st.index(first_layer[0] + k, origin.x + x, origin.y + y)];
                const float b = st.depth[st.index(first_layer[0] + k + 1, origin.x + x, origin.y + y)];
                if (a >= 1.0f) break;
                glm::dvec3 p;
                p[axes[0].x] = (x + 0.5) / res;
                p[axes[0].y] = (y + 0.5) / res;
                p[axes[0].z] = 0.5 * (double(a) + double(b));
                candidates.emplace_back(0.5 * (double(b) - double(a)), p);
            }
        }
    std::sort(candidates.begin(), candidates.end(), [](const auto& l, const auto& r) { return l.first > r.first; });
    double found = 0.0;
    glm::dvec3 at(0.5);
    int tried = 0;
    auto radiusAt = [&](const glm::dvec3& p, double cap, double beat) {
        double r = cap;
        for (size_t a = 0; a < axes.size() && r > beat; ++a)
            r = insideRadius(st, origin, res, axes[a], first_layer[a], layers[a], p, r);
        return r;
    };
    for (const auto& [bound, p] : candidates) {
        if (bound <= found || tried++ >= tries) break;
        const double r = radiusAt(p, bound, found);
        if (r > found) found = r, at = p;
    }
    // Then uphill from the best: a step along each axis either way while one gains, halving the step down to
    // half a texel (the candidates lie on texel centres of one axis's columns, a grid apart).
    if (found > 0.0) {
        for (double step = std::max(found, 4.0 / res) * 0.5; step >= 0.5 / res;) {
            bool moved = false;
            for (int k = 0; k < 6 && !moved; ++k) {
                glm::dvec3 p = at;
                p[k / 2] += k % 2 ? step : -step;
                const double r = radiusAt(p, 0.5, found);
                if (r > found * (1.0 + 1e-9)) found = r, at = p, moved = true;
            }
            if (!moved) step *= 0.5;
        }
    }
    if (found < min_radius) return best;
    best.center = at;
    best.radius = std::max(0.0, 0.9 * (found - margin));
    best.inside = found - margin;
    return best;
}

void forEachLayerCell(const LayerStack& st, const AtlasLayout& layout, int frame, const std::vector<glm::ivec3>& axes,
                      const std::vector<int>& first_layer, const std::vector<int>& layers,
                      const std::function<void(const glm::dvec3& lo, const glm::dvec3& hi)>& cell) {
    const int res = st.resolution;
    if (res < 1 || frame < 0 || frame >= layout.frames) return;
    const glm::ivec2 o = layout.origin(frame);
    for (size_t k = 0; k < axes.size(); ++k)
        for (int y = 0; y < res; ++y)
            for (int x = 0; x < res; ++x) {
                const float w0 = st.depth[st.index(first_layer[k], o.x + x, o.y + y)];
                if (!(w0 < 1.0f)) continue;
                float w1 = w0;
                for (int l = 1; l < layers[k]; ++l) {
                    const float w = st.depth[st.index(first_layer[k] + l, o.x + x, o.y + y)];
                    if (w < 1.0f) w1 = std::max(w1, w);
                }
                glm::dvec3 cl(0.0), ch(0.0);
                cl[axes[k].x] = double(x) / res, ch[axes[k].x] = double(x + 1) / res;
                cl[axes[k].y] = double(y) / res, ch[axes[k].y] = double(y + 1) / res;
                cl[axes[k].z] = w0, ch[axes[k].z] = w1;
                cell(cl, ch);
            }
}

Box layersBox(const LayerStack& st, const AtlasLayout& layout, int frame, const std::vector<glm::ivec3>& axes,
              const std::vector<int>& first_layer, const std::vector<int>& layers, const glm::dvec3& center,
              double half_size) {
    glm::dvec3 lo(1e300), hi(-1e300);
    forEachLayerCell(st, layout, frame, axes, first_layer, layers, [&](const glm::dvec3& cl, const glm::dvec3& ch) {
        lo = glm::min(lo, cl);
        hi = glm::max(hi, ch);
    });
    if (!(lo.x <= hi.x)) return {center, center};
    const double texel = 1.0 / st.resolution;
    return {center + (lo - texel - 0.5) * (2.0 * half_size), center + (hi + texel - 0.5) * (2.0 * half_size)};
}

}  // namespace libbake
