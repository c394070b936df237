#include "libbake/bake_job.h"

#include "libbake/error.h"
#include "libbake/load_mesh.h"

namespace libbake {

std::string insideOutWarning(const BakeStats& st) {
    if (st.covered_texels == 0 || st.back_face_first_texels * 2 <= st.covered_texels) return {};
    return "the mesh looks inside out: " + std::to_string(100 * st.back_face_first_texels / st.covered_texels) +
           "% of rays meet a back face first (reverse its winding for a solid bake)";
}

namespace {

FrameSet loadFrames(const BakeJob& job, bool sequence) {
    if (sequence) return openMeshSequence(job.input, job.frames);
    if (job.animated) return openGltfAnimation(job.input, job.frames);
    return staticFrames(loadMesh(job.input));
}

SourceInfo sourceOf(const BakeJob& job, const FrameSet& frames, bool sequence) {
    const LoadedMesh& loaded = frames.first;
    SourceInfo src = describeSource(sequence ? frames.files.front() : job.input);
    if (sequence) src.path = job.input;
    src.animation = frames.clip;
    src.optics = opticsOf(loaded.mesh);
    src.format = loaded.format;
    src.triangles = loaded.mesh.triangleCount();
    src.vertices = loaded.mesh.vertexCount();
    src.warnings = loaded.warnings;
    if (loaded.skipped_primitives)
        src.warnings.push_back(std::to_string(loaded.skipped_primitives) + " point or line primitives skipped");
    return src;
}

}  // namespace

BakeOutcome bakeToAtlas(const BakeJob& job) {
    validateSettings(job.settings);
    checkOutputDir(job.output);
    const bool sequence = isMeshSequence(job.input);
    FrameSet frames = loadFrames(job, sequence);
    const int frame_count = int(frames.times.size());
    if (frame_count > 1) {
        layoutFrames(frame_count, job.settings.resolution, job.settings.gutter);  // fits 16384?
        validateSettings(job.settings, frame_count);
    }
    BakeOutcome out;
    out.source = sourceOf(job, frames, sequence);
    out.times = frames.times;
    out.result = frame_count > 1 ? bakeFrames(frames.first.mesh, frame_count, frames.pose, frames.times, job.settings)
                                 : bake(frames.first.mesh, job.settings);
    const std::string inside_out = insideOutWarning(out.result.stats);
    if (!inside_out.empty()) out.source.warnings.push_back(inside_out);
    if (job.settings.progress) job.settings.progress("write", 0.0);
    out.manifest = writeAtlas(job.output, out.result, job.settings, out.source);
    if (job.settings.progress) job.settings.progress("write", 1.0);
    return out;
}

}  // namespace libbake
