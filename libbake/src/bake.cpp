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

#include "libbake/error.h"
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
    void add(uint64_t n) {
        if (!s_.progress || total_ == 0) return;
        const uint64_t before = done_.fetch_add(n);
        const uint64_t step = std::max<uint64_t>(total_ / 100, 1);
        if ((before + n) / step == before / step && before + n != total_) return;
        // Report the count as it is under the lock, and never less than already reported: workers finish
        // their tiles in any order.
        std::lock_guard<std::mutex> lock(mutex_);
        const uint64_t now = std::max(done_.load(), reported_);
        reported_ = now;
        s_.progress(stage_, double(now) / double(total_));
    }

  private:
    const BakeSettings& s_;
    std::string stage_;
    uint64_t total_;
    std::atomic<uint64_t> done_{0};
    uint64_t reported_ = 0;
    std::mutex mutex_;
};

void checkRanges(const BakeSettings& s) {
    auto usage = [](const std::string& why) { throw Error(ErrorCode::Usage, "", why); };
    if (s.resolution < 1 || s.resolution > 16384)
        usage("resolution " + std::to_string(s.resolution) + " is out of range (1 to 16384)");
    if (s.layers != 0 && (s.layers < 2 || s.layers > 64 || s.layers % 2))
        usage("layers " + std::to_string(s.layers) + " must be auto or an even count from 2 to 64");
    if (s.max_layers < 2 || s.max_layers > 64 || s.max_layers % 2)
        usage("max-layers " + std::to_string(s.max_layers) + " must be an even count from 2 to 64");
    if (s.axis < -1 || s.axis > 2) usage("axis must be auto, x, y or z");
    if (!(s.shell_thickness > 0.0f) || s.shell_thickness > 64.0f)
        usage("shell thickness must be above 0 and at most 64 texels");
    if (s.padding_texels < 1 || s.padding_texels * 4 >= s.resolution + 4)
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
                        " atlas; the limit is 16384 (fewer --frames or a lower --resolution)");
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

uint64_t availableMemoryBytes() {
    std::ifstream f("/proc/meminfo");
    std::string key;
    uint64_t value = 0;
    std::string unit;
    while (f >> key >> value >> unit)
        if (key == "MemAvailable:") return value * 1024;
    return uint64_t(8) << 30;
}

uint64_t estimateBakeBytes(const BakeSettings& s, int frames) {
    const uint64_t texels = uint64_t(s.resolution) * uint64_t(s.resolution);
    const uint64_t cap = uint64_t(s.layers ? s.layers : s.max_layers);
    // Intervals held while tracing (assume the cap is reached), the layer stack, the encoded images.
    const uint64_t tracing = texels * (cap / 2) * sizeof(StoredInterval) + texels * sizeof(uint16_t);
    const uint64_t stack = texels * cap * (sizeof(float) + sizeof(glm::vec3) + sizeof(glm::vec4));
    const uint64_t images = texels * cap * 16;
    return (tracing + stack) * uint64_t(std::max(frames, 1)) + images * uint64_t(std::max(frames, 1));
}

void validateSettings(const BakeSettings& s, int frames) {
    checkRanges(s);
    const uint64_t need = estimateBakeBytes(s, frames), have = availableMemoryBytes();
    if (need > have / 10 * 8)
        throw Error(ErrorCode::TooLarge, "",
                    "a " + std::to_string(s.resolution) + "^2 bake" +
                        (frames > 1 ? " of " + std::to_string(frames) + " frames" : std::string()) +
                        " with up to " + std::to_string(s.layers ? s.layers : s.max_layers) +
                        " layers needs about " + std::to_string(need >> 20) + " MiB; " +
                        std::to_string(have >> 20) +
                        " MiB are available (lower --resolution or --max-layers" +
                        (frames > 1 ? std::string(", or fewer --frames)") : std::string(")")));
}

