#include "libbake/bake.h"

#include <limits>

#include "libbake/topology.h"
#include "stages.h"

namespace libbake {

using namespace detail;

BakeResult bake(const libtrace::Mesh& mesh, const BakeSettings& s) {
    return bakeFrames(mesh, 1, {}, {0.0}, s);
}

namespace {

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


// The box of the vertices the triangles use, widened by `margin` on every side and kept within the cube.
Box frameBox(const libtrace::Mesh& mesh, const Volume& v, double margin) {
    Box b{glm::dvec3(std::numeric_limits<double>::infinity()), glm::dvec3(-std::numeric_limits<double>::infinity())};
    for (const glm::uvec3& t : mesh.triangles)
        for (int c = 0; c < 3; ++c) {
            const glm::dvec3& p = mesh.positions[t[c]];
            b.min = glm::min(b.min, p);
            b.max = glm::max(b.max, p);
        }
    const glm::dvec3 lo = v.sphere.center - v.half_size, hi = v.sphere.center + v.half_size;
    if (!(b.min.x <= b.max.x)) return {lo, hi};  // no triangle: the whole cube (never reached: meshes have some)
    b.min = glm::clamp(b.min - margin, lo, hi);
    b.max = glm::clamp(b.max + margin, lo, hi);
    return b;
}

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
    const float thickness = result.shell_thickness = s.shell_thickness / float(res);
    // Open pieces from the mesh's topology (the same for every frame: poses move vertices, not edges).
    // Closed pieces wound the wrong way round, from the same pass, are counted as if turned right.
    TrianglePieces pieces;
    if (s.open_surfaces == OpenSurfaces::Topology) pieces = trianglePieces(first);
    result.open_triangles = uint64_t(std::count(pieces.open.begin(), pieces.open.end(), uint8_t(1)));
    result.inside_out_triangles = uint64_t(std::count(pieces.inside_out.begin(), pieces.inside_out.end(), uint8_t(1)));
    const ShellRule shell{thickness, result.open_triangles ? pieces.open.data() : nullptr,
                          result.inside_out_triangles ? pieces.inside_out.data() : nullptr};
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
    if (s.axes_list.empty() && !s.axes_count) checkBakeMemory(s, frame_count, int(result.axes_choice.axes.size()));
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
        // The shell can put a layer up to its thickness behind an open surface; the texel covers a surface
        // met between two rays' centres.
        result.frame_bounds.push_back(frameBox(mesh, result.volume, 2.0 * result.volume.half_size * (thickness + 1.0 / res)));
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
