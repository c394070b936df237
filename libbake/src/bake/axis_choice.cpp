// Stage 2, the axes: the surface-orientation survey that `axes auto` decides on, the axes chosen from it,
// and the primary axis by trial bakes at a low resolution (over an animation's frames).
#include "stages.h"

namespace libbake::detail {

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
AxisProbe probeAxis(const libtrace::Scene& scene, int axis, int res, const ShellRule& shell, size_t cap_intervals,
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

int chooseAxis(const libtrace::Scene& scene, const BakeSettings& s, const ShellRule& shell, size_t cap_intervals,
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
                         const libtrace::Placement& placement, const BakeSettings& s, const ShellRule& shell,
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

}  // namespace libbake::detail
