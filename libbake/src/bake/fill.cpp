// Stages 4 and 5: the layer count from the depth-complexity histogram over every frame, then each frame's
// layer stack from its tiles' intervals (cut to the layer count, smallest gaps closed first).
#include "stages.h"

namespace libbake::detail {

// Stage 4, the layer count: the depth complexity histogram over every frame, then `layers` or the most
// any texel needs, capped.
int layerCount(const std::vector<std::vector<TileData>>& frame_tiles, const BakeSettings& s, BakeStats& stats,
               std::vector<BakeStats>& frame_stats) {
    int maxc = 0;
    std::vector<uint64_t> histogram;
    for (size_t k = 0; k < frame_tiles.size(); ++k)
        for (const TileData& td : frame_tiles[k])
            for (uint16_t c : td.count) {
                const int b = 2 * int(c);
                if (size_t(b) >= histogram.size()) histogram.resize(size_t(b) + 1, 0);
                ++histogram[size_t(b)];
                maxc = std::max(maxc, b);
                if (c) {
                    ++stats.covered_texels;
                    ++frame_stats[k].covered_texels;
                }
                frame_stats[k].max_depth_complexity = std::max(frame_stats[k].max_depth_complexity, b);
            }
    stats.max_depth_complexity = maxc;
    stats.depth_complexity_histogram = histogram;
    return s.layers ? *s.layers : std::min(s.max_layers, std::max(2, maxc));
}

// A texel's intervals cut down to `max_iv`, closing the smallest gaps first (fitIntervals), with the
// surface data of the ends that survive.
void fitStored(const StoredInterval* src, size_t n, size_t max_iv, std::vector<Interval>& ivs,
               std::vector<StoredInterval>& kept) {
    kept.assign(src, src + n);
    if (n <= max_iv) return;
    ivs.resize(n);
    for (size_t k = 0; k < n; ++k) ivs[k] = {src[k].start, src[k].end, uint32_t(k), uint32_t(k)};
    fitIntervals(ivs, max_iv);
    kept.clear();
    for (const Interval& iv : ivs) {
        StoredInterval m = src[iv.start_hit];
        m.end = src[iv.end_hit].end;
        m.n_end = src[iv.end_hit].n_end;
        m.a_end = src[iv.end_hit].a_end;
        kept.push_back(m);
    }
}

// Stage 5, the fill: one frame's layer stack from its tiles (freed as they are read); returns the
// truncated texels.
uint64_t fillFrame(std::vector<TileData>& tiles, const TraceSpec& t, int layers, DepthFormat format, LayerStack& st) {
    const int res = t.res, tiles_x = (res + kTile - 1) / kTile;
    st.resolution = res;
    st.width = st.height = res;
    st.layers = layers;
    const size_t plane = size_t(res) * size_t(res), max_iv = size_t(layers / 2);
    st.depth.assign(plane * size_t(layers), 1.0f);
    if (t.normals) st.normal.assign(plane * size_t(layers), 0u);
    if (t.albedo) st.albedo.assign(plane * size_t(layers), 0u);
    const float max_depth = 1.0f - float(depthQuantum(format));
    std::atomic<uint64_t> truncated{0};
    tbb::parallel_for(size_t(0), tiles.size(), [&](size_t i) {
        TileData& td = tiles[i];
        const int tx = int(i % size_t(tiles_x)), ty = int(i / size_t(tiles_x));
        const libtrace::TileRect r{tx * kTile, ty * kTile, std::min(res, (tx + 1) * kTile), std::min(res, (ty + 1) * kTile)};
        std::vector<Interval> ivs;
        std::vector<StoredInterval> kept;
        size_t at = 0, texel = 0;
        uint64_t tile_truncated = 0;
        forEachTexelInBlockOrder(r, [&](int x, int y) {
            const size_t n = td.count[texel++];
            tile_truncated += n > max_iv;
            fitStored(td.intervals.data() + at, n, max_iv, ivs, kept);
            at += n;
            for (size_t k = 0; k < kept.size(); ++k) {
                const size_t i0 = st.index(int(2 * k), x, y), i1 = st.index(int(2 * k + 1), x, y);
                st.depth[i0] = glm::clamp(kept[k].start, 0.0f, max_depth);
                st.depth[i1] = glm::clamp(kept[k].end, 0.0f, max_depth);
                if (t.normals) st.normal[i0] = kept[k].n_start, st.normal[i1] = kept[k].n_end;
                if (t.albedo) st.albedo[i0] = kept[k].a_start, st.albedo[i1] = kept[k].a_end;
            }
        });
        truncated += tile_truncated;
        TileData().count.swap(td.count);
        std::vector<StoredInterval>().swap(td.intervals);
    });
    std::vector<TileData>().swap(tiles);
    return truncated;
}

}  // namespace libbake::detail
