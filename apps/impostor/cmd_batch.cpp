// impostor batch JOBS -o OUT_ROOT [--report FILE] [--force] [--shard I/N] [bake options]
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>

#include "bake_options.h"
#include "commands.h"
#include "libbake/atomic_write.h"
#include "libbake/batch.h"
#include "libbake/error.h"
#include "libpreview/budget.h"
#include "libpreview/gl_context.h"

namespace impostor {

namespace {

// The exit status of a batch that finished with one or more failed assets (README, "Exit statuses").
constexpr int kSomeAssetsFailed = 13;

struct BatchCliOptions {
    std::string jobs, out_root, report, shard = "0/1";
    bool force = false, dry_run = false;
    BakeOptions bake;  // defaults for every asset
};

void parseShard(const std::string& s, int& index, int& count) {
    const auto slash = s.find('/');
    try {
        size_t a = 0, b = 0;
        if (slash == std::string::npos) throw std::invalid_argument(s);
        index = std::stoi(s.substr(0, slash), &a);
        count = std::stoi(s.substr(slash + 1), &b);
        if (a != slash || b != s.size() - slash - 1) throw std::invalid_argument(s);
    } catch (const std::exception&) {
        index = count = -1;
    }
    if (count < 1 || count > 100000 || index < 0 || index >= count)
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--shard '" + s + "' must be I/N with 0 <= I < N");
}

std::string eta(double elapsed, size_t done, size_t total) {
    if (done == 0) return "";
    const double left = elapsed / double(done) * double(total - done);
    char buf[64];
    std::snprintf(buf, sizeof buf, ", ETA %.0f s", left);
    return buf;
}

void writeReport(const std::string& path, const std::vector<libbake::BatchRecord>& records) {
    libbake::writeFileAtomically(path, [&](const std::string& tmp) {
        std::ofstream f(tmp);
        for (const auto& r : records) f << r.toJson().dump() << "\n";
        f.close();
        if (!f) throw libbake::Error(libbake::ErrorCode::OutputFailed, path, "cannot write the report");
    });
}

int runBatchCommand(BatchCliOptions& o, const GlobalOptions& global) {
    o.bake.resolve();
    libbake::BatchOptions bo;
    bo.out_root = o.out_root;
    bo.force = o.force;
    bo.dry_run = o.dry_run;
    parseShard(o.shard, bo.shard_index, bo.shard_count);
    bo.defaults = o.bake.job();
    bo.defaults.settings.reproducible = true;  // the same jobs give the same bytes on every run and machine
    bo.given = o.bake.givenNames();
    // Jobs with a screen size (--screen-size, or a line's "screen_size") are searched with trials drawn by the
    // preview renderer: one GL context for the batch, made when the first such job comes.
    std::unique_ptr<libpreview::GlContext> gl;
    bo.bake = [&gl, &global](const libbake::BakeJob& job) {
        if (!job.budget) return libbake::bakeToAtlas(job);
        if (!gl) gl = std::make_unique<libpreview::GlContext>(16, 16, global.gl);
        return libpreview::bakeForBudget(job).outcome;
    };
    std::error_code ec;
    if (!o.report.empty() && o.report != "-" &&
        !std::filesystem::is_directory(std::filesystem::absolute(o.report, ec).parent_path(), ec))
        throw libbake::Error(libbake::ErrorCode::OutputFailed, o.report, "its folder does not exist");
    // The jobs are read before the root is made: a batch that cannot start leaves nothing behind.
    const std::vector<libbake::BatchEntry> entries = libbake::readBatch(o.jobs);
    // The report replaces its file at the end: never the jobs file or a mesh the batch reads (`--report
    // jobs.jsonl` replaced the list). Only the entries of the report's file name are resolved.
    checkDistinctOutputs({{"--report", &o.report}}, {{"jobs file", &o.jobs}});
    const std::filesystem::path report_name = std::filesystem::path(o.report).filename();
    for (const libbake::BatchEntry& e : entries)
        if (!o.report.empty() && std::filesystem::path(e.input).filename() == report_name)
            checkDistinctOutputs({{"--report", &o.report}}, {{"mesh", &e.input}});
    if (!o.dry_run) std::filesystem::create_directories(o.out_root, ec);
    if (!o.dry_run && !std::filesystem::is_directory(o.out_root, ec))
        throw libbake::Error(libbake::ErrorCode::OutputFailed, o.out_root, "cannot create the output folder");
    std::unique_ptr<tbb::global_control> threads;
    if (o.bake.threads > 0)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                        size_t(o.bake.threads));
    ProgressBar bar(global.quiet);
    const auto t0 = std::chrono::steady_clock::now();
    size_t failed = 0, skipped = 0;
    const std::vector<libbake::BatchRecord> records = libbake::runBatch(
        entries, bo, [&](const libbake::BatchRecord& r, size_t done, size_t total) {
            failed += r.status == "failed";
            skipped += r.status == "skipped";
            if (o.report == "-") {
                std::printf("%s\n", r.toJson().dump().c_str());
                std::fflush(stdout);
            }
            const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            bar.update("batch", double(done) / double(std::max<size_t>(total, 1)),
                       std::to_string(done) + "/" + std::to_string(total) + " assets" + eta(elapsed, done, total));
        });
    bar.finish();
    if (!o.report.empty() && o.report != "-") writeReport(o.report, records);
    if (!global.quiet) {
        for (const auto& r : records)
            if (r.status == "failed") std::fprintf(stderr, "impostor: error: %s\n", r.message.c_str());
        std::fprintf(o.report == "-" ? stderr : stdout, "%zu assets: %zu %s, %zu up to date, %zu failed\n",
                     records.size(), records.size() - failed - skipped, o.dry_run ? "to bake" : "baked", skipped,
                     failed);
    }
    return failed ? kSomeAssetsFailed : 0;
}

}  // namespace

std::function<int()> addBatchCommand(CLI::App& app, GlobalOptions& global) {
    auto o = std::make_shared<BatchCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "batch", "Bake many assets in one process: a JSON Lines file of jobs, or a folder of meshes");
    cmd->add_option("jobs", o->jobs,
                    "JSON Lines file (one object per line: input, output, any bake option by its name without "
                    "dashes, - as _) or a folder (every mesh in it, the options below)")
        ->required();
    cmd->add_option("-o,--output", o->out_root, "Output root: each asset's atlas in a folder below it")
        ->required()
        ->check(notAnOption());
    cmd->add_option("--report", o->report,
                    "Write one JSON line per asset (input, output, status, shard, exit_code, message, seconds, bytes) to "
                    "FILE ('-': standard output, as each finishes)");
    cmd->add_flag("--force", o->force, "Re-bake assets whose atlas is up to date");
    cmd->add_flag("--dry-run", o->dry_run,
                  "Bake and write nothing: the report says of each asset of the shard \"pending\" (to bake), "
                  "\"skipped\" (up to date) or \"failed\" (a bad line or option)");
    cmd->add_option("--shard", o->shard,
                    "Bake only shard I of N (0 <= I < N): a stable partition by output name, for several "
                    "processes or machines")
        ->capture_default_str();
    addSettingOptions(*cmd, o->bake);
    cmd->add_option("--threads", o->bake.threads, "Worker threads (0: all cores)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    cmd->add_flag("-q,--quiet", global.quiet, "No progress bar or summary; the report and the exit status tell");
    addGlOption(*cmd, global);
    return [o, &global]() { return runBatchCommand(*o, global); };
}

}  // namespace impostor
