// The command line: subcommands registered, parsed and run; errors mapped to exit statuses.
// Exit statuses: 0 success, 1 a check failed, 2 usage, 3-11 see libbake/error.h and README.md.
#include <cstdio>
#include <exception>
#include <filesystem>

#include "cli.h"
#include "commands.h"
#include "libbake/atlas.h"
#include "libbake/error.h"

namespace impostor {

CLI::Validator notAnOption() {
    return CLI::Validator(
        [](std::string& value) -> std::string {
            if (value.size() > 1 && value[0] == '-')
                return "'" + value + "' looks like an option, not a file name (for a file of that name write ./" + value + ")";
            return "";
        },
        "PATH", "not an option");
}

void checkDistinctOutputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
    namespace fs = std::filesystem;
    auto same = [](const std::string& a, const std::string& b) {
        std::error_code ea, eb;
        return fs::weakly_canonical(fs::absolute(a, ea), ea) == fs::weakly_canonical(fs::absolute(b, eb), eb);
    };
    auto named = [](const NamedPath& p) { return !p.second->empty() && *p.second != "-"; };
    for (auto i = outputs.begin(); i != outputs.end(); ++i) {
        if (!named(*i)) continue;
        for (auto j = i + 1; j != outputs.end(); ++j)
            if (named(*j) && same(*i->second, *j->second))
                throw libbake::Error(libbake::ErrorCode::Usage, *j->second,
                                     std::string(i->first) + " and " + j->first +
                                         " name the same file: give each output a file of its own");
        for (const NamedPath& in : inputs)
            if (named(in) && same(*i->second, *in.second))
                throw libbake::Error(libbake::ErrorCode::Usage, *i->second,
                                     std::string(i->first) + " names the " + in.first + " it reads: refusing to replace it");
    }
}

void checkOutsideAtlas(const std::vector<NamedPath>& outputs, const libbake::Atlas& atlas) {
    std::vector<std::string> files = {"manifest.json"};
    for (const libbake::AtlasAxis& ax : atlas.bakes)
        for (const auto* maps : {&ax.depth_files, &ax.normal_files, &ax.albedo_files})
            for (const libbake::MapFile& m : *maps) files.push_back(m.file);
    if (atlas.document.contains("shader_data") && atlas.document["shader_data"].is_object())
        for (const auto& [key, e] : atlas.document["shader_data"].items())
            if (e.is_object() && e.contains("file") && e["file"].is_string()) files.push_back(e["file"].get<std::string>());
    for (std::string& f : files) f = (std::filesystem::path(atlas.dir) / f).string();
    std::vector<NamedPath> inputs;
    for (const std::string& f : files) inputs.push_back({"atlas file", &f});
    checkDistinctOutputs(outputs, inputs);
}

void addGlOption(CLI::App& cmd, GlobalOptions& global) {
    cmd.add_option_function<std::string>(
           "--gl", [&global](const std::string& s) { libpreview::parseGlApi(s, global.gl); },
           "How to get OpenGL: egl (a GPU's driver, else Mesa's llvmpipe without a display), osmesa (llvmpipe), "
           "auto (IMPOSTOR_GL where set, else a GPU through EGL, else osmesa)")
        ->check(CLI::IsMember({"auto", "egl", "osmesa"}))
        ->default_str("auto");
}

int run(int argc, char** argv) {
    CLI::App app{"impostor: True Impostors atlas baker (multi-layer depth, normals, albedo)"};
    app.require_subcommand(1);
    // What manifests record as "generator" (and batch compares to skip up-to-date atlases): scripts and farm
    // logs ask the executable for it.
    app.set_version_flag("--version", std::string("impostor ") + libbake::version());
    impostor::GlobalOptions global;
    std::function<int()> run;
    auto bake = impostor::addBakeCommand(app, global);
    auto info = impostor::addInfoCommand(app, global);
    auto preview = impostor::addPreviewCommand(app, global);
    auto verify = impostor::addVerifyCommand(app, global);
    auto batch = impostor::addBatchCommand(app, global);
    auto lod = impostor::addLodCommand(app, global);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // One line in the form every error has; --help lists the options.
        std::fprintf(stderr, "impostor: error: %s (see --help)\n", libbake::printable(e.what(), 2000).c_str());
        return libbake::exitStatus(libbake::ErrorCode::Usage);
    }
    try {
        for (CLI::App* sub : app.get_subcommands()) {
            if (sub->get_name() == "bake") return bake();
            if (sub->get_name() == "info") return info();
            if (sub->get_name() == "preview") return preview();
            if (sub->get_name() == "verify") return verify();
            if (sub->get_name() == "batch") return batch();
            if (sub->get_name() == "lod") return lod();
        }
    } catch (const libbake::Error& e) {
        std::fprintf(stderr, "impostor: error: %s\n", e.describe().c_str());
        return libbake::exitStatus(e.code());
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "impostor: error: out of memory (in no step that names its file: please report it)\n");
        return libbake::exitStatus(libbake::ErrorCode::TooLarge);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "impostor: internal error: %s\n", libbake::printable(e.what(), 2000).c_str());
        return libbake::exitStatus(libbake::ErrorCode::Internal);
    }
    return libbake::exitStatus(libbake::ErrorCode::Usage);
}

}  // namespace impostor
