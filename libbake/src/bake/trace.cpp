// Stage 3, the trace: one ray per texel through the whole cube, every crossing, winding intervals, the
// surface data at both ends of each interval, packed as the files store it.
#include "stages.h"

namespace libbake::detail {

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

}  // namespace libbake::detail
