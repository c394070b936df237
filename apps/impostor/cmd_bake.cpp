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

// --max-bytes: a count of bytes, with an optional K, M or G (powers of 1024).
uint64_t parseBytes(const std::string& text) {
    size_t used = 0;
    double v = -1.0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    double unit = 1.0;
    if (used > 0 && used + 1 == text.size()) {
        const char c = char(std::toupper(static_cast<unsigned char>(text[used])));
        unit = c == 'K' ? 1024.0 : c == 'M' ? 1048576.0 : c == 'G' ? 1073741824.0 : 0.0;
        if (unit > 0.0) ++used;
    }
    if (used == 0 || used != text.size() || !(v * unit >= 1.0) || v * unit > 1e15)
        throw libbake::Error(libbake::ErrorCode::Usage, "",
                             "--max-bytes must be a byte count (1 or more, K, M or G for 1024, 1024^2, 1024^3), not '" +
                                 text + "'");
    return uint64_t(std::llround(v * unit));
}

struct BudgetOptions {
    int screen_size = 0;
    std::string target, max_bytes;
    CLI::Option* o_screen = nullptr;
    CLI::Option *o_resolution = nullptr, *o_layers = nullptr, *o_axes = nullptr, *o_depth = nullptr,
                *o_normal = nullptr;
};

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

// bake --screen-size: the request from the options, the search (libpreview::bakeForBudget), its table.
int runBudget(const BakeOptions& o, const BudgetOptions& b, libbake::BakeJob job, ProgressBar& bar, bool quiet) {
    libpreview::BudgetRequest rq;
    rq.screen_size = b.screen_size;
    std::string why;
    if (!b.target.empty() && !libpreview::parseTarget(b.target, rq.target, why))
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--target: " + why);
    if (!b.max_bytes.empty()) rq.max_bytes = parseBytes(b.max_bytes);
    rq.fixed_resolution = b.o_resolution->count() > 0;
    rq.fixed_layers = b.o_layers->count() > 0;
    rq.fixed_axes = b.o_axes->count() > 0;
    rq.fixed_depth_format = b.o_depth->count() > 0;
    rq.fixed_normal_format = b.o_normal->count() > 0;
    rq.progress = [&bar](const std::string& stage, double f) {
        bar.update(stage, f);
        return true;
    };
    libpreview::checkBudgetRequest(rq);  // a usage error before the GL context, not after
    job.settings.progress = nullptr;
    // The trials are drawn into framebuffer objects: the context's own buffer can stay small.
    libpreview::GlContext gl(16, 16);
    const libpreview::BudgetResult result = libpreview::bakeForBudget(job, rq);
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
        ->required();
    addSettingOptions(*cmd, *o);
    auto b = std::make_shared<BudgetOptions>();
    auto number = [](double v) {
        std::ostringstream t;
        t << v;
        return t.str();
    };
    b->o_screen = cmd->add_option(
        "--screen-size", b->screen_size,
        "Bake only what the scene needs: PX, the largest height in pixels the impostor is drawn at (" +
            std::to_string(libpreview::kMinScreenSize) + " to " + std::to_string(libpreview::kMaxScreenSize) + "). "
        "Searches resolution, axes, layers and encodings (those not given on the command line) for the smallest "
        "atlas that meets --target, by trial bakes verified from the default views at PX x PX");
    cmd->add_option("--target", b->target,
                    "With --screen-size: error targets in verify's terms, every view meeting each, e.g. "
                    "iou=0.99,depth_p95=0.01,normal=3,albedo=30 (defaults: iou 1 - 4/PX, about a pixel of outline "
                    "error, at most 0.995; depth_p95=" + number(libpreview::BudgetTarget{}.depth_p95) +
                        ", normal=" + number(libpreview::BudgetTarget{}.normal_deg) + "; albedo unchecked)");
    cmd->add_option("--max-bytes", b->max_bytes,
                    "With --screen-size: the most texture bytes the atlas may take (as the manifest's bytes.texture; "
                    "K, M, G: powers of 1024); exit 1 when nothing within it meets the target");
    b->o_resolution = cmd->get_option("--resolution");
    b->o_layers = cmd->get_option("--layers");
    b->o_axes = cmd->get_option("--axes");
    b->o_depth = cmd->get_option("--depth-format");
    b->o_normal = cmd->get_option("--normal-format");
    cmd->add_flag("-q,--quiet", global.quiet, "No progress bar, summary or warnings; errors are still printed");
    cmd->add_option("--threads", o->threads, "Worker threads (0: all cores)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();

    return [o, b, &global]() {
        o->resolve();
        if (b->o_screen->count() == 0 && (!b->target.empty() || !b->max_bytes.empty()))
            throw libbake::Error(libbake::ErrorCode::Usage, "", "--target and --max-bytes need --screen-size");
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
        if (b->o_screen->count() > 0) return runBudget(*o, *b, job, bar, global.quiet);
        const libbake::BakeOutcome done = libbake::bakeToAtlas(job);
        bar.finish();
        if (!global.quiet) printSummary(*o, done);
        return 0;
    };
}

}  // namespace impostor
