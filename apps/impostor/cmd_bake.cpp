// impostor bake INPUT -o OUT_DIR [options]
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/bake_job.h"
#include "libbake/error.h"
#include "libbake/frames.h"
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
    libbake::FrameRequest frames;
    std::string time_range;
    bool no_loop = false, rebuild_bvh = false;
    bool animated() const { return !frames.animation.empty() || frames.frames > 0 || frames.fps > 0.0; }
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
    if (!o.time_range.empty()) {
        const auto comma = o.time_range.find(',');
        try {
            if (comma == std::string::npos) throw std::invalid_argument("");
            o.frames.start = std::stod(o.time_range.substr(0, comma));
            o.frames.end = std::stod(o.time_range.substr(comma + 1));
            o.frames.has_range = true;
        } catch (const std::exception&) {
            throw usage("--time-range must be START,END in seconds, not '" + o.time_range + "'");
        }
    }
    o.frames.loop = !o.no_loop;
    s.refit = !o.rebuild_bvh;
    if (s.gutter < 0 || s.gutter > 64) throw usage("--gutter must be 0 to 64 texels");
}

void printSummary(const BakeOptions& o, const libbake::BakeOutcome& done) {
    for (const std::string& w : done.source.warnings)
        std::fprintf(stderr, "impostor: warning: %s: %s\n", o.input.c_str(), w.c_str());
    const libbake::BakeResult& r = done.result;
    const auto& st = r.stats;
    if (r.frames.size() > 1)
        std::printf("%zu frames at t = %.3f .. %.3f s, atlas %d x %d\n", r.frames.size(), done.times.front(),
                    done.times.back(), done.manifest["atlas"]["width"].get<int>(),
                    done.manifest["atlas"]["height"].get<int>());
    std::printf("%s -> %s: %d x %d, %d layers along %s, %.1f%% covered, %llu truncated texels, %.2f s\n",
                o.input.c_str(), o.output.c_str(), r.stack().resolution, r.stack().resolution, r.stack().layers,
                libbake::axisName(int(r.volume.axis)), 100.0 * double(st.covered_texels) / double(st.texels),
                (unsigned long long)st.truncated_texels, r.seconds);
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
    cmd->add_option("--animation", o->frames.animation,
                    "Bake an animation: the glTF clip by name or index (frames then default to 30 fps)");
    cmd->add_option("--frames", o->frames.frames, "Frames over the clip (1 to 4096)")
        ->check(CLI::Range(1, 4096));
    cmd->add_option("--fps", o->frames.fps, "Frames per second over the clip, instead of --frames");
    cmd->add_option("--time-range", o->time_range, "START,END in seconds (default: the clip's keyframes)");
    cmd->add_flag("--no-loop", o->no_loop,
                  "Sample [start, end] with both ends (default: a loop, [start, end))");
    cmd->add_option("--sequence-fps", o->frames.sequence_fps,
                    "Time between the files of a mesh sequence (INPUT with %d, or a .txt list of files)")
        ->capture_default_str();
    cmd->add_option("--gutter", s.gutter, "Empty texels around each frame's tile (0 to 64)")
        ->capture_default_str();
    cmd->add_flag("--rebuild-bvh", o->rebuild_bvh, "Rebuild the BVH for every frame instead of refitting it");
    cmd->add_option("--threads", o->threads, "Worker threads (0: all cores)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();

    return [o, &global]() {
        resolve(*o);
        std::unique_ptr<tbb::global_control> threads;
        if (o->threads > 0)
            threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                            size_t(o->threads));
        ProgressBar bar(global.quiet);
        libbake::BakeJob job;
        job.input = o->input;
        job.output = o->output;
        job.settings = o->settings;
        job.animated = o->animated();
        job.frames = o->frames;
        job.settings.progress = [&bar](const std::string& stage, double f) {
            bar.update(stage, f);
            return true;
        };
        const libbake::BakeOutcome done = libbake::bakeToAtlas(job);
        bar.finish();
        if (!global.quiet) printSummary(*o, done);
        return 0;
    };
}

}  // namespace impostor
