// The bake options `impostor bake` and `impostor batch` share (a batch's defaults for every asset).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "libbake/bake_job.h"

namespace impostor {

struct BakeOptions {
    std::string input;
    std::string output;
    std::string layers = "auto";
    std::string axis = "auto";
    std::string axes = "auto";
    std::string maps = "depth,normal,albedo";
    std::string depth_format = "u16";
    std::string normal_format = "oct16";
    int threads = 0;
    libbake::BakeSettings settings;
    libbake::FrameRequest frames;
    std::string time_range;
    bool no_loop = false, rebuild_bvh = false;
    std::string compression = "fast";
    bool reproducible = false;
    bool animated() const { return !frames.animation.empty() || frames.frames > 0 || frames.fps > 0.0; }
    // Checks and converts the string options into settings (libbake::Error Usage); call after parsing.
    void resolve();
    // The job these options describe (after resolve()).
    libbake::BakeJob job() const {
        libbake::BakeJob j;
        j.input = input;
        j.output = output;
        j.settings = settings;
        j.animated = animated();
        j.frames = frames;
        return j;
    }
};

// Registers every bake setting (not the input, the output or --threads) on `cmd`.
void addSettingOptions(CLI::App& cmd, BakeOptions& o);

}  // namespace impostor