BakeResult bake(const libtrace::Mesh& mesh, const BakeSettings& s) {
    return bakeFrames(mesh, 1, {}, {0.0}, s);
}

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
    BakeResult result;
    const int res = s.resolution;
    const double padding = std::max(double(s.padding_texels) / res, 2.0 * depthQuantum(s.depth_format));
    auto lap = [clock = std::chrono::steady_clock::now()]() mutable {
        auto now = std::chrono::steady_clock::now();
        double d = std::chrono::duration<double>(now - clock).count();
        clock = now;
        return d;
    };
    if (s.has_sphere) {
        result.volume = makeVolume(s.sphere, padding);
    } else if (frame_count == 1) {
        result.volume = makeVolume(boundingSphere(mesh), padding);
    } else {
        // One volume for every frame (their union's bounding sphere), so frames do not swim.
        libtrace::Mesh all;
        all.positions = first.positions;
        all.triangles = first.triangles;
        libtrace::Mesh posed = first;
        for (int k = 1; k < frame_count; ++k) {
            pose(k, posed);
            const uint32_t base = uint32_t(all.positions.size());
            all.positions.insert(all.positions.end(), posed.positions.begin(), posed.positions.end());
            for (const glm::uvec3& t : posed.triangles) all.triangles.push_back(t + glm::uvec3(base));
            if (s.progress) s.progress("frame bounds", double(k + 1) / frame_count);
        }
        result.volume = makeVolume(boundingSphere(all), padding);
    }
    result.stats.volume_seconds = lap();
    const float h = s.shell_thickness / float(res);
    result.shell_thickness = h;
    auto scene_ptr =
        std::make_unique<libtrace::Scene>(mesh, result.volume.placement(), frame_count > 1 && s.refit);
    libtrace::Scene* scene_raw = scene_ptr.get();
    const libtrace::Scene& scene = *scene_raw;
    result.stats.bvh_seconds = lap();
    result.stats.degenerate_triangles = scene.stats().degenerate_triangles;
    const size_t cap_intervals = size_t(s.layers ? s.layers : s.max_layers) / 2;

    // Automatic axis: trial bakes at a low resolution, keep the axis with the fewest truncated texels,
    // then the lowest maximum depth complexity, then the lowest mean.
    int axis = s.axis;
    if (axis < 0) {
        const int pres = std::min(res, std::max(8, s.probe_resolution));
        for (int a = 0; a < 3; ++a) {
            const glm::ivec3 uvw = uvwAxes(Axis(a));
            std::atomic<uint64_t> truncated{0}, covered{0}, boundaries{0};
            std::atomic<int> maxc{0};
            Progress progress(s, std::string("probe axis ") + axisName(a), uint64_t(pres) * uint64_t(pres));
            tbb::enumerable_thread_specific<Scratch> scratch;
            libtrace::forEachTile(pres, pres, kTile, [&](const libtrace::TileRect& r) {
                Scratch& sc = scratch.local();
                IntervalStats ist;
                uint64_t tr = 0, cov = 0, bnd = 0;
                int mc = 0;
                traceTile(scene, uvw, pres, r, sc,
                          [&](int, int, const libtrace::Ray&, const std::vector<libtrace::Hit>& hits) {
                              windingIntervals(hits, h, sc.intervals, ist);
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
                progress.add(uint64_t(r.x1 - r.x0) * uint64_t(r.y1 - r.y0));
                return true;
            });
            AxisProbe p;
            p.axis = a;
            p.resolution = pres;
            p.truncated_texels = truncated;
            p.max_depth_complexity = maxc;
            p.covered_texels = covered;
            p.mean_depth_complexity = covered ? double(boundaries) / double(covered) : 0.0;
            result.probes.push_back(p);
        }
        // An axis that sees a part edge-on loses it when it is thinner than a texel, however simple its
        // layers are (measured: AlphaBlendModeTest's backdrop vanishes baked along y, which covers 55% of
        // what z covers): only axes covering at least 90% of the best axis's texels compete.
        uint64_t best_cover = 0;
        for (const AxisProbe& p : result.probes) best_cover = std::max(best_cover, p.covered_texels);
        auto key = [](const AxisProbe& p) {
            return std::make_tuple(p.truncated_texels, p.max_depth_complexity, p.mean_depth_complexity,
                                   -p.axis);
        };
        const AxisProbe* best = nullptr;
        for (const AxisProbe& p : result.probes)
            if (10 * p.covered_texels >= 9 * best_cover && (!best || key(p) < key(*best))) best = &p;
        axis = best->axis;  // ties prefer z, then y, then x (-axis in the key)
    }
    result.volume.axis = Axis(axis);
    result.stats.probe_seconds = lap();
    const glm::ivec3 uvw = uvwAxes(Axis(axis));

    // Full-resolution trace: every texel's intervals with the surface data at both ends.
    const bool want_normals = s.normals, want_albedo = s.albedo && mesh.hasColor();
    result.has_normals = want_normals;
    result.has_albedo = want_albedo;
    const int tiles_x = (res + kTile - 1) / kTile, tiles_y = (res + kTile - 1) / kTile;
    auto traceFrame = [&](int k, const libtrace::Scene& scene, std::vector<TileData>& tiles, BakeStats& fst) {
        std::atomic<uint64_t> hits{0}, open_hits{0}, open_texels{0}, widened{0}, back_first{0};
        Progress progress(
            s,
            frame_count > 1 ? "frame " + std::to_string(k + 1) + "/" + std::to_string(frame_count) : "trace",
            uint64_t(res) * uint64_t(res));
        tbb::enumerable_thread_specific<Scratch> scratch;
        const auto trace0 = std::chrono::steady_clock::now();
        libtrace::forEachTile(res, res, kTile, [&](const libtrace::TileRect& r) {
            Scratch& sc = scratch.local();
            TileData& td = tiles[size_t(r.y0 / kTile) * size_t(tiles_x) + size_t(r.x0 / kTile)];
            td.count.assign(size_t(r.x1 - r.x0) * size_t(r.y1 - r.y0), 0);
            td.intervals.reserve(td.count.size());
            uint64_t nh = 0, oh = 0, ot = 0, wd = 0, bf = 0;
            size_t texel = 0;  // block order, see forEachTexelInBlockOrder
            traceTile(scene, uvw, res, r, sc,
                      [&](int, int, const libtrace::Ray& ray, const std::vector<libtrace::Hit>& hits) {
                          IntervalStats ist;
                          windingIntervals(hits, h, sc.intervals, ist);
                          nh += hits.size();
                          oh += ist.unmatched_hits;
                          bf += !hits.empty() && !hits.front().front;
                          ot += ist.unmatched_hits ? 1 : 0;
                          wd += ist.widened;
                          td.count[texel++] = uint16_t(std::min<size_t>(sc.intervals.size(), 65535));
                          for (size_t k = 0; k < sc.intervals.size() && k < 65535; ++k) {
                              const Interval& iv = sc.intervals[k];
                              StoredInterval st{iv.start, iv.end, 0, 0, 0, 0};
                              if (want_normals || want_albedo) {
                                  const libtrace::Hit& hs = hits[iv.start_hit];
                                  const libtrace::Hit& he = hits[iv.end_hit];
                                  libtrace::SurfacePoint ps = scene.surface(ray, hs),
                                                         pe = scene.surface(ray, he);
                                  // Entry normals face the ray's origin, exit normals face away. Shading
                                  // normals are first put on their triangle's side; a thin shell uses one
                                  // surface for both ends, so one of them flips.
                                  auto orient = [&](const libtrace::SurfacePoint& p, bool entry) {
                                      glm::vec3 n = glm::dot(p.normal, p.geometric_normal) < 0.0f ? -p.normal
                                                                                                  : p.normal;
                                      const float g = glm::dot(p.geometric_normal, ray.dir);
                                      return (entry ? g > 0.0f : g < 0.0f) ? -n : n;
                                  };
                                  if (want_normals) {
                                      st.n_start = packNormalOct16(orient(ps, true));
                                      st.n_end = packNormalOct16(orient(pe, false));
                                  }
                                  if (want_albedo) {
                                      st.a_start = packAlbedo(ps.albedo);
                                      st.a_end = packAlbedo(pe.albedo);
                                  }
                              }
                              td.intervals.push_back(st);
                          }
                      });
            hits += nh;
            open_hits += oh;
            open_texels += ot;
            widened += wd;
            back_first += bf;
            progress.add(uint64_t(r.x1 - r.x0) * uint64_t(r.y1 - r.y0));
            return true;
        });
        fst.trace_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - trace0).count();
        fst.texels = uint64_t(res) * uint64_t(res);
        fst.hits = hits;
        fst.open_surface_hits = open_hits;
        fst.open_surface_texels = open_texels;
        fst.widened_intervals = widened;
        fst.back_face_first_texels = back_first;
    };
    std::vector<std::vector<TileData>> frame_tiles(static_cast<size_t>(frame_count));
    result.frame_stats.resize(size_t(frame_count));
    double bvh_update = 0.0, pose_time = 0.0;
    for (int k = 0; k < frame_count; ++k) {
        if (k > 0) {
            const auto p0 = std::chrono::steady_clock::now();
            pose(k, *moving);
            const auto b0 = std::chrono::steady_clock::now();
            pose_time += std::chrono::duration<double>(b0 - p0).count();
            if (s.refit) {
                scene_raw->refit();
            } else {
                scene_ptr = std::make_unique<libtrace::Scene>(*moving, result.volume.placement());
                scene_raw = scene_ptr.get();
            }
            bvh_update += std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count();
        }
        frame_tiles[size_t(k)].resize(size_t(tiles_x) * size_t(tiles_y));
        traceFrame(k, *scene_raw, frame_tiles[size_t(k)], result.frame_stats[size_t(k)]);
        const BakeStats& f = result.frame_stats[size_t(k)];
        result.stats.trace_seconds += f.trace_seconds;
        result.stats.texels += f.texels;
        result.stats.hits += f.hits;
        result.stats.open_surface_hits += f.open_surface_hits;
        result.stats.open_surface_texels += f.open_surface_texels;
        result.stats.widened_intervals += f.widened_intervals;
        result.stats.back_face_first_texels += f.back_face_first_texels;
    }
    result.stats.bvh_update_seconds = bvh_update;
    result.stats.pose_seconds = pose_time;

    // Depth complexity and the layer count.
    int maxc = 0;
    std::vector<uint64_t> histogram;
    for (size_t k = 0; k < frame_tiles.size(); ++k)
        for (const TileData& td : frame_tiles[k])
            for (uint16_t c : td.count) {
                int b = 2 * int(c);
                if (size_t(b) >= histogram.size()) histogram.resize(size_t(b) + 1, 0);
                ++histogram[size_t(b)];
                maxc = std::max(maxc, b);
                if (c) {
                    ++result.stats.covered_texels;
                    ++result.frame_stats[k].covered_texels;
                }
                result.frame_stats[k].max_depth_complexity =
                    std::max(result.frame_stats[k].max_depth_complexity, b);
            }
    result.stats.max_depth_complexity = maxc;
    result.stats.depth_complexity_histogram = histogram;
    int layers = s.layers ? s.layers : std::min(s.max_layers, std::max(2, maxc));
    const size_t max_iv = size_t(layers / 2);

    lap();
    // Fill the layer stack; texels with too many intervals close their smallest gaps first.
    result.frames.resize(size_t(frame_count));
    result.frame_times = times;
    result.frame_times.resize(size_t(frame_count), 0.0);
    std::atomic<uint64_t> truncated{0};
    for (int frame = 0; frame < frame_count; ++frame) {
        std::vector<TileData>& tiles = frame_tiles[size_t(frame)];
        std::atomic<uint64_t> frame_truncated{0};
        LayerStack& st = result.frames[size_t(frame)];
        st.resolution = res;
        st.width = st.height = res;
        st.layers = layers;
        const size_t plane = size_t(res) * size_t(res);
        st.depth.assign(plane * size_t(layers), 1.0f);
        if (want_normals) st.normal.assign(plane * size_t(layers), 0u);
        if (want_albedo) st.albedo.assign(plane * size_t(layers), 0u);
        const float max_depth = 1.0f - float(depthQuantum(s.depth_format));
        tbb::parallel_for(size_t(0), tiles.size(), [&](size_t t) {
            TileData& td = tiles[t];
            const int tx = int(t % size_t(tiles_x)), ty = int(t / size_t(tiles_x));
            const libtrace::TileRect r{tx * kTile, ty * kTile, std::min(res, (tx + 1) * kTile),
                                       std::min(res, (ty + 1) * kTile)};
            std::vector<Interval> ivs;
            std::vector<StoredInterval> kept;
            size_t at = 0, texel = 0;
            uint64_t tile_truncated = 0;
            forEachTexelInBlockOrder(r, [&](int x, int y) {
                const size_t n = td.count[texel++];
                const StoredInterval* src = td.intervals.data() + at;
                at += n;
                kept.assign(src, src + n);
                if (n > max_iv) {
                    ++tile_truncated;
                    ivs.resize(n);
                    for (size_t k = 0; k < n; ++k)
                        ivs[k] = {src[k].start, src[k].end, uint32_t(k), uint32_t(k)};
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
                for (size_t k = 0; k < kept.size(); ++k) {
                    const size_t i0 = st.index(int(2 * k), x, y), i1 = st.index(int(2 * k + 1), x, y);
                    st.depth[i0] = glm::clamp(kept[k].start, 0.0f, max_depth);
                    st.depth[i1] = glm::clamp(kept[k].end, 0.0f, max_depth);
                    if (want_normals) {
                        st.normal[i0] = kept[k].n_start;
                        st.normal[i1] = kept[k].n_end;
                    }
                    if (want_albedo) {
                        st.albedo[i0] = kept[k].a_start;
                        st.albedo[i1] = kept[k].a_end;
                    }
                }
            });
            frame_truncated += tile_truncated;
            TileData().count.swap(td.count);
            std::vector<StoredInterval>().swap(td.intervals);
        });
        result.frame_stats[size_t(frame)].truncated_texels = frame_truncated;
        truncated += frame_truncated;
        std::vector<TileData>().swap(tiles);
    }
    result.stats.truncated_texels = truncated;
    result.stats.fill_seconds = lap();
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace libbake

namespace libbake {

std::vector<std::vector<glm::vec3>> normalMipLevels(const LayerStack& st, int levels) {
    std::vector<std::vector<glm::vec3>> out;
    if (st.normal.empty() || st.layers < 1 || st.width < 1 || st.height < 1) return out;
    int w = st.width, h = st.height;
    std::vector<glm::vec3> prev(size_t(st.layers) * size_t(w) * size_t(h));
    for (size_t i = 0; i < prev.size(); ++i) {
        const glm::vec3 n = st.normalAt(i);
        prev[i] = glm::dot(n, n) > 0.25f ? glm::normalize(n) : glm::vec3(0.0f);
    }
    for (int k = 1; k <= levels && (w > 1 || h > 1); ++k) {
        const int nw = std::max(1, w >> 1), nh = std::max(1, h >> 1);
        std::vector<glm::vec3> cur(size_t(st.layers) * size_t(nw) * size_t(nh), glm::vec3(0.0f));
        for (int l = 0; l < st.layers; ++l)
            for (int y = 0; y < nh; ++y)
                for (int x = 0; x < nw; ++x) {
                    glm::vec3 sum(0.0f);
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx) {
                            const int sx = std::min(2 * x + dx, w - 1), sy = std::min(2 * y + dy, h - 1);
                            sum += prev[(size_t(l) * size_t(h) + size_t(sy)) * size_t(w) + size_t(sx)];
                        }
                    if (glm::dot(sum, sum) > 1e-12f)
                        cur[(size_t(l) * size_t(nh) + size_t(y)) * size_t(nw) + size_t(x)] =
                            glm::normalize(sum);
                }
        out.push_back(cur);
        prev.swap(cur);
        w = nw;
        h = nh;
    }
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
