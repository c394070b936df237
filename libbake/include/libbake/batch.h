// Baking an asset library in one process: jobs from a JSON Lines file or a folder, each baked as
// `impostor bake` would (bakeToAtlas), one record per asset, up-to-date atlases skipped, a stable
// partition into shards for several machines.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "libbake/bake_job.h"

namespace libbake {

// One asset: a line of a JSON Lines file, or a mesh found in a folder.
struct BatchEntry {
    std::string input;       // the mesh (or sequence pattern, or .txt list), resolved against the jobs file
    std::string output;      // the atlas folder, relative to the output root
    nlohmann::json options;  // bake options by their command-line names without the dashes, - as _
    std::string where;       // "jobs.jsonl:12", or the folder, for messages
    std::string error;       // a line that could not be read: why (the entry then fails with status 2)
};

// A JSON Lines file (one object per line: "input" required, "output" (default: the input's stem), any
// bake option: resolution, layers, max_layers, axis, axes, maps, depth_format, normal_format, shell_thickness,
// open_surfaces, padding, gutter, animation, frames, fps, time_range, loop, sequence_fps, rebuild_bvh, compression; blank
// lines and lines starting with # are skipped) or a folder (every .gltf, .glb, .obj, .ply, .off and .stl in
// it, sorted by name, output = the file's stem). Error InputMissing when `jobs` does not exist.
std::vector<BatchEntry> readBatch(const std::string& jobs);

// The stable partition: the entry is in shard `index` of `count` iff FNV-1a(output) % count == index, so
// adding or removing an asset moves no other asset between shards.
bool inShard(const BatchEntry& entry, int index, int count);

// The entry's options applied on top of `defaults` (given by the option names `given`), output under
// `out_root`, checked as a whole (checkBakeJob). Error Usage naming the key for an unknown option or a bad value.
BakeJob batchJob(const BatchEntry& entry, const BakeJob& defaults, const std::string& out_root,
                 const std::set<std::string>& given = {});

// True when `job.output` holds an atlas baked by this version from the same input bytes (SHA-1) with the
// same request (requestJson).
bool atlasUpToDate(const BakeJob& job);

struct BatchRecord {
    std::string input, output;
    std::string status = "ok";  // "ok", "failed" or "skipped"; with BatchOptions::dry_run "pending" (to bake)
    int shard = 0;              // the shard it belongs to (of BatchOptions::shard_count)
    int exit_code = 0;          // what `impostor bake` would have exited with
    std::string message;        // the error, or the warnings
    double load_seconds = 0.0, bake_seconds = 0.0, write_seconds = 0.0, seconds = 0.0;
    uint64_t bytes = 0;  // the atlas's files
    nlohmann::json toJson() const;
};

struct BatchOptions {
    std::string out_root;
    BakeJob defaults;  // every option a line does not set
    std::set<std::string> given;  // the option names the defaults were given by (kept by a --screen-size search)
    // How one job is baked: bakeToAtlas when empty. A job with a screen size (job.budget) needs the preview's
    // search (libpreview::bakeForBudget): the command line passes one that runs it.
    std::function<BakeOutcome(const BakeJob&)> bake;
    bool force = false;  // re-bake up-to-date atlases
    bool dry_run = false;  // bake and write nothing: each asset "pending", "skipped" (up to date) or "failed"
    int shard_index = 0, shard_count = 1;
};

// Bakes every entry of the shard in turn; one asset's failure never stops the others. `done` is called after
// each asset with its record and the count done so far of `total` (the shard's size).
std::vector<BatchRecord> runBatch(const std::vector<BatchEntry>& entries, const BatchOptions& options,
                                  const std::function<void(const BatchRecord&, size_t done, size_t total)>& done);

}  // namespace libbake
