// `impostor verify` as a function: the real mesh rendered by libtrace and the atlas by the preview
// renderer, same camera, compared per view and frame. The CLI, the tests and the benchmarks all call it.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "libbake/frames.h"
#include "libbake/verify.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/scene.h"

namespace libpreview {

struct VerifyOptions {
    std::vector<libbake::ViewDirection> views;  // empty: libbake::defaultViews()
    std::vector<int> frames;                    // animated atlases: frames to check; empty: every frame
    CameraRig rig;
    RenderOptions render;
    bool diff = false;  // also build the diff picture (libbake::diffRow per view)
};

struct VerifyResult {
    std::vector<libbake::ViewMetrics> views;  // per frame, per view; names "frame K: VIEW" when animated
    std::vector<uint8_t> diff;                // RGB8, diff_width x diff_height, when asked for
    int diff_width = 0, diff_height = 0;
};

// `mesh`: the mesh posed as the atlas's frames (libbake::framesOf, or libbake::staticFrames for one in
// memory). The reference traces in the unit frame of the atlas's bounding sphere (double precision first).
// Needs a current GL context. Error Usage for a frame the atlas does not have.
VerifyResult verifyAtlas(ImpostorRenderer& renderer, const libbake::FrameSet& mesh, const VerifyOptions& options);

// The report `impostor verify --json` writes: libbake::verificationReport plus the render settings.
nlohmann::json verifyReport(const VerifyResult& result, const VerifyOptions& options,
                            const libbake::Thresholds& thresholds, bool& pass);

}  // namespace libpreview
