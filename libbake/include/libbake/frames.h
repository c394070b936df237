// Where animation frames come from: a glTF clip sampled by count or rate, or a numbered series of mesh
// files. Either way a FrameSet: frame 0's mesh, the frame times, and a function that poses frame k.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "libbake/load_mesh.h"

namespace libbake {

// Frame rates (--fps, --sequence-fps) are kMinFps to kMaxFps per second: a rate of 1e-320 made frame times
// infinite and the manifest unreadable.
constexpr double kMinFps = 1e-6, kMaxFps = 1e6;

struct FrameRequest {
    std::string animation;   // clip name or index; empty: the first clip
    int frames = 0;          // frames over the clip (0: use fps)
    double fps = 0.0;        // frames per second (0: use frames; both 0: 30 fps)
    bool has_range = false;  // sample [start, end] instead of the clip's own range
    double start = 0.0, end = 0.0;
    bool loop = true;            // sample [start, end): the last frame does not repeat the first
    double sequence_fps = 24.0;  // time between the files of a mesh sequence
};

// The clip a set of frames samples (the manifest's `frames.clip`): a glTF animation or a mesh sequence.
struct Clip {
    std::string source = "gltf";  // "gltf" or "sequence"
    std::string name;             // gltf: the animation's name (may be empty)
    int index = 0;                // gltf: the animation's index
    size_t files = 0;             // sequence: its files
    double start = 0.0, end = 0.0, period = 0.0;  // seconds; period 0: not a loop
    bool loop = true;
};

struct FrameSet {
    LoadedMesh first;                                // frame 0
    std::vector<double> times;                       // seconds, one per frame
    std::function<void(int, libtrace::Mesh&)> pose;  // frame k's positions and normals into the mesh
    std::optional<Clip> clip;                        // unset: a static mesh
    std::vector<std::string> files;                  // a sequence's files
};

// Frame times over [start, end]: `frames` of them, or one every 1 / fps; a loop stops before `end`.
// Error (Usage) for zero or negative counts, rates outside kMinFps to kMaxFps, ranges that are not finite
// or end before they start, or more than 4096 frames.
std::vector<double> frameTimes(double start, double end, int frames, double fps, bool loop);

// The request's own checks (Error Usage), before anything is loaded: a frame count of 0 to 4096, rates of 0
// (the default) or kMinFps to kMaxFps, a finite time range that does not end before it starts and, sampled
// at its rate, gives at most 4096 frames.
void checkFrameRequest(const FrameRequest& request);

// True for a printf pattern ("walk_%03d.obj") or a list file (".txt", one mesh path per line).
bool isMeshSequence(const std::string& input);

FrameSet openGltfAnimation(const std::string& path, const FrameRequest& request);
// Every file must exist and have frame 0's topology (Error InputMissing / InputCorrupt otherwise). A
// pattern has exactly one %d or %0Nd (Error Usage otherwise); an existing file is never a pattern.
FrameSet openMeshSequence(const std::string& pattern_or_list, const FrameRequest& request);

// One static mesh as a FrameSet of one frame.
FrameSet staticFrames(LoadedMesh mesh);

struct Atlas;
// The mesh an atlas was baked from, posed as the atlas's frames were: its glTF clip (index, start, end,
// loop and frame count from the manifest), its mesh sequence, or the static mesh.
FrameSet framesOf(const std::string& mesh_path, const Atlas& atlas);

}  // namespace libbake
