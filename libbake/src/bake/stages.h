// Internal: what the bake's stages share (libbake/src/bake/): the tiles texels are traced in, the records a
// trace keeps per interval, progress, and each stage's entry point. The stages, in order: the volume
// (bake.cpp), the axis and the axes (axis_choice.cpp), the trace (trace.cpp), the layer count and the fill
// (fill.cpp); bakeFrames (bake.cpp) runs them.
#pragma once

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <sstream>

#include "libbake/bake_options.h"
#include "libbake/error.h"
#include "libbake/system.h"
#include "libbake/winding_intervals.h"
#include "libtrace/scene.h"
#include "libtrace/tiles.h"

namespace libbake::detail {

// One texel's ray along +w at its centre (u, v of texel x, y), through the whole cube.
libtrace::Ray texelRay(const glm::ivec3& uvw, int res, int x, int y);

// settings.cpp: the memory guard for `axes` layer stacks per frame (Error TooLarge).
void checkBakeMemory(const BakeSettings& s, int frames, int axes);

constexpr int kTile = 32;

struct StoredInterval {  // 24 bytes: normals and albedo packed as the files store them
    float start, end;
    uint32_t n_start, n_end;  // packNormalOct16
    uint32_t a_start, a_end;  // packAlbedo
};

struct Scratch {
    std::vector<libtrace::Hit> hits[16];  // one per ray of a 4 x 4 packet
    std::vector<Interval> intervals;
};

// The order texels of a tile are traced and stored in: 4 x 4 blocks (one Embree packet each), row-major
// within a block. The fill step replays it to find each texel's intervals.
template <typename Fn>
void forEachTexelInBlockOrder(const libtrace::TileRect& r, Fn&& fn) {
    for (int by = r.y0; by < r.y1; by += 4)
        for (int bx = r.x0; bx < r.x1; bx += 4)
            for (int y = by; y < std::min(by + 4, r.y1); ++y)
                for (int x = bx; x < std::min(bx + 4, r.x1); ++x) fn(x, y);
}

// Traces a tile block by block; fn(x, y, ray, hits) is called per texel in block order.
template <typename Fn>
void traceTile(const libtrace::Scene& scene, const glm::ivec3& uvw, int res, const libtrace::TileRect& r,
               Scratch& sc, Fn&& fn) {
    libtrace::Ray rays[16];
    for (int by = r.y0; by < r.y1; by += 4)
        for (int bx = r.x0; bx < r.x1; bx += 4) {
            int n = 0, xs[16], ys[16];
            for (int y = by; y < std::min(by + 4, r.y1); ++y)
                for (int x = bx; x < std::min(bx + 4, r.x1); ++x) {
                    rays[n] = texelRay(uvw, res, x, y);
                    xs[n] = x;
                    ys[n] = y;
                    ++n;
                }
            scene.allHits16(rays, n, sc.hits);
            for (int k = 0; k < n; ++k) fn(xs[k], ys[k], rays[k], sc.hits[k]);
        }
}

struct TileData {
    std::vector<uint16_t> count;  // intervals per texel of the tile, row-major in the tile
    std::vector<StoredInterval> intervals;
};

class Progress {
  public:
    Progress(const BakeSettings& s, std::string stage, uint64_t total)
        : s_(s), stage_(std::move(stage)), total_(total) {}
    // False once the callback asked to cancel: the caller stops its loop, then calls check().
    bool add(uint64_t n) {
        if (!s_.progress || total_ == 0) return !cancelled_;
        const uint64_t before = done_.fetch_add(n);
        const uint64_t step = std::max<uint64_t>(total_ / 100, 1);
        if ((before + n) / step == before / step && before + n != total_) return !cancelled_;
        // Report the count as it is under the lock, and never less than already reported: workers finish
        // their tiles in any order.
        std::lock_guard<std::mutex> lock(mutex_);
        const uint64_t now = std::max(done_.load(), reported_);
        reported_ = now;
        if (!cancelled_ && !s_.progress(stage_, double(now) / double(total_))) cancelled_ = true;
        return !cancelled_;
    }
    void check() const {
        if (cancelled_) throw Error(ErrorCode::Cancelled, "", "the bake was cancelled (" + stage_ + ")");
    }

  private:
    const BakeSettings& s_;
    std::string stage_;
    uint64_t total_;
    std::atomic<uint64_t> done_{0};
    uint64_t reported_ = 0;
    std::atomic<bool> cancelled_{false};
    std::mutex mutex_;
};

// What every texel's trace needs to know.
struct TraceSpec {
    glm::ivec3 uvw;
    int res = 0;
    ShellRule shell;
    bool normals = false, albedo = false;
};



// axis_choice.cpp: the surface-orientation survey, the axes, the axis (by trial bakes).
void addOrientation(const libtrace::Mesh& m, AxesChoice& c);
void finishSurvey(AxesChoice& c);
void chooseAxes(int primary, const BakeSettings& s, AxesChoice& c);
int chooseAxis(const libtrace::Scene& scene, const BakeSettings& s, const ShellRule& shell, size_t cap_intervals,
               std::vector<AxisProbe>& probes);
int chooseAxisOverFrames(std::unique_ptr<libtrace::Scene>& scene, libtrace::Mesh& moving, const libtrace::Mesh& first,
                         int frame_count, const std::function<void(int, libtrace::Mesh&)>& pose,
                         const libtrace::Placement& placement, const BakeSettings& s, const ShellRule& shell,
                         size_t cap_intervals, std::vector<AxisProbe>& probes);

// trace.cpp: one frame along one axis, every texel's intervals kept per tile in block order.
void traceFrame(const libtrace::Scene& scene, const TraceSpec& t, const std::string& stage, const BakeSettings& s,
                std::vector<TileData>& tiles, BakeStats& fst);
void addTraceStats(BakeStats& total, const BakeStats& f);

// fill.cpp: the layer count over every frame, then a frame's layer stack (its tiles freed as they are read).
int layerCount(const std::vector<std::vector<TileData>>& frame_tiles, const BakeSettings& s, BakeStats& stats,
               std::vector<BakeStats>& frame_stats);
uint64_t fillFrame(std::vector<TileData>& tiles, const TraceSpec& t, int layers, DepthFormat format, LayerStack& st);

}  // namespace libbake::detail
