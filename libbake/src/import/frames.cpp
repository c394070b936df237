#include "libbake/frames.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "libbake/atlas.h"
#include "libbake/error.h"
#include "libbake/gltf_asset.h"
#include "libbake/input_file.h"

#include <sstream>

namespace libbake {

namespace fs = std::filesystem;

std::vector<double> frameTimes(double start, double end, int frames, double fps, bool loop) {
    auto usage = [](const std::string& why) { return Error(ErrorCode::Usage, "", why); };
    if (!std::isfinite(start) || !std::isfinite(end)) throw usage("the time range must be finite");
    if (!(end >= start)) throw usage("the time range ends before it starts");
    if (!std::isfinite(end - start)) throw usage("the time range is longer than a double holds");
    if (frames < 0) throw usage("the frame count must be at least 1");
    if (fps != 0.0 && !(fps >= kMinFps && fps <= kMaxFps))
        throw usage("the frame rate must be " + std::to_string(kMinFps) + " to " + std::to_string(int(kMaxFps)) + " per second");
    const double length = end - start;
    if (frames == 0) {
        if (fps == 0.0) fps = 30.0;
        // Counted in double and bounded before it becomes an int (a range of 1e300 s, or keys at 0 and
        // 1e9 s, wrapped to one frame).
        const double count = std::max(1.0, std::floor(length * fps + 1e-9) + (loop ? 0.0 : 1.0));
        if (!(count <= 4096.0)) {
            std::ostringstream o;
            o.precision(4);
            o << count << " frames requested (" << length << " s at " << fps << " fps); at most 4096";
            throw usage(o.str());
        }
        frames = int(count);
    }
    if (frames > 4096) throw usage(std::to_string(frames) + " frames requested; at most 4096");
    std::vector<double> t(static_cast<size_t>(frames));
    for (int k = 0; k < frames; ++k) {
        if (fps > 0.0)
            t[size_t(k)] = start + k / fps;
        else if (loop)
            t[size_t(k)] = start + length * k / frames;
        else
            t[size_t(k)] = frames == 1 ? start : start + length * k / (frames - 1);
    }
    return t;
}

void checkFrameRequest(const FrameRequest& rq) {
    auto usage = [](const std::string& why) { return Error(ErrorCode::Usage, "", why); };
    const std::string rate = std::to_string(kMinFps) + " to " + std::to_string(int(kMaxFps)) + " per second";
    if (rq.frames < 0 || rq.frames > 4096) throw usage("the frame count must be 1 to 4096");
    if (rq.fps != 0.0 && !(rq.fps >= kMinFps && rq.fps <= kMaxFps)) throw usage("the frame rate must be " + rate);
    if (!(rq.sequence_fps >= kMinFps && rq.sequence_fps <= kMaxFps))
        throw usage("the sequence's frame rate must be " + rate);
    if (rq.has_range && rq.frames == 0) frameTimes(rq.start, rq.end, 0, rq.fps, rq.loop);  // its count, checked
    else if (rq.has_range) frameTimes(rq.start, rq.end, rq.frames, 0.0, rq.loop);
}

namespace {

// A sequence pattern's parts: text before and after its one %d / %0Nd, and the width (0: none).
struct Pattern {
    std::string before, after;
    int width = 0;
    std::string format(int k) const {
        std::string n = std::to_string(k);
        if (int(n.size()) < width) n.insert(0, size_t(width) - n.size(), '0');
        return before + n + after;
    }
};

// Parses a pattern with exactly one %d or %0Nd (N 1 to 9; %% is a literal %); false for anything else.
bool parsePattern(const std::string& s, Pattern& p) {
    int conversions = 0;
    std::string* out = &p.before;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] != '%') {
            *out += s[i];
            continue;
        }
        if (i + 1 < s.size() && s[i + 1] == '%') {
            *out += '%';
            ++i;
            continue;
        }
        size_t j = i + 1;
        int width = 0;
        if (j < s.size() && s[j] == '0') {
            ++j;
            if (j >= s.size() || s[j] < '1' || s[j] > '9') return false;
            width = s[j++] - '0';
        }
        if (j >= s.size() || s[j] != 'd' || ++conversions > 1) return false;
        p.width = width;
        out = &p.after;
        i = j;
    }
    return conversions == 1;
}

}  // namespace

bool isMeshSequence(const std::string& input) {
    std::error_code ec;
    if (fileExtension(input) == "txt") return true;
    if (fs::exists(input, ec)) return false;  // an existing file is never a pattern ("tree 50%.obj")
    Pattern p;
    return input.find('%') != std::string::npos && parsePattern(input, p);
}

