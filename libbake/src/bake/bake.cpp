#include "libbake/bake.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include "libbake/bake_options.h"
#include "libbake/error.h"
#include "libbake/system.h"
#include "libbake/winding_intervals.h"
#include "libtrace/scene.h"
#include "libtrace/tiles.h"

namespace libbake {

namespace {

constexpr int kTile = 32;

struct StoredInterval {  // 24 bytes: normals and albedo packed as the files store them
    float start, end;
    uint32_t n_start, n_end;  // packNormalOct16
    uint32_t a_start, a_end;  // packAlbedo
};

libtrace::Ray texelRay(const glm::ivec3& uvw, int res, int x, int y) {
    libtrace::Ray ray;
    ray.origin = glm::vec3(0.0f);
    ray.origin[uvw.x] = (float(x) + 0.5f) / float(res);
    ray.origin[uvw.y] = (float(y) + 0.5f) / float(res);
    ray.origin[uvw.z] = 0.0f;
    ray.dir = glm::vec3(0.0f);
    ray.dir[uvw.z] = 1.0f;
    ray.tnear = 0.0f;
    ray.tfar = 1.0f;
    return ray;
}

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

void checkRanges(const BakeSettings& s) {
    auto usage = [](const std::string& why) { throw Error(ErrorCode::Usage, "", why); };
    if (s.resolution < 1 || s.resolution > 16384)
        usage("resolution " + std::to_string(s.resolution) + " is out of range (1 to 16384)");
    if (s.layers && (*s.layers < 2 || *s.layers > 64 || *s.layers % 2))
        usage("layers " + std::to_string(*s.layers) + " must be auto or an even count from 2 to 64");
    if (s.max_layers < 2 || s.max_layers > 64 || s.max_layers % 2)
        usage("the layer cap " + std::to_string(s.max_layers) + " must be an even count from 2 to 64");
    if (s.axis && (*s.axis < 0 || *s.axis > 2)) usage("axis must be auto, x, y or z");
    if (s.axes_count && (*s.axes_count < 1 || *s.axes_count > 3)) usage("the axis count must be auto, 1, 2 or 3");
    if (s.axes_list.size() > 3) usage("at most three bake axes (x, y, z)");
    for (size_t k = 0; k < s.axes_list.size(); ++k) {
        if (s.axes_list[k] < 0 || s.axes_list[k] > 2) usage("bake axes must be x, y or z");
        for (size_t j = 0; j < k; ++j)
            if (s.axes_list[j] == s.axes_list[k])
                usage(std::string("the axis list names ") + axisName(s.axes_list[k]) + " twice");
    }
    if (!s.axes_list.empty() && s.axis && *s.axis != s.axes_list.front())
        usage(std::string("the primary axis ") + axisName(*s.axis) + " is not the first of the axis list " +
              axesName(s));
    if (!(s.low_density_limit >= 0.0 && s.low_density_limit <= 1.0))
        usage("the low-density share must be 0 to 1");
    if (!(s.shell_thickness > 0.0f) || s.shell_thickness > 64.0f)
        usage("shell thickness must be above 0 and at most 64 texels");
    // The volume's half size is R / (1 - 2 padding / resolution): the padding must leave texels inside.
    if (s.padding_texels < 1 || int64_t(s.padding_texels) * 2 >= int64_t(s.resolution))
        usage("padding of " + std::to_string(s.padding_texels) + " texels does not fit resolution " +
              std::to_string(s.resolution));
}

}  // namespace

AtlasLayout layoutFrames(int frames, int tile, int gutter) {
    AtlasLayout l;
    l.tile = tile;
    l.gutter = gutter;
    l.frames = frames;
    l.cols = std::max(1, int(std::ceil(std::sqrt(double(frames)))));
    l.rows = (frames + l.cols - 1) / l.cols;
    if (l.width() > 16384 || l.height() > 16384)
        throw Error(ErrorCode::TooLarge, "",
                    std::to_string(frames) + " frames of " + std::to_string(tile) + "^2 (gutter " +
                        std::to_string(gutter) + ") need a " + std::to_string(l.width()) + " x " +
                        std::to_string(l.height()) +
                        " atlas; the limit is 16384 (fewer frames or a lower resolution)");
    return l;
}

LayerStack tileFrames(const std::vector<LayerStack>& frames, const AtlasLayout& l) {
    LayerStack a;
    if (frames.empty()) return a;
    const LayerStack& f0 = frames.front();
    a.resolution = f0.resolution;
    a.layers = f0.layers;
    a.width = l.width();
    a.height = l.height();
    const size_t n = size_t(a.width) * size_t(a.height) * size_t(a.layers);
    a.depth.assign(n, 1.0f);
    if (!f0.normal.empty()) a.normal.assign(n, 0u);
    if (!f0.albedo.empty()) a.albedo.assign(n, 0u);
    for (size_t k = 0; k < frames.size(); ++k) {
        const LayerStack& f = frames[k];
        const glm::ivec2 o = l.origin(int(k));
        for (int layer = 0; layer < a.layers; ++layer)
            for (int y = 0; y < f.resolution; ++y) {
                const size_t src = f.index(layer, 0, y), dst = a.index(layer, o.x, o.y + y);
                std::copy_n(&f.depth[src], size_t(f.resolution), &a.depth[dst]);
                if (!a.normal.empty()) std::copy_n(&f.normal[src], size_t(f.resolution), &a.normal[dst]);
                if (!a.albedo.empty()) std::copy_n(&f.albedo[src], size_t(f.resolution), &a.albedo[dst]);
            }
    }
    return a;
}


uint64_t estimateBakeBytes(const BakeSettings& s, int frames, int axes) {
    const uint64_t texels = uint64_t(s.resolution) * uint64_t(s.resolution);
    const uint64_t cap = uint64_t(s.layers.value_or(s.max_layers));
    // Intervals held while tracing (assume the cap is reached), the layer stack, the encoded images.
    const uint64_t tracing = texels * (cap / 2) * sizeof(StoredInterval) + texels * sizeof(uint16_t);
    const uint64_t stack = texels * cap * (sizeof(float) + sizeof(glm::vec3) + sizeof(glm::vec4));
    const uint64_t images = texels * cap * 16;
    return ((tracing + stack) * uint64_t(std::max(frames, 1)) + images * uint64_t(std::max(frames, 1))) *
           uint64_t(std::max(axes, 1));
}

namespace {

// The memory guard for `axes` layer stacks per frame.
void checkMemory(const BakeSettings& s, int frames, int axes) {
    const uint64_t need = estimateBakeBytes(s, frames, axes), have = availableMemoryBytes();
    if (need > have / 10 * 8)
        throw Error(ErrorCode::TooLarge, "",
                    "a " + std::to_string(s.resolution) + "^2 bake" +
                        (axes > 1 ? " along " + std::to_string(axes) + " axes" : std::string()) +
                        (frames > 1 ? " of " + std::to_string(frames) + " frames" : std::string()) +
                        " with up to " + std::to_string(s.layers.value_or(s.max_layers)) +
                        " layers needs about " + std::to_string(need >> 20) + " MiB; " +
                        std::to_string(have >> 20) +
                        " MiB are available (lower the resolution or the layer cap" +
                        (frames > 1 ? std::string(", or bake fewer frames)") : std::string(")")));
}

}  // namespace

void validateSettings(const BakeSettings& s, int frames) {
    checkRanges(s);
    // Auto axes are checked again once chosen (the count is known only then).
    checkMemory(s, frames, s.axes_list.empty() ? s.axes_count.value_or(1) : int(s.axes_list.size()));
}

BakeResult bake(const libtrace::Mesh& mesh, const BakeSettings& s) {
    return bakeFrames(mesh, 1, {}, {0.0}, s);
}

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The surface-orientation survey for the axes choice, as seen along each world axis j (what a view from
// there sees: each triangle's area weighted by |n_j|): the projected area, and per set of bake axes the
// projected area that set samples at less than half density (geometric normals; degenerate triangles
// count nothing).
void addOrientation(const libtrace::Mesh& m, AxesChoice& c) {
    for (const glm::uvec3& t : m.triangles) {
        const glm::dvec3 e = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
        const double len = glm::length(e);
        if (!(len > 0.0) || !std::isfinite(len)) continue;
        const glm::dvec3 n = glm::abs(e / len);
        c.area += 0.5 * len;
        for (int j = 0; j < 3; ++j) c.projected[j] += 0.5 * len * n[j];
        for (int set = 1; set < 8; ++set) {
            double best = 0.0;
            for (int a = 0; a < 3; ++a)
                if (set & (1 << a)) best = std::max(best, n[a]);
            if (best < 0.5)
                for (int j = 0; j < 3; ++j) c.low_projected[set][j] += 0.5 * len * n[j];
        }
    }
}

// The shares auto decides on: per set, the largest share of what a view along a world axis sees that
// the set samples below half density.
void finishSurvey(AxesChoice& c) {
    for (int set = 1; set < 8; ++set) {
        c.low_share[set] = 0.0;
        for (int j = 0; j < 3; ++j)
            if (c.projected[j] > 0.0)
                c.low_share[set] = std::max(c.low_share[set], c.low_projected[set][j] / c.projected[j]);
    }
}

// Stage 1, the volume: the given sphere, the mesh's bounding sphere, or for an animation the bounding
// sphere of every frame's positions together, so frames do not swim. Surveys the surface's orientation
// on the way (every frame when the axes are chosen automatically or frames are posed anyway, else the
// first).
Volume frameVolume(const libtrace::Mesh& first, int frame_count,
                   const std::function<void(int, libtrace::Mesh&)>& pose, const BakeSettings& s, double padding,
                   AxesChoice& survey) {
    const bool decide = s.axes_list.empty() && s.axes_count != 1;
    const bool bounds = !s.sphere && frame_count > 1;
    addOrientation(first, survey);
    survey.frames_surveyed = 1;
    libtrace::Mesh all;
    if (bounds) {
        all.positions = first.positions;
        all.triangles = first.triangles;
    }
    if (frame_count > 1 && (bounds || decide)) {
        libtrace::Mesh posed = first;
        for (int k = 1; k < frame_count; ++k) {
            pose(k, posed);
            addOrientation(posed, survey);
            ++survey.frames_surveyed;
            if (bounds) {
                const uint32_t base = uint32_t(all.positions.size());
                all.positions.insert(all.positions.end(), posed.positions.begin(), posed.positions.end());
                for (const glm::uvec3& t : posed.triangles) all.triangles.push_back(t + glm::uvec3(base));
            }
            if (s.progress && !s.progress("frame bounds", double(k + 1) / frame_count))
                throw Error(ErrorCode::Cancelled, "", "the bake was cancelled (frame bounds)");
        }
    }
    finishSurvey(survey);
    if (s.sphere) return makeVolume(*s.sphere, padding);
    return makeVolume(boundingSphere(bounds ? all : first), padding);
}

// Stage 2b, the axes: the list asked for; or the primary, then (a count) the axes that leave the least
// area below half density, or (auto) such axes while more than the limit is left.
void chooseAxes(int primary, const BakeSettings& s, AxesChoice& c) {
    c.limit = s.low_density_limit;
    if (!s.axes_list.empty()) {
        c.axes = s.axes_list;
        c.reason = "the axes asked for";
        return;
    }
    c.automatic = !s.axes_count;
    c.axes = {primary};
    int set = 1 << primary;
    while (c.axes.size() < 3 && (c.automatic ? c.low_share[set] > c.limit : int(c.axes.size()) < *s.axes_count)) {
        int best = -1;
        for (int a : {2, 1, 0})
            if (!(set & (1 << a)) && (best < 0 || c.low_share[set | (1 << a)] < c.low_share[set | (1 << best)]))
                best = a;
        c.axes.push_back(best);
        set |= 1 << best;
    }
    std::ostringstream why;
    why.precision(3);
    if (c.automatic)
        why << (c.axes.size() == 1 ? "one axis" : std::to_string(c.axes.size()) + " axes") << " leave "
            << 100.0 * c.low_share[set] << "% of what a view along x, y or z sees below half density (limit "
            << 100.0 * c.limit << "%" << (c.axes.size() == 3 ? "; three axes leave none" : "") << ")";
    else
        why << *s.axes_count << (*s.axes_count == 1 ? " axis" : " axes") << " asked for; they leave "
            << 100.0 * c.low_share[set] << "% of what a view along x, y or z sees below half density";
    c.reason = why.str();
}

// One trial bake along `axis` at `res`: coverage and depth complexity, no surface data.
AxisProbe probeAxis(const libtrace::Scene& scene, int axis, int res, float shell, size_t cap_intervals,
                    const BakeSettings& s) {
    const glm::ivec3 uvw = uvwAxes(Axis(axis));
    std::atomic<uint64_t> truncated{0}, covered{0}, boundaries{0};
    std::atomic<int> maxc{0};
    Progress progress(s, std::string("probe axis ") + axisName(axis), uint64_t(res) * uint64_t(res));
    tbb::enumerable_thread_specific<Scratch> scratch;
    libtrace::forEachTile(res, res, kTile, [&](const libtrace::TileRect& r) {
        Scratch& sc = scratch.local();
        IntervalStats ist;
        uint64_t tr = 0, cov = 0, bnd = 0;
        int mc = 0;
        traceTile(scene, uvw, res, r, sc, [&](int, int, const libtrace::Ray&, const std::vector<libtrace::Hit>& hits) {
            windingIntervals(hits, shell, sc.intervals, ist);
            const size_t n = sc.intervals.size();
            if (n) ++cov;
            if (n > cap_intervals) ++tr;
            bnd += 2 * n;
            mc = std::max(mc, int(2 * n));
        });
        truncated += tr;
        covered += cov;
        boundaries += bnd;
        for (int cur = maxc.load(); mc > cur && !maxc.compare_exchange_weak(cur, mc);) {
        }
        return progress.add(uint64_t(r.x1 - r.x0) * uint64_t(r.y1 - r.y0));
    });
    progress.check();
    AxisProbe p;
    p.axis = axis;
    p.resolution = res;
    p.truncated_texels = truncated;
    p.max_depth_complexity = maxc;
    p.covered_texels = covered;
    p.mean_depth_complexity = covered ? double(boundaries) / double(covered) : 0.0;
    return p;
}

// Stage 2, the axis: trial bakes at a low resolution along each axis. An axis that sees a part edge-on
// loses it when it is thinner than a texel, however simple its layers are (measured: AlphaBlendModeTest's
// backdrop vanishes baked along y, which covers 55% of what z covers): only axes covering at least 90% of
// the best axis's texels compete; among them the fewest truncated texels, then the lowest maximum depth
// complexity, then the lowest mean; ties prefer z, then y, then x.
int pickAxis(const std::vector<AxisProbe>& probes) {
    uint64_t best_cover = 0;
    for (const AxisProbe& p : probes) best_cover = std::max(best_cover, p.covered_texels);
    auto key = [](const AxisProbe& p) {
        return std::make_tuple(p.truncated_texels, p.max_depth_complexity, p.mean_depth_complexity, -p.axis);
    };
    const AxisProbe* best = nullptr;
    for (const AxisProbe& p : probes)
        if (10 * p.covered_texels >= 9 * best_cover && (!best || key(p) < key(*best))) best = &p;
    return best->axis;
}

int chooseAxis(const libtrace::Scene& scene, const BakeSettings& s, float shell, size_t cap_intervals,
               std::vector<AxisProbe>& probes) {
    if (s.axis) return *s.axis;
    const int pres = std::min(s.resolution, std::max(8, s.probe_resolution));
    for (int a = 0; a < 3; ++a) probes.push_back(probeAxis(scene, a, pres, shell, cap_intervals, s));
    return pickAxis(probes);
}

// The frames an animation's axis is judged on: up to 8, spread evenly from the first to the last.
std::vector<int> probeFrames(int frame_count) {
    std::vector<int> out;
    const int n = std::min(frame_count, 8);
    for (int j = 0; j < n; ++j) {
        const int k = n == 1 ? 0 : int(std::lround(double(j) * (frame_count - 1) / (n - 1)));
        if (out.empty() || out.back() != k) out.push_back(k);
    }
    return out;
}

// For an animation, the trial bakes summed over probeFrames (covered and truncated texels added, the
// largest maximum complexity, the mean weighted by coverage): an axis is judged on what the clip does,
// not its rest pose. The mesh and scene are back at frame 0 afterwards.
int chooseAxisOverFrames(std::unique_ptr<libtrace::Scene>& scene, libtrace::Mesh& moving, const libtrace::Mesh& first,
                         int frame_count, const std::function<void(int, libtrace::Mesh&)>& pose,
                         const libtrace::Placement& placement, const BakeSettings& s, float shell,
                         size_t cap_intervals, std::vector<AxisProbe>& probes) {
    if (s.axis || frame_count < 2) return chooseAxis(*scene, s, shell, cap_intervals, probes);
    const int pres = std::min(s.resolution, std::max(8, s.probe_resolution));
    probes.clear();
    for (int a = 0; a < 3; ++a) {
        probes.push_back(AxisProbe{});
        probes.back().axis = a;
        probes.back().resolution = pres;
    }
    auto update = [&] {
        if (s.refit) scene->refit();
        else scene = std::make_unique<libtrace::Scene>(moving, placement);
    };
    for (int k : probeFrames(frame_count)) {
        if (k > 0) {
            pose(k, moving);
            update();
        }
        for (int a = 0; a < 3; ++a) {
            const AxisProbe p = probeAxis(*scene, a, pres, shell, cap_intervals, s);
            AxisProbe& sum = probes[size_t(a)];
            const double boundaries = sum.mean_depth_complexity * double(sum.covered_texels) +
                                      p.mean_depth_complexity * double(p.covered_texels);
            sum.covered_texels += p.covered_texels;
            sum.truncated_texels += p.truncated_texels;
            sum.max_depth_complexity = std::max(sum.max_depth_complexity, p.max_depth_complexity);
            sum.mean_depth_complexity = sum.covered_texels ? boundaries / double(sum.covered_texels) : 0.0;
        }
    }
    moving = first;  // back to frame 0 for the trace
    update();
    return pickAxis(probes);
}

// What every texel's trace needs to know.
struct TraceSpec {
    glm::ivec3 uvw;
    int res = 0;
    float shell = 0.0f;
    bool normals = false, albedo = false;
};

// Entry normals face the ray's origin, exit normals face away. Shading normals are first put on their
// triangle's side; a thin shell uses one surface for both ends, so one of them flips.
glm::vec3 orientNormal(const libtrace::SurfacePoint& p, const libtrace::Ray& ray, bool entry) {
    const glm::vec3 n = glm::dot(p.normal, p.geometric_normal) < 0.0f ? -p.normal : p.normal;
    const float g = glm::dot(p.geometric_normal, ray.dir);
    return (entry ? g > 0.0f : g < 0.0f) ? -n : n;
}

// One interval with its surface data at both ends, packed as the files store it.
StoredInterval storeInterval(const libtrace::Scene& scene, const TraceSpec& t, const libtrace::Ray& ray,
                             const std::vector<libtrace::Hit>& hits, const Interval& iv) {
    StoredInterval st{iv.start, iv.end, 0, 0, 0, 0};
    if (!t.normals && !t.albedo) return st;
    const libtrace::SurfacePoint ps = scene.surface(ray, hits[iv.start_hit]), pe = scene.surface(ray, hits[iv.end_hit]);
    if (t.normals) {
        st.n_start = packNormalOct16(orientNormal(ps, ray, true));
        st.n_end = packNormalOct16(orientNormal(pe, ray, false));
    }
    if (t.albedo) {
        st.a_start = packAlbedo(ps.albedo);
        st.a_end = packAlbedo(pe.albedo);
    }
    return st;
}

// Stage 3, the trace: every texel's intervals at full resolution, kept per tile in block order.
void traceFrame(const libtrace::Scene& scene, const TraceSpec& t, const std::string& stage, const BakeSettings& s,
                std::vector<TileData>& tiles, BakeStats& fst) {
    std::atomic<uint64_t> hits{0}, open_hits{0}, open_texels{0}, widened{0}, back_first{0};
    Progress progress(s, stage, uint64_t(t.res) * uint64_t(t.res));
    tbb::enumerable_thread_specific<Scratch> scratch;
    const int tiles_x = (t.res + kTile - 1) / kTile;
    const auto t0 = std::chrono::steady_clock::now();
    libtrace::forEachTile(t.res, t.res, kTile, [&](const libtrace::TileRect& r) {
        Scratch& sc = scratch.local();
        TileData& td = tiles[size_t(r.y0 / kTile) * size_t(tiles_x) + size_t(r.x0 / kTile)];
        td.count.assign(size_t(r.x1 - r.x0) * size_t(r.y1 - r.y0), 0);
        td.intervals.reserve(td.count.size());
        uint64_t nh = 0, oh = 0, ot = 0, wd = 0, bf = 0;
        size_t texel = 0;  // block order, see forEachTexelInBlockOrder
        traceTile(scene, t.uvw, t.res, r, sc,
                  [&](int, int, const libtrace::Ray& ray, const std::vector<libtrace::Hit>& found) {
                      IntervalStats ist;
                      windingIntervals(found, t.shell, sc.intervals, ist);
                      nh += found.size();
                      oh += ist.unmatched_hits;
                      bf += !found.empty() && !found.front().front;
                      ot += ist.unmatched_hits ? 1 : 0;
                      wd += ist.widened;
                      const size_t n = std::min<size_t>(sc.intervals.size(), 65535);
                      td.count[texel++] = uint16_t(n);
                      for (size_t k = 0; k < n; ++k)
                          td.intervals.push_back(storeInterval(scene, t, ray, found, sc.intervals[k]));
                  });
        hits += nh;
        open_hits += oh;
        open_texels += ot;
        widened += wd;
        back_first += bf;
        return progress.add(uint64_t(r.x1 - r.x0) * uint64_t(r.y1 - r.y0));
    });
    progress.check();
    fst.trace_seconds = secondsSince(t0);
    fst.texels = uint64_t(t.res) * uint64_t(t.res);
    fst.hits = hits;
    fst.open_surface_hits = open_hits;
    fst.open_surface_texels = open_texels;
    fst.widened_intervals = widened;
    fst.back_face_first_texels = back_first;
}

void addTraceStats(BakeStats& total, const BakeStats& f) {
    total.trace_seconds += f.trace_seconds;
    total.texels += f.texels;
    total.hits += f.hits;
    total.open_surface_hits += f.open_surface_hits;
    total.open_surface_texels += f.open_surface_texels;
    total.widened_intervals += f.widened_intervals;
    total.back_face_first_texels += f.back_face_first_texels;
}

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

}  // namespace

namespace {

// One axis's share of the bake: where its rays run, its tiles per frame, its statistics.
struct AxisWork {
    TraceSpec spec;
    std::vector<std::vector<TileData>> tiles;  // per frame
    BakeStats stats;
    std::vector<BakeStats> frame_stats;
    std::vector<LayerStack> frames;
};

// Stages 4 and 5 for one axis: its layer count over every frame, then its stacks.
void fillAxis(AxisWork& w, const BakeSettings& s) {
    const int layers = layerCount(w.tiles, s, w.stats, w.frame_stats);
    w.frames.resize(w.tiles.size());
    for (size_t k = 0; k < w.tiles.size(); ++k) {
        const uint64_t truncated = fillFrame(w.tiles[k], w.spec, layers, s.depth_format, w.frames[k]);
        w.frame_stats[k].truncated_texels = truncated;
        w.stats.truncated_texels += truncated;
    }
}

// Stage 3 for frame k along every axis.
void traceAxes(const libtrace::Scene& scene, int k, int frame_count, size_t tile_count, const BakeSettings& s,
               const std::vector<int>& axes, std::vector<AxisWork>& work) {
    for (size_t a = 0; a < work.size(); ++a) {
        AxisWork& w = work[a];
        w.tiles[size_t(k)].resize(tile_count);
        std::string name =
            frame_count > 1 ? "frame " + std::to_string(k + 1) + "/" + std::to_string(frame_count) : "trace";
        if (work.size() > 1) name += std::string(" along ") + axisName(axes[a]);
        traceFrame(scene, w.spec, name, s, w.tiles[size_t(k)], w.frame_stats[size_t(k)]);
        addTraceStats(w.stats, w.frame_stats[size_t(k)]);
    }
}

// Every axis's stacks and statistics into the result, the primary first.
void moveAxes(std::vector<AxisWork>& work, BakeResult& result) {
    for (size_t a = 0; a < work.size(); ++a) {
        AxisBake ab;
        ab.axis = Axis(result.axes_choice.axes[a]);
        ab.frames = std::move(work[a].frames);
        ab.stats = work[a].stats;
        ab.frame_stats = std::move(work[a].frame_stats);
        result.axes.push_back(std::move(ab));
    }
}

}  // namespace

BakeResult bakeFrames(const libtrace::Mesh& first, int frame_count,
                      const std::function<void(int, libtrace::Mesh&)>& pose, const std::vector<double>& times,
                      const BakeSettings& s) {
    validateSettings(s, frame_count);
    if (frame_count < 1) throw Error(ErrorCode::Usage, "", "an animation needs at least one frame");
    // Frame 0 is traced from `first` itself; later frames pose a copy in place (same topology).
    std::unique_ptr<libtrace::Mesh> moving;
    if (frame_count > 1) moving = std::make_unique<libtrace::Mesh>(first);
    const libtrace::Mesh& mesh = moving ? *moving : first;
    const auto t0 = std::chrono::steady_clock::now();
    auto stage = t0;
    BakeResult result;
    const int res = s.resolution;
    const double padding = std::max(double(s.padding_texels) / res, 2.0 * depthQuantum(s.depth_format));
    result.volume = frameVolume(first, frame_count, pose, s, padding, result.axes_choice);
    result.times.volume_seconds = secondsSince(stage);

    stage = std::chrono::steady_clock::now();
    const float shell = result.shell_thickness = s.shell_thickness / float(res);
    auto scene = std::make_unique<libtrace::Scene>(mesh, result.volume.placement(), frame_count > 1 && s.refit);
    result.times.bvh_seconds = secondsSince(stage);
    result.times.degenerate_triangles = scene->stats().degenerate_triangles;

    stage = std::chrono::steady_clock::now();
    const size_t cap_intervals = size_t(s.layers.value_or(s.max_layers)) / 2;
    BakeSettings primary = s;
    if (!s.axes_list.empty()) primary.axis = s.axes_list.front();
    result.volume.axis =
        Axis(moving ? chooseAxisOverFrames(scene, *moving, first, frame_count, pose, result.volume.placement(), primary,
                                           shell, cap_intervals, result.probes)
                    : chooseAxis(*scene, primary, shell, cap_intervals, result.probes));
    chooseAxes(int(result.volume.axis), s, result.axes_choice);
    if (s.axes_list.empty() && !s.axes_count) checkMemory(s, frame_count, int(result.axes_choice.axes.size()));
    result.times.probe_seconds = secondsSince(stage);

    result.has_normals = s.normals;
    result.has_albedo = s.albedo && mesh.hasColor();
    const size_t tile_count = size_t((res + kTile - 1) / kTile) * size_t((res + kTile - 1) / kTile);
    std::vector<AxisWork> work(result.axes_choice.axes.size());
    for (size_t a = 0; a < work.size(); ++a) {
        work[a].spec = {uvwAxes(Axis(result.axes_choice.axes[a])), res, shell, result.has_normals, result.has_albedo};
        work[a].tiles.resize(size_t(frame_count));
        work[a].frame_stats.resize(size_t(frame_count));
    }
    for (int k = 0; k < frame_count; ++k) {
        if (k > 0) {
            const auto p0 = std::chrono::steady_clock::now();
            pose(k, *moving);
            const auto b0 = std::chrono::steady_clock::now();
            result.times.pose_seconds += std::chrono::duration<double>(b0 - p0).count();
            if (s.refit)
                scene->refit();
            else
                scene = std::make_unique<libtrace::Scene>(*moving, result.volume.placement());
            result.times.bvh_update_seconds += secondsSince(b0);
        }
        traceAxes(*scene, k, frame_count, tile_count, s, result.axes_choice.axes, work);
    }

    stage = std::chrono::steady_clock::now();
    for (AxisWork& w : work) fillAxis(w, s);
    moveAxes(work, result);
    result.frame_times = times;
    result.frame_times.resize(size_t(frame_count), 0.0);
    result.times.fill_seconds = secondsSince(stage);
    result.seconds = secondsSince(t0);
    return result;
}

}  // namespace libbake
