// `impostor bake --screen-size PX`: the user says what the scene needs (the largest height in pixels the
// impostor is drawn at, error targets in verify's terms, a byte cap) and the baker searches resolution,
// axes, layers and encodings for the smallest atlas that meets it, by trial bakes verified from the default
// views at that size. Needs a current GL context (the trials are drawn by the preview renderer).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "libbake/bake_job.h"

namespace libpreview {

// Error targets, each checked on the worst view (as verify's thresholds are).
struct BudgetTarget {
    double iou = -1.0;        // silhouette IoU at least; below 0: defaultBudgetIou(screen size)
    double depth_p95 = 0.02;  // 95th-percentile depth error at most, in bounding radii
    double normal_deg = 5.0;  // median normal error at most, degrees (atlases with normals)
    std::optional<double> albedo_psnr;  // albedo PSNR at least, dB (atlases with albedo); unset: not checked
};

// The default IoU target at a screen size: 1 - 4 / PX, about a pixel of silhouette error along a round
// outline (a disc D pixels across loses about 4 / D of its area to a one-pixel band): 0.9375 at 64 px,
// 0.969 at 128, 0.984 at 256; at most 0.995. A fixed IoU asks for sub-pixel outlines at small sizes and
// allows blocky ones at large sizes.
double defaultBudgetIou(int screen_size);

// "iou=0.99,depth_p95=0.01,normal=3,albedo=30": each key given replaces the default's value (iou 0 to 1,
// depth_p95 0 to 1, normal 0 to 180, albedo 0 to 100). False with the reason for anything else.
bool parseTarget(const std::string& text, BudgetTarget& target, std::string& why);
nlohmann::json targetJson(const BudgetTarget& target);

constexpr int kMinScreenSize = 16, kMaxScreenSize = 2048;  // bake --screen-size's range, pixels

struct BudgetRequest {
    int screen_size = 0;     // pixels, kMinScreenSize to kMaxScreenSize: trials are verified at that size
    BudgetTarget target;
    uint64_t max_bytes = 0;  // cap on the atlas's texture bytes (the manifest's bytes.texture); 0: none
    // What the user fixed on the command line (job.settings holds the value): not searched.
    bool fixed_resolution = false, fixed_layers = false, fixed_axes = false, fixed_depth_format = false,
         fixed_normal_format = false;
    int max_frames = 3;  // animated inputs: trials are verified on this many frames spread over the clip
    // Called between and during trials (serialised): what is being tried, and the fraction of the search's
    // trial count so far. Returning false cancels (Error Cancelled).
    std::function<bool(const std::string& stage, double fraction)> progress;
};

// One trial bake and what verify measured on it.
struct BudgetTrial {
    int resolution = 0, layers = 0, axes = 1;
    std::string axes_list;  // the bake axes, primary first ("z", "z,x")
    libbake::DepthFormat depth_format = libbake::DepthFormat::U16;
    libbake::NormalFormat normal_format = libbake::NormalFormat::Oct16;
    uint64_t texture_bytes = 0, file_bytes = 0;
    bool verified = false;  // false: not drawn, its bytes already ruled it out (`skipped` says why)
    std::string skipped;
    double iou_min = 0, depth_error_p95_max = 0, normal_error_median_deg_max = 0, albedo_psnr_min = 0;
    bool meets = false;
    double seconds = 0.0;  // bake, write and verify
};

struct BudgetResult {
    libbake::BakeOutcome outcome;  // the chosen atlas as written to job.output
    std::vector<BudgetTrial> trials;
    size_t chosen = 0;             // index into trials
    nlohmann::json budget;         // the manifest's `budget`
};

// Runs the search, then writes the chosen atlas (the trial's bake itself) to job.output with the `budget`
// key in its manifest. Order: for each axes count (1, 2, 3), a binary search over resolutions (16, 24, 32,
// 48, 64, ... up to twice the screen size) for the smallest that meets the target with the default layers
// and encodings, skipping bakes with more bytes than the best so far or the cap; then, on the smallest,
// u8 depth, xyz8 normals and fewer layers, each kept where the target still holds. Error TargetUnmet
// (exit 1) naming the input and the closest trial's figures when no setting within the limits meets the
// target (nothing is written); Usage for a request out of range.
BudgetResult bakeForBudget(const libbake::BakeJob& job, const BudgetRequest& request);
// The request's own checks (Error Usage), which bakeForBudget runs first: callers can run them before
// they set up a GL context.
void checkBudgetRequest(const BudgetRequest& request);

// The resolutions the search tries for a screen size: 16, 24, 32, 48, 64, 96, ... (2^k and 1.5 x 2^k) up
// to the first at or above twice the screen size (at most 16384).
std::vector<int> budgetResolutions(int screen_size);

}  // namespace libpreview
