// impostor bake INPUT -o OUT_DIR [options]
#include <tbb/global_control.h>

#include <cctype>
#include <cmath>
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
#include "libpreview/budget.h"
#include "libpreview/gl_context.h"

namespace impostor {

namespace {

void printSummary(const BakeOptions& o, const libbake::BakeOutcome& done) {
    for (const std::string& w : done.source.warnings)
        std::fprintf(stderr, "impostor: warning: %s: %s\n", o.input.c_str(), w.c_str());
    const libbake::BakeResult& r = done.result;
    const auto& st = r.primary().stats;
    if (r.primary().frames.size() > 1)
        std::printf("%zu frames at t = %.3f .. %.3f s, atlas %d x %d\n", r.primary().frames.size(), done.times.front(),
                    done.times.back(), done.manifest["atlas"]["width"].get<int>(),
                    done.manifest["atlas"]["height"].get<int>());
    std::printf("%s -> %s: %d x %d, %d layers along %s, %.1f%% covered, %llu truncated texels, %.2f s\n",
                o.input.c_str(), o.output.c_str(), r.stack().resolution, r.stack().resolution, r.stack().layers,
                libbake::axisName(int(r.volume.axis)), 100.0 * double(st.covered_texels) / double(st.texels),
                (unsigned long long)st.truncated_texels, r.seconds);
}

void printBudget(const libpreview::BudgetResult& b) {
    std::printf("%zu trials at %d px; chosen: trial %zu\n", b.trials.size(), b.budget["screen_size"].get<int>(),
                b.chosen + 1);
    std::printf("  %5s %6s %6s %4s %6s %12s %7s %9s %7s %7s  %s\n", "trial", "res", "axes", "lay", "enc",
                "tex bytes", "IoU", "depth p95", "normal", "albedo", "");
    for (size_t k = 0; k < b.trials.size(); ++k) {
        const libpreview::BudgetTrial& t = b.trials[k];
        const std::string enc = std::string(libbake::depthFormatName(t.depth_format)) + "/" +
                                (t.normal_format == libbake::NormalFormat::Oct16 ? "o16" : "x8");
        if (t.verified)
            std::printf("  %5zu %6d %6s %4d %6s %12llu %7.4f %9.5f %6.2f° %7.1f  %s\n", k + 1, t.resolution,
                        t.axes_list.c_str(), t.layers, enc.c_str(), (unsigned long long)t.texture_bytes, t.iou_min,
                        t.depth_error_p95_max, t.normal_error_median_deg_max, t.albedo_psnr_min,
                        k == b.chosen ? "chosen" : t.meets ? "meets" : "");
        else
            std::printf("  %5zu %6d %6s %4d %6s %12llu  (not verified: %s)\n", k + 1, t.resolution,
                        t.axes_list.c_str(), t.layers, enc.c_str(), (unsigned long long)t.texture_bytes,
                        t.skipped.c_str());
    }
}

// bake --screen-size: the search (libpreview::bakeForBudget) for the job's request, and its table.
int runBudget(const BakeOptions& o, libbake::BakeJob job, ProgressBar& bar, const GlobalOptions& global) {
    const bool quiet = global.quiet;
    job.budget->progress = [&bar](const std::string& stage, double f) {
        bar.update(stage, f);
        return true;
    };
    job.settings.progress = nullptr;
    // The trials are drawn into framebuffer objects: the context's own buffer can stay small.
    libpreview::GlContext gl(16, 16, global.gl);
    const libpreview::BudgetResult result = libpreview::bakeForBudget(job);
    bar.finish();
    if (!quiet) {
        printBudget(result);
        printSummary(o, result.outcome);
    }
    return 0;
}

}  // namespace

std::function<int()> addBakeCommand(CLI::App& app, GlobalOptions& global) {
    auto o = std::make_shared<BakeOptions>();
    CLI::App* cmd = app.add_subcommand("bake", "Bake a mesh into a True Impostors atlas folder");
    cmd->add_option("input", o->input, "Mesh file: .gltf, .glb, .obj, .ply, .off or .stl")->required();
    cmd->add_option("-o,--output", o->output, "Atlas folder to write (replaced if it holds an earlier atlas)")
        ->required()
        ->check(notAnOption());
    addSettingOptions(*cmd, *o);
    cmd->add_flag("-q,--quiet", global.quiet, "No progress bar, summary or warnings; errors are still printed");
    addGlOption(*cmd, global);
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
        if (job.budget) return runBudget(*o, job, bar, global);
        const libbake::BakeOutcome done = libbake::bakeToAtlas(job);
        bar.finish();
        if (!global.quiet) printSummary(*o, done);
        return 0;
    };
}

}  // namespace impostor
