// libFuzzer target: batch job files. The input is a JSON Lines file of jobs (every line through the depth
// check, the parser, the output-name rules and the collision check), each entry turned into a bake job (every
// option key with its type's range and integrality) and its settings and frame request checked, as
// `impostor batch` does before it bakes. Any exception but libbake::Error is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "libbake/batch.h"
#include "libbake/error.h"

namespace {

const std::string& scratch() {
    static const std::string dir = [] {
        const auto d = std::filesystem::temp_directory_path() / ("impostor-fuzz-batch-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        static std::string keep = d.string();
        std::atexit([] { std::error_code ec; std::filesystem::remove_all(keep, ec); });
        return d.string();
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = scratch() + "/jobs.jsonl";
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        const std::vector<libbake::BatchEntry> entries = libbake::readBatch(path);
        const libbake::BakeJob defaults;
        for (const libbake::BatchEntry& e : entries) {
            libbake::inShard(e, 1, 3);
            if (!e.error.empty()) continue;
            try {
                const libbake::BakeJob job = libbake::batchJob(e, defaults, scratch() + "/root");
                libbake::validateSettings(job.settings);
                libbake::checkFrameRequest(job.frames);
            } catch (const libbake::Error&) {
            }
        }
    } catch (const libbake::Error&) {
    }
    return 0;
}
