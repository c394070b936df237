// `impostor verify` as a function: the real mesh rendered by libtrace and the atlas by the preview
// renderer, same camera, compared per view and frame. The CLI, the tests and the benchmarks all call it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "libbake/frames.h"
#include "libbake/verify.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/scene.h"

namespace libpreview {

// Reference pictures kept across verifyAtlas calls on atlases of one mesh (bake --screen-size's trials, which
// differ in resolution, axes, layers and encodings but not in the bounding sphere the cameras orbit):
// keyed by frame and view name, emptied when the sphere or the picture size changes. The caller keeps the
// lighting the same.
struct ReferenceCache {
    glm::dvec3 center{0.0};
    double radius = 0.0;
    int width = 0, height = 0;
    std::map<std::pair<int, std::string>, libtrace::GBuffer> frames;
};

struct VerifyOptions {
    std::vector<libbake::ViewDirection> views;  // empty: libbake::defaultViews()
    std::vector<int> frames;                    // animated atlases: frames to check; empty: every frame
    CameraRig rig;
    RenderOptions render;
    bool diff = false;  // also build the diff picture (libbake::diffRow per view)
    ReferenceCache* references = nullptr;  // reuse (and keep) reference pictures; null: render each
};

struct VerifyResult {
    std::vector<libbake::ViewMetrics> views;  // per frame, per view; names "frame K: VIEW" when animated
    std::vector<uint8_t> diff;                // RGB8, diff_width x diff_height, when asked for
    int diff_width = 0, diff_height = 0;
    // What the GPU held (verifyAtlas): the later layers as pages ("sparse"; "sparse depth" where the maps stay
    // whole) or whole ("dense", also for atlases without such layers), and the bytes of its textures after
    // the last view. Empty and 0 for other renderers.
    std::string layer_storage;
    uint64_t gpu_bytes = 0;
};

// `mesh`: the mesh posed as the atlas's frames (libbake::framesOf, or libbake::staticFrames for one in
// memory). The reference traces in the unit frame of the atlas's bounding sphere (double precision first).
// Needs a current GL context. Error Usage for a frame the atlas does not have.
VerifyResult verifyAtlas(ImpostorRenderer& renderer, const libbake::FrameSet& mesh, const VerifyOptions& options);

// What verifyAtlas compares with the real mesh, for any renderer of pictures around a bounding sphere (the
// octahedral baseline in bench/ goes through the same harness): `draw` renders one frame of the subject
// with the given camera and options, filling the PreviewFrame's frame (and fetches where it counts them).
struct VerifySubject {
    std::string name;  // named in errors (the atlas folder)
    glm::dvec3 center{0.0};
    double radius = 1.0;
    int frame_count = 1;
    std::function<PreviewFrame(const libtrace::Camera&, int frame, const RenderOptions&)> draw;
};
VerifyResult verifySubject(const VerifySubject& subject, const libbake::FrameSet& mesh, const VerifyOptions& options);

// `impostor verify MESH OTHER_MESH`: the same metrics between two meshes' reference renders (a decimated
// level against its source, say), both traced by libtrace with every view's camera around `reference`'s
// bounding sphere. Static meshes: each one's first frame. Needs no GL context.
VerifyResult verifyMeshes(const libtrace::Mesh& reference, const libtrace::Mesh& other, const std::string& other_name,
                          const VerifyOptions& options);

// `impostor verify --draw-command`: another renderer's pictures of `atlas` (an engine's port; web/'s
// render.mjs --verify) compared with the real mesh as verifyAtlas compares the preview's. It collects every
// camera verifySubject would draw (tracing the references once), writes them to DIR/cameras.json in a
// temporary folder (docs/cli.md has the keys; `environment` names the lighting's environment), runs
// `command DIR/cameras.json DIR` through /bin/sh once, and reads picture K from DIR/view_K.f32:
// kCommandPictureFloats float32 a pixel, rows from the top (covered, distance, normal, albedo, sRGB colour).
// Error CommandFailed where the command exits non-zero or a picture is missing, not a regular file, of the
// wrong size or not finite. `renderer`: what DIR/renderer.json names ({"renderer": "..."}), else empty.
constexpr size_t kCommandPictureFloats = 12;
struct CommandVerifyResult {
    VerifyResult result;
    std::string renderer;
};
CommandVerifyResult verifyWithCommand(const libbake::Atlas& atlas, const libbake::FrameSet& posed,
                                      VerifyOptions options, const std::string& command,
                                      const std::string& environment, bool quiet);
// The report `impostor verify --json` writes: libbake::verificationReport plus the render settings.
nlohmann::json verifyReport(const VerifyResult& result, const VerifyOptions& options,
                            const libbake::Thresholds& thresholds, bool& pass);

}  // namespace libpreview