FrameSet openGltfAnimation(const std::string& path, const FrameRequest& rq) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(ErrorCode::InputMissing, path, "no such file");
    std::shared_ptr<GltfAsset> asset = GltfAsset::open(path);
    if (asset->clips().empty()) throw Error(ErrorCode::Usage, path, "has no animations to bake frames from");
    const int clip_index = asset->findClip(rq.animation.empty() ? "0" : rq.animation);
    const AnimationClipInfo& info = asset->clips()[size_t(clip_index)];
    const double start = rq.has_range ? rq.start : info.start, end = rq.has_range ? rq.end : info.end;
    FrameSet set;
    set.times = frameTimes(start, end, rq.frames, rq.fps, rq.loop);
    Pose p0 = asset->pose(clip_index, set.times.front());
    set.first = asset->mesh(&p0);
    const size_t triangles = set.first.mesh.triangles.size(), vertices = set.first.mesh.positions.size();
    const std::vector<double> times = set.times;
    set.pose = [asset, clip_index, times, triangles, vertices, path](int k, libtrace::Mesh& mesh) {
        Pose p = asset->pose(clip_index, times[size_t(k)]);
        LoadedMesh m = asset->mesh(&p);
        if (m.mesh.triangles.size() != triangles || m.mesh.positions.size() != vertices)
            throw Error(ErrorCode::InputCorrupt, path,
                        "frame " + std::to_string(k) + " changes the topology");
        mesh.positions = std::move(m.mesh.positions);
        mesh.normals = std::move(m.mesh.normals);
    };
    Clip clip;
    clip.source = "gltf";
    clip.name = info.name;
    clip.index = clip_index;
    clip.start = start;
    clip.end = end;
    clip.loop = rq.loop;
    clip.period = rq.loop ? end - start : 0.0;
    set.clip = clip;
    return set;
}

FrameSet openMeshSequence(const std::string& input, const FrameRequest& rq) {
    FrameSet set;
    Pattern pattern;
    std::error_code ec;
    if (fileExtension(input) != "txt") {
        if (!parsePattern(input, pattern))
            throw Error(ErrorCode::Usage, input, "is not a sequence pattern: it needs exactly one %d or %0Nd");
        // Frames from the first existing number (0 or 1) while files exist.
        auto name = [&](int k) { return pattern.format(k); };
        int k = fs::exists(name(0), ec) ? 0 : 1;
        if (!fs::exists(name(k), ec))
            throw Error(ErrorCode::InputMissing, input,
                        "no file matches (tried " + name(0) + " and " + name(1) + ")");
        for (; fs::exists(name(k), ec) && set.files.size() < 4097; ++k) set.files.push_back(name(k));
    } else {
        InputRules rules;
        rules.what = "list of frames";
        rules.max_bytes = uint64_t(16) << 20;  // 4096 paths
        std::istringstream f(readInputFile(input, rules));
        const fs::path base = fs::path(input).parent_path();
        for (std::string line; std::getline(f, line);) {
            while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
            if (line.empty() || line[0] == '#') continue;
            fs::path p(line);
            set.files.push_back((p.is_absolute() ? p : base / p).string());
        }
        if (set.files.empty()) throw Error(ErrorCode::Usage, input, "lists no frames");
    }
    if (set.files.size() > 4096) throw Error(ErrorCode::Usage, input, "more than 4096 frames");
    for (const std::string& file : set.files)
        if (!fs::exists(file))
            throw Error(ErrorCode::InputMissing, file, "no such file (a frame of " + input + ")");
    if (!(rq.sequence_fps >= kMinFps && rq.sequence_fps <= kMaxFps))
        throw Error(ErrorCode::Usage, "", "the sequence's frame rate must be " + std::to_string(kMinFps) + " to " +
                                              std::to_string(int(kMaxFps)) + " per second");
    set.first = loadMesh(set.files.front());
    const double fps = rq.sequence_fps;
    for (size_t k = 0; k < set.files.size(); ++k) set.times.push_back(double(k) / fps);
    const std::vector<glm::uvec3> triangles = set.first.mesh.triangles;
    const size_t vertices = set.first.mesh.positions.size();
    const std::vector<std::string> files = set.files;
    set.pose = [files, triangles, vertices](int k, libtrace::Mesh& mesh) {
        LoadedMesh m = loadMesh(files[size_t(k)]);
        if (m.mesh.positions.size() != vertices || m.mesh.triangles != triangles)
            throw Error(ErrorCode::InputCorrupt, files[size_t(k)],
                        "has a different topology from the sequence's first frame (" + files.front() + ")");
        mesh.positions = std::move(m.mesh.positions);
        mesh.normals = std::move(m.mesh.normals);
    };
    Clip clip;
    clip.source = "sequence";
    clip.files = set.files.size();
    clip.start = 0.0;
    clip.end = set.times.back();
    clip.loop = rq.loop;
    clip.period = rq.loop ? double(set.files.size()) / fps : 0.0;
    set.clip = clip;
    return set;
}

FrameSet staticFrames(LoadedMesh mesh) {
    FrameSet set;
    set.first = std::move(mesh);
    set.times = {0.0};
    return set;
}

FrameSet framesOf(const std::string& mesh_path, const Atlas& atlas) {
    if (atlas.frameCount() <= 1) return staticFrames(loadMesh(mesh_path));
    if (atlas.clip && atlas.clip->source == "sequence") return openMeshSequence(mesh_path, {});
    FrameRequest rq;
    const Clip clip = atlas.clip.value_or(Clip{});
    rq.animation = std::to_string(clip.index);
    rq.has_range = true;
    rq.start = clip.start;
    rq.end = clip.end;
    rq.loop = clip.loop;
    rq.frames = atlas.frameCount();
    return openGltfAnimation(mesh_path, rq);
}

}  // namespace libbake
