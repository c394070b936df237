#include "libbake/bake_job.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "libbake/bake_options.h"
#include "libbake/error.h"
#include "libbake/load_mesh.h"
#include "libbake/system.h"
#include "libbake/topology.h"

namespace libbake {

std::string insideOutWarning(const BakeStats& st) {
    if (st.covered_texels == 0 || st.back_face_first_texels * 2 <= st.covered_texels) return {};
    return "the mesh looks inside out: " + std::to_string(100 * st.back_face_first_texels / st.covered_texels) +
           "% of rays meet a back face first (reverse its winding for a solid bake)";
}

std::string coincidentFacesWarning(const BakeStats& st) {
    if (st.covered_texels == 0 || st.widened_intervals <= st.covered_texels) return {};
    return std::to_string(st.widened_intervals) + " paper-thin intervals in " + std::to_string(st.covered_texels) +
           " covered texels: most of the surface is pairs of coincident opposite faces (back-to-back cards, or the "
           "mesh with an inside-out copy of itself); they bake as thin shells, not a solid";
}

FrameSet loadJobFrames(const BakeJob& job) {
    if (isMeshSequence(job.input)) return openMeshSequence(job.input, job.frames);
    if (job.animated) return openGltfAnimation(job.input, job.frames);
    return staticFrames(loadMesh(job.input));
}

SourceInfo jobSource(const BakeJob& job, const FrameSet& frames) {
    const bool sequence = isMeshSequence(job.input);
    const LoadedMesh& loaded = frames.first;
    SourceInfo src = describeSource(sequence ? frames.files.front() : job.input);
    if (sequence) src.path = job.input;
    src.clip = frames.clip;
    src.optics = opticsOf(loaded.mesh);
    src.format = loaded.format;
    src.triangles = loaded.mesh.triangleCount();
    src.vertices = loaded.mesh.vertexCount();
    src.topology = topologyOf(loaded.mesh);  // skinning and morphs move vertices, not connections
    src.warnings = loaded.warnings;
    if (loaded.skipped_primitives)
        src.warnings.push_back(std::to_string(loaded.skipped_primitives) + " point or line primitives skipped");
    // Inside out, wholly or in pieces: by topology the bake turns those pieces right; by rays it cannot.
    const bool turned =
        job.settings.open_surfaces == OpenSurfaces::Topology && src.topology->inside_out_components > 0;
    if (src.topology->insideOut()) {
        char v[32];
        std::snprintf(v, sizeof v, "%.4g", src.topology->signed_volume);
        src.warnings.push_back(std::string("the mesh is inside out: it is closed and consistently oriented, and "
                                           "encloses a negative volume (") + v + "): " +
                               (turned ? "baked as if its winding were reversed (fix the file for other tools)"
                                       : "reverse its winding for a solid bake"));
    } else if (src.topology->inside_out_components > 0) {
        const uint64_t k = src.topology->inside_out_components;
        src.warnings.push_back(std::to_string(k) + (k == 1 ? " closed piece is" : " closed pieces are") +
                               " inside out (a negative volume inside no other piece): " +
                               (turned ? "baked as if wound the right way round (fix the file for other tools)"
                                       : "reverse their winding for a solid bake"));
    }
    src.request = requestJson(job);
    return src;
}

BakeResult bakeJobFrames(const FrameSet& frames, const BakeSettings& settings, std::vector<std::string>* warnings,
                         const std::optional<Topology>& topology) {
    const int frame_count = int(frames.times.size());
    BakeResult r = frame_count > 1 ? bakeFrames(frames.first.mesh, frame_count, frames.pose, frames.times, settings)
                                   : bake(frames.first.mesh, settings);
    if (warnings)
        // Where the topology knows the orientation (closed, consistent), its verdict stands (jobSource);
        // the rule on first crossings is for the meshes it cannot judge.
        for (const std::string& w : {topology && topology->closed() && topology->consistent()
                                         ? std::string()
                                         : insideOutWarning(r.primary().stats),
                                     coincidentFacesWarning(r.primary().stats)})
            if (!w.empty()) warnings->push_back(w);
    return r;
}

std::string inputSha1(const std::string& input) {
    if (!isMeshSequence(input)) return describeSource(input).sha1;
    FrameRequest rq;
    const FrameSet set = openMeshSequence(input, rq);
    return describeSource(set.files.front()).sha1;
}

namespace {

uint64_t folderBytes(const std::string& dir) {
    uint64_t n = 0;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
        if (e.is_regular_file(ec)) n += e.file_size(ec);
    return n;
}

}  // namespace

namespace {

BakeOutcome bakeToAtlasOrThrow(const BakeJob& job) {
    if (job.budget)
        throw Error(ErrorCode::Usage, job.input,
                    "the job asks for a screen size: its search draws trials (libpreview::bakeForBudget)");
    validateSettings(job.settings);
    checkFrameRequest(job.frames);
    checkOutputDir(job.output, job.input);
    auto t0 = std::chrono::steady_clock::now();
    FrameSet frames = loadJobFrames(job);
    validateFrameCount(job.settings, int(frames.times.size()));
    BakeOutcome out;
    out.source = jobSource(job, frames);
    out.times = frames.times;
    out.load_seconds = secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    out.result = bakeJobFrames(frames, job.settings, &out.source.warnings, out.source.topology);
    out.bake_seconds = secondsSince(t0);
    return writeOutcome(job, std::move(out));
}

}  // namespace

BakeOutcome bakeToAtlas(const BakeJob& job) {
    try {
        return bakeToAtlasOrThrow(job);
    } catch (const std::bad_alloc&) {
        throw Error(ErrorCode::TooLarge, job.input,
                    "ran out of memory baking it (a lower --resolution or --max-layers needs less)");
    }
}


BakeOutcome writeOutcome(const BakeJob& job, BakeOutcome out) {
    auto t0 = std::chrono::steady_clock::now();
    if (job.settings.progress) job.settings.progress("write", 0.0);
    out.manifest = writeAtlas(job.output, out.result, job.settings, out.source);
    if (job.settings.progress) job.settings.progress("write", 1.0);
    out.write_seconds = secondsSince(t0);
    out.bytes = folderBytes(job.output);
    return out;
}

void validateFrameCount(const BakeSettings& settings, int frame_count) {
    if (frame_count <= 1) return;
    layoutFrames(frame_count, settings.resolution, settings.gutter);  // fits 16384?
    validateSettings(settings, frame_count);
}

}  // namespace libbake
