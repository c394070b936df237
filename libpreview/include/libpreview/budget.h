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
#include "libbake/budget_request.h"

namespace libpreview {

// The request (screen size, targets, byte cap, fixed settings) is a bake job's (libbake/budget_request.h);
// its names are here too, as they were.
using libbake::budgetResolutions;
using libbake::BudgetRequest;
using libbake::BudgetTarget;
using libbake::checkBudgetRequest;
using libbake::defaultBudgetIou;
using libbake::kMaxScreenSize;
using libbake::kMinScreenSize;
using libbake::parseTarget;
using libbake::targetJson;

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

// The search for job.budget (Error Usage when the job has none).
BudgetResult bakeForBudget(const libbake::BakeJob& job);
// Runs the search, then writes the chosen atlas (the trial's bake itself) to job.output with the `budget`
// key in its manifest. Order: for each axes count (1, 2, 3), a binary search over resolutions (16, 24, 32,
// 48, 64, ... up to twice the screen size) for the smallest that meets the target with the default layers
// and encodings, skipping bakes with more bytes than the best so far or the cap; then, on the smallest,
// u8 depth, xyz8 normals and fewer layers, each kept where the target still holds. Error TargetUnmet
// (exit 1) naming the input and the closest trial's figures when no setting within the limits meets the
// target (nothing is written); Usage for a request out of range.
BudgetResult bakeForBudget(const libbake::BakeJob& job, const BudgetRequest& request);
}  // namespace libpreview
