// `impostor bake` as one call: load a mesh (or a glTF clip, or a mesh sequence), bake it, write the atlas.
// The stages are bake.h, frames.h, load_mesh.h and atlas.h; this is their usual order.
#pragma once

#include <string>
#include <vector>

#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/budget_request.h"
#include "libbake/frames.h"

namespace libbake {

struct BakeJob {
    std::string input;   // a mesh file, a sequence pattern (walk_%03d.obj) or a .txt list of mesh files
    std::string output;  // the atlas folder (replaced when it holds an earlier atlas)
    BakeSettings settings;
    bool animated = false;  // bake the glTF clip `frames` names (a sequence is always animated)
    FrameRequest frames;
    // --screen-size: bake the smallest atlas that meets the targets there (libpreview::bakeForBudget, which
    // needs a GL context; bakeToAtlas refuses a job that has one). Unset: bake the settings as they are.
    std::optional<BudgetRequest> budget;
};

struct BakeOutcome {
    BakeResult result;
    SourceInfo source;        // with every warning for the user (the loader's, skipped primitives, inside out)
    nlohmann::json manifest;  // as written
    std::vector<double> times;
    double load_seconds = 0.0, bake_seconds = 0.0, write_seconds = 0.0;
    uint64_t bytes = 0;  // the atlas's files
};


// The inside-out rule: a closed mesh seen from outside is met on a front face first; mostly back faces
// first means its winding is reversed, and the winding rule bakes it as shells, not a solid. The warning,
// or empty.
std::string insideOutWarning(const BakeStats& stats);
// More paper-thin intervals than covered texels: most of the surface is pairs of coincident opposite
// faces (back-to-back cards, or a mesh with an inside-out copy of itself, whose first crossing is still a
// front face); they bake as thin shells. The warning, or empty.
std::string coincidentFacesWarning(const BakeStats& stats);

// The SHA-1 a manifest records for `input` (a sequence's first file); Error InputMissing.
std::string inputSha1(const std::string& input);

// The stages of bakeToAtlas, for callers that bake one input more than once (bake --screen-size's trials).
// The job's frames: its mesh sequence, its glTF clip, or the static mesh (Error from the loaders).
FrameSet loadJobFrames(const BakeJob& job);
// What the manifest's `source` says about them (the loader's warnings, the request).
SourceInfo jobSource(const BakeJob& job, const FrameSet& frames);
// Settings that fit an atlas of `frame_count` tiles (Error TooLarge / Usage otherwise); nothing for one frame.
void validateFrameCount(const BakeSettings& settings, int frame_count);
// Bakes the frames (one mesh or an animation); the inside-out and coincident-faces warnings go to
// `warnings` when given. With the mesh's topology closed and consistently oriented, the inside-out rule on
// rays is left out: jobSource has then said from the topology whether the mesh is inside out.
BakeResult bakeJobFrames(const FrameSet& frames, const BakeSettings& settings, std::vector<std::string>* warnings,
                         const std::optional<Topology>& topology = std::nullopt);
// Writes `out.result` with `out.source` to job.output and fills the manifest, write time and bytes.
BakeOutcome writeOutcome(const BakeJob& job, BakeOutcome out);

// Checks the settings and the output folder before loading anything, then loads, bakes and writes.
// Throws libbake::Error with the file concerned; leaves no output behind on failure.
BakeOutcome bakeToAtlas(const BakeJob& job);

}  // namespace libbake
