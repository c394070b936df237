// libFuzzer target: the option parser and the sequence pattern. Lines of the input are the arguments of
// `impostor bake` (the bake options: BakeOptions::resolve, the settings check) or of the camera and
// render options of preview and verify (ViewOptions::resolve, the camera rig, the render options); the
// first line, as a path, also goes through the sequence pattern rules.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "bake_options.h"
#include "libbake/error.h"
#include "libbake/frames.h"
#include "view_options.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<std::string> args;
    std::stringstream in(std::string(reinterpret_cast<const char*>(data), size));
    for (std::string line; std::getline(in, line) && args.size() < 64;) args.push_back(line);
    if (args.empty()) return 0;
    try {
        libbake::isMeshSequence(args.front());
        libbake::openMeshSequence("/nonexistent-impostor-fuzz/" + args.front(), {});
    } catch (const libbake::Error&) {
    }
    std::vector<const char*> argv = {"impostor"};
    for (const std::string& a : args) argv.push_back(a.c_str());
    const bool view = !args.front().empty() && (args.front()[0] & 1);
    try {
        CLI::App app;
        if (view) {
            impostor::ViewOptions v;
            v.add(app, "64x64");
            app.parse(int(argv.size()), const_cast<char**>(argv.data()));
            v.resolve();
            v.rig();
            v.render(libbake::Atlas{});
        } else {
            impostor::BakeOptions o;
            impostor::addSettingOptions(app, o);
            app.parse(int(argv.size()), const_cast<char**>(argv.data()));
            o.resolve();
            libbake::validateSettings(o.job().settings);
        }
    } catch (const CLI::Error&) {
    } catch (const libbake::Error&) {
    }
    return 0;
}
