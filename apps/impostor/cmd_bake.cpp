// impostor bake INPUT -o OUT_DIR [options]
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <sstream>

#include "bake_options.h"
#include "commands.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/bake_job.h"
#include "libbake/error.h"
#include "libbake/frames.h"
#include "libbake/load_mesh.h"

namespace impostor {

namespace {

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
    cmd->add_option("input", o->input, "Mesh file: .gltf, .glb, .obj, .ply, .off or .stl")->required();
    cmd->add_option("-o,--output", o->output, "Atlas folder to write (replaced if it holds an earlier atlas)")
        ->required();
    addSettingOptions(*cmd, *o);
    cmd->add_flag("-q,--quiet", global.quiet, "No progress bar, summary or warnings; errors are still printed");
    cmd->add_option("--threads", o->threads, "Worker threads (0: all cores)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();

    return [o, &global]() {
        o->resolve();
        std::unique_ptr<tbb::global_control> threads;
        if (o->threads > 0)
            threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                            size_t(o->threads));
        ProgressBar bar(global.quiet);
        libbake::BakeJob job = o->job();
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
