// impostor info ATLAS_DIR [--json]
#include <cstdio>
#include <memory>

#include "commands.h"
#include "libbake/atlas.h"

namespace impostor {

std::function<int()> addInfoCommand(CLI::App& app, GlobalOptions&) {
    struct Options {
        std::string dir;
        bool json = false;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("info", "Describe a baked atlas folder in words");
    cmd->add_option("atlas", o->dir, "Atlas folder (holds manifest.json)")->required();
    cmd->add_flag("--json", o->json, "Print the manifest itself");
    return [o]() {
        const libbake::Atlas atlas = libbake::readAtlas(o->dir);
        const std::string text = o->json ? atlas.document.dump(2) + "\n" : libbake::describeAtlas(atlas);
        std::fputs(text.c_str(), stdout);
        return 0;
    };
}

}  // namespace impostor
