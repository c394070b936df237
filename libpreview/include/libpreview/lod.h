// `impostor lod MESH -o DIR`: a level-of-detail chain that ends in an impostor, each level chosen by
// measurement. Candidates: the mesh itself, decimated meshes (libbake::decimate, written as .glb and read
// back as an engine or `impostor bake` reads them) and an impostor atlas. At every screen size asked for,
// each candidate is verified against the mesh with verify's metrics from verify's views at that size
// (libpreview::verifyMeshes for meshes, verifyAtlas for the atlas), and the level drawn there is the
// cheapest that meets the target: by triangles, as LOD groups order their levels (the impostor's quad,
// else the decimated mesh with the fewest triangles, else the mesh), or by measured frame time. Costs:
// triangles, GPU bytes as uploaded, and llvmpipe frame times: one instance filling that screen size
// (`frame_ms`) and a crowd of instances that size filling a 512^2 picture (`crowd_ms`; lod.json's `crowd`
// says how many). Everything goes into DIR (lod.json, lod.svg: cost and error against screen size,
// lod_K.glb, impostor/) written whole or not at all.
// Needs a current GL context.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "libbake/budget_request.h"
#include "libbake/decimate.h"
#include "libpreview/scene.h"

namespace libpreview {

enum class LodCost { Triangles, FrameTime, Crowd };

struct LodRequest {
    std::string input;                                   // a static mesh file
    std::string output;                                  // the folder
    std::vector<int> screen_sizes{512, 256, 128, 64, 32};  // pixels of the bounding sphere's height
    libbake::BudgetTarget target;                       // per size; iou unset: defaultBudgetIou(size)
    std::vector<double> ratios{0.5, 0.25, 0.1, 0.03};   // decimated levels, of the mesh's triangles
    libbake::DecimateOptions decimate;                  // bounds (its target_ratio is each of `ratios`)
    int impostor_resolution = 256;                      // the atlas's texels per side (other settings: defaults)
    int views = 0;                                      // verify's views per size; 0: the 28 defaults
    LodCost cost = LodCost::Triangles;                  // what "cheapest" means (lod.json's rule): triangles,
                                                        // frame_ms or crowd_ms
    std::function<bool(const std::string& stage, double fraction)> progress;
};

// The report written as DIR/lod.json (returned). Error Usage for a bad request, the loader's errors for
// the input, OutputFailed when DIR cannot be written.
nlohmann::json buildLod(const LodRequest& request);

}  // namespace libpreview
