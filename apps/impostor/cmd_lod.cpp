// impostor lod MESH -o DIR [--screen-sizes LIST] [--target LIST] [...]: a level-of-detail chain ending in
// an impostor, each level chosen by measurement (libpreview::buildLod).
#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.h"
#include "libbake/error.h"
#include "libpreview/gl_context.h"
#include "libpreview/lod.h"

namespace impostor {

namespace {

template <typename T>
std::vector<T> parseList(const std::string& text, const char* option) {
    std::vector<T> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        std::istringstream one(item);
        T v{};
        if (!(one >> v) || !one.eof())
            throw libbake::Error(libbake::ErrorCode::Usage, "", std::string(option) + ": " + libbake::quotedWord(item) + " is not a number");
        out.push_back(v);
    }
    if (out.empty()) throw libbake::Error(libbake::ErrorCode::Usage, "", std::string(option) + ": an empty list");
    return out;
}

void printLevels(const nlohmann::json& r) {
    std::printf("%-10s %-16s %10s %12s   at (px)\n", "level", "file", "triangles", "GPU bytes");
    for (const auto& l : r["levels"])
        std::printf("%-10s %-16s %10llu %12llu   <= %d\n", l["kind"].get<std::string>().c_str(),
                    l["file"].get<std::string>().c_str(), (unsigned long long)l["triangles"].get<uint64_t>(),
                    (unsigned long long)l["gpu_bytes"].get<uint64_t>(), l["screen_size"].get<int>());
    for (const auto& c : r["candidates"])
        if (c.contains("note")) std::printf("note: %s: %s\n", c["file"].get<std::string>().c_str(), c["note"].get<std::string>().c_str());
}

}  // namespace

std::function<int()> addLodCommand(CLI::App& app, GlobalOptions& global) {
    struct Options {
        libpreview::LodRequest request;
        std::string sizes = "512,256,128,64,32", ratios = "0.5,0.25,0.1,0.03", target, cost = "triangles";
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "lod", "Build a level-of-detail chain (the mesh, decimated meshes, an impostor) chosen by measurement");
    cmd->add_option("input", o->request.input, "Static mesh file: .gltf, .glb, .obj, .ply, .off or .stl")->required();
    cmd->add_option("-o,--output", o->request.output, "Folder to write: lod.json, lod_K.glb, impostor/")
        ->required()
        ->check(notAnOption());
    cmd->add_option("--screen-sizes", o->sizes, "Screen sizes to choose a level for, pixels (16 to 2048)")
        ->capture_default_str();
    cmd->add_option("--target", o->target,
                    "Error targets each level must meet on every view, as bake --target: iou (default 1 - 4/PX, "
                    "at most 0.995), depth_p95 (0.02 R), normal (5 deg), albedo (not checked unless given)");
    cmd->add_option("--ratios", o->ratios, "Decimated levels, fractions of the mesh's triangles (above 0, below 1)")
        ->capture_default_str();
    cmd->add_option("--max-normal-deviation", o->request.decimate.max_normal_deviation_deg,
                    "Decimation: most a collapse may turn a face, degrees (0: unbounded)")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--max-hausdorff", o->request.decimate.max_hausdorff,
                    "Decimation: most a collapse may move the surface, world units (0: unbounded)")
        ->check(CLI::Range(0.0, 1e30))
        ->capture_default_str();
    cmd->add_option("--impostor-resolution", o->request.impostor_resolution, "The impostor atlas's resolution")
        ->check(CLI::Range(16, 4096))
        ->capture_default_str();
    cmd->add_option("--views", o->request.views, "Views per screen size (0: verify's 28 defaults)")
        ->check(CLI::Range(0, 1000))
        ->capture_default_str();
    cmd->add_option("--cost", o->cost,
                    "What the cheapest level is: triangles (the impostor's quad first, as LOD groups order levels) "
                    "or frame-time (one instance at each size, measured on the GL in use) or crowd (a 512^2 "
                    "picture of instances that size, measured on the GL in use)")
        ->check(CLI::IsMember({"triangles", "frame-time", "crowd"}))
        ->capture_default_str();
    cmd->add_flag("-q,--quiet", global.quiet, "No progress bar or table; errors are still printed");
    addGlOption(*cmd, global);
    return [o, &global]() {
        libpreview::LodRequest q = o->request;
        q.screen_sizes = parseList<int>(o->sizes, "--screen-sizes");
        q.ratios = parseList<double>(o->ratios, "--ratios");
        q.cost = o->cost == "frame-time" ? libpreview::LodCost::FrameTime
                 : o->cost == "crowd"    ? libpreview::LodCost::Crowd
                                         : libpreview::LodCost::Triangles;
        std::string why;
        if (!o->target.empty() && !libbake::parseTarget(o->target, q.target, why))
            throw libbake::Error(libbake::ErrorCode::Usage, "", "--target: " + why);
        ProgressBar bar(global.quiet);
        q.progress = [&bar](const std::string& stage, double f) {
            bar.update(stage, f);
            return true;
        };
        libpreview::GlContext gl(16, 16, global.gl);
        const nlohmann::json report = libpreview::buildLod(q);
        bar.finish();
        if (!global.quiet) printLevels(report);
        return 0;
    };
}

}  // namespace impostor
