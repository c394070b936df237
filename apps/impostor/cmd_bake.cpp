// impostor bake INPUT -o OUT_DIR [options]
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/error.h"
#include "libbake/load_mesh.h"

namespace impostor {

namespace {

struct BakeOptions {
    std::string input;
    std::string output;
    std::string layers = "auto";
    std::string axis = "auto";
    std::string maps = "depth,normal,albedo";
    std::string depth_format = "u16";
    std::string normal_format = "oct16";
    int threads = 0;
    libbake::BakeSettings settings;
};

libbake::Error usage(const std::string& why) {
    return libbake::Error(libbake::ErrorCode::Usage, "", why);
}

void resolve(BakeOptions& o) {
    libbake::BakeSettings& s = o.settings;
    if (o.layers == "auto") {
        s.layers = 0;
    } else {
        try {
            size_t used = 0;
            s.layers = std::stoi(o.layers, &used);
            if (used != o.layers.size()) throw std::invalid_argument(o.layers);
        } catch (const std::exception&) {
            throw usage("--layers must be auto or an even number, not '" + o.layers + "'");
        }
    }
    s.axis = o.axis == "x" ? 0 : o.axis == "y" ? 1 : o.axis == "z" ? 2 : -1;
    s.normals = s.albedo = false;
    std::stringstream list(o.maps);
    for (std::string item; std::getline(list, item, ',');) {
        if (item == "depth") continue;  // always written
        if (item == "normal")
            s.normals = true;
        else if (item == "albedo")
            s.albedo = true;
        else
            throw usage("--maps: unknown map '" + item + "' (choose from depth, normal, albedo)");
    }
    if (!libbake::parseDepthFormat(o.depth_format, s.depth_format))
        throw usage("--depth-format must be u8, u16, f16 or f32");
    if (!libbake::parseNormalFormat(o.normal_format, s.normal_format))
        throw usage("--normal-format must be xyz8 or oct16");
}

}  // namespace

std::function<int()> addBakeCommand(CLI::App& app, GlobalOptions& global) {
    auto o = std::make_shared<BakeOptions>();
    CLI::App* cmd = app.add_subcommand("bake", "Bake a mesh into a True Impostors atlas folder");
    libbake::BakeSettings& s = o->settings;
    cmd->add_option("input", o->input, "Mesh file: .gltf, .glb, .obj, .ply, .off or .stl")->required();
    cmd->add_option("-o,--output", o->output, "Atlas folder to write (replaced if it holds an earlier atlas)")
        ->required();
    cmd->add_option("--resolution", s.resolution, "Texels per side of each layer texture (1 to 16384)")
        ->capture_default_str();
    cmd->add_option(
           "--layers", o->layers,
           "Depth layers: auto (the depth complexity the asset has, in pairs, capped by --max-layers) or an "
           "even count from 2 to 64")
        ->capture_default_str();
    cmd->add_option("--max-layers", s.max_layers, "Cap for --layers auto (even, 2 to 64)")
        ->capture_default_str();
    cmd->add_option("--axis", o->axis,
                    "Bake axis: auto (fewest truncated texels, then lowest depth complexity), x, y or z")
        ->check(CLI::IsMember({"auto", "x", "y", "z"}))
        ->capture_default_str();
    cmd->add_option(
           "--maps", o->maps,
           "Comma-separated maps: depth (always), normal, albedo (written only when the asset has colour)")
        ->capture_default_str();
    cmd->add_option("--depth-format", o->depth_format, "Depth encoding: u8, u16 (PNG), f16, f32 (OpenEXR)")
        ->check(CLI::IsMember({"u8", "u16", "f16", "f32"}))
        ->capture_default_str();
    cmd->add_option("--normal-format", o->normal_format,
                    "Normal encoding: oct16 (2 layers per RGBA16 PNG) or xyz8")
        ->check(CLI::IsMember({"xyz8", "oct16"}))
        ->capture_default_str();
    cmd->add_option("--shell-thickness", s.shell_thickness,
                    "Thickness in texels given to open surfaces and paper-thin parts (above 0, at most 64)")
        ->capture_default_str();
    cmd->add_option("--padding", s.padding_texels,
                    "Empty texels between the bounding sphere and the cube faces (1 or more)")
        ->capture_default_str();
    cmd->add_flag("-q,--quiet", global.quiet,
                  "No progress bar, summary or warnings; errors are still printed");
    cmd->add_option("--threads", o->threads, "Worker threads (0: all cores)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();

    return [o, &global]() {
        resolve(*o);
        libbake::validateSettings(o->settings);
        libbake::checkOutputDir(o->output);
        std::unique_ptr<tbb::global_control> threads;
        if (o->threads > 0)
            threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                            size_t(o->threads));

        ProgressBar bar(global.quiet);
        libbake::LoadedMesh loaded = libbake::loadMesh(o->input);
        libbake::SourceInfo src = libbake::describeSource(o->input);
        src.format = loaded.format;
        src.triangles = loaded.mesh.triangleCount();
        src.vertices = loaded.mesh.vertexCount();
        src.warnings = loaded.warnings;
        if (loaded.skipped_primitives)
            src.warnings.push_back(std::to_string(loaded.skipped_primitives) +
                                   " point or line primitives skipped");
        libbake::BakeSettings settings = o->settings;
        settings.progress = [&bar](const std::string& stage, double f) { bar.update(stage, f); };
        libbake::BakeResult result = libbake::bake(loaded.mesh, settings);
        bar.update("write", 0.0);
        nlohmann::json manifest = libbake::writeAtlas(o->output, result, o->settings, src);
        bar.update("write", 1.0);
        bar.finish();
        if (!global.quiet) {
            for (const std::string& w : src.warnings)
                std::fprintf(stderr, "impostor: warning: %s: %s\n", o->input.c_str(), w.c_str());
            const auto& st = result.stats;
            std::printf(
                "%s -> %s: %d x %d, %d layers along %s, %.1f%% covered, %llu truncated texels, %.2f s\n",
                o->input.c_str(), o->output.c_str(), result.stack().resolution, result.stack().resolution,
                result.stack().layers, libbake::axisName(int(result.volume.axis)),
                100.0 * double(st.covered_texels) / double(st.texels),
                (unsigned long long)st.truncated_texels, result.seconds);
        }
        return 0;
    };
}

}  // namespace impostor
