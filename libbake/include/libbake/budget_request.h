// `bake --screen-size PX`: what the user asks for — the largest height in pixels the impostor is drawn at,
// error targets in verify's terms, a byte cap, and which settings they fixed — as part of a bake job, so
// `impostor bake`, batch jobs and the manifest's `request` carry it like any option. The search that meets
// it bakes and draws trials, so it needs the preview renderer: libpreview::bakeForBudget (libpreview/budget.h).
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace libbake {

// Error targets, each checked on the worst view (as verify's thresholds are).
struct BudgetTarget {
    std::optional<double> iou;  // silhouette IoU at least; unset: defaultBudgetIou(screen size)
    double depth_p95 = 0.02;    // 95th-percentile depth error at most, in bounding radii
    double normal_deg = 5.0;    // median normal error at most, degrees (atlases with normals)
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

constexpr int kMinScreenSize = 16, kMaxScreenSize = 2048;  // --screen-size's range, pixels

// --max-bytes: a count of bytes with an optional K, M or G (powers of 1024); false for anything else.
bool parseByteCount(const std::string& text, uint64_t& bytes);

struct BudgetRequest {
    int screen_size = 0;     // pixels, kMinScreenSize to kMaxScreenSize: trials are verified at that size
    BudgetTarget target;
    uint64_t max_bytes = 0;  // cap on the atlas's texture bytes (the manifest's bytes.texture); 0: none
    // The settings the user gave (option names: "resolution", "layers", "axes", "depth-format",
    // "normal-format"): kept in every trial, not searched.
    std::set<std::string> fixed;
    int max_frames = 3;  // animated inputs: trials are verified on this many frames spread over the clip
    // Called between and during trials (serialised): what is being tried, and the fraction of the search's
    // trial count so far. Returning false cancels (Error Cancelled).
    std::function<bool(const std::string& stage, double fraction)> progress;

    bool fixes(const std::string& option) const { return fixed.count(option) > 0; }
    double iou() const { return target.iou ? *target.iou : defaultBudgetIou(screen_size); }
};

// The request's own checks (Error Usage): a screen size in range, a frame count of 1 or more.
void checkBudgetRequest(const BudgetRequest& request);

// The resolutions the search tries for a screen size: 16, 24, 32, 48, 64, 96, ... (2^k and 1.5 x 2^k) up
// to the first at or above twice the screen size (at most 16384).
std::vector<int> budgetResolutions(int screen_size);

}  // namespace libbake
