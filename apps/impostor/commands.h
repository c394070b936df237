// The `impostor` command line: each subcommand registers its options and runs libbake; no algorithm here.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "libbake/atlas.h"
#include "libpreview/gl_context.h"

namespace impostor {

struct GlobalOptions {
    bool quiet = false;
    libpreview::GlApi gl = libpreview::GlApi::Auto;  // --gl: how the preview renderer gets its OpenGL
};

// --gl auto|egl|osmesa on a subcommand that draws (preview, verify, and the bakes that draw trials).
void addGlOption(CLI::App& cmd, GlobalOptions& global);

// For options that name a file or folder to write: CLI11 gives an option its required value even where the
// next argument is an option it does not know there (`verify ... --json --quiet` wrote a file named
// "--quiet"), so a value that starts with '-' (other than "-" itself) is refused as a misplaced option
// (usage, exit 2); a file of such a name is written as ./-NAME.
CLI::Validator notAnOption();

// Refuses (usage, exit 2) two outputs that name one file, or an output that names a file the command reads:
// the one written last would be all that is left of them (`preview -o a.png --steps a.png` kept the steps
// map; `verify M.glb ATLAS --json M.glb` replaced the mesh). Empty names and "-" (standard output) are skipped.
using NamedPath = std::pair<const char*, const std::string*>;
void checkDistinctOutputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs = {});
// The same for the files of the atlas a command draws (its manifest, layer images and shader data):
// `preview ATLAS -o ATLAS/depth_0.png` replaced a layer of the atlas it had just drawn.
void checkOutsideAtlas(const std::vector<NamedPath>& outputs, const libbake::Atlas& atlas);

// Each returns the function that runs the subcommand once parsing succeeded (its exit status).
std::function<int()> addBakeCommand(CLI::App& app, GlobalOptions& global);
std::function<int()> addInfoCommand(CLI::App& app, GlobalOptions& global);
std::function<int()> addPreviewCommand(CLI::App& app, GlobalOptions& global);
std::function<int()> addVerifyCommand(CLI::App& app, GlobalOptions& global);
std::function<int()> addBatchCommand(CLI::App& app, GlobalOptions& global);
std::function<int()> addLodCommand(CLI::App& app, GlobalOptions& global);

// A one-line progress bar on stderr when it is a terminal and not --quiet; silent otherwise.
class ProgressBar {
  public:
    explicit ProgressBar(bool quiet);
    ~ProgressBar();
    // `detail` follows the percentage on the same line ("12/100, ETA 40 s").
    void update(const std::string& stage, double fraction, const std::string& detail = "");
    void finish();

  private:
    bool active_;
    std::string stage_;
    int last_percent_ = -1;
    std::string last_detail_;
};

}  // namespace impostor
