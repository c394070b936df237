// The Slurm recipe (examples/batch/slurm_array.sh) run for real: a one-node cluster on this machine
// (tests/farm/cluster.sh: munged, slurmctld and slurmd under a temporary folder), the recipe submitted as
// a job array over a small library, and its atlases and reports checked against one local
// `impostor batch`; then tasks killed in the middle of writing an atlas and requeued. Skipped with one line
// where no cluster can start (not root, or the Slurm packages missing).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "farm.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using namespace farm;

class Farm : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() / ("impostor-farm-" + std::to_string(getpid()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir / "lib");
        fs::create_directories(dir / "logs");
        const Result start = shell("bash " + quoted(script("tests/farm/cluster.sh")) + " start " + quoted(dir / "cluster"));
        if (start.status == 77) GTEST_SKIP() << start.output;
        ASSERT_EQ(start.status, 0) << start.output;
        started = true;
    }
    void TearDown() override {
        if (started) shell("bash " + quoted(script("tests/farm/cluster.sh")) + " stop " + quoted(dir / "cluster"));
        fs::remove_all(dir);
    }

    static fs::path script(const std::string& rel) { return fs::path(IMPOSTOR_SOURCE_DIR) / rel; }
    std::string slurm(const std::string& cmd) const { return "SLURM_CONF=" + quoted(dir / "cluster/slurm.conf") + " " + cmd; }

    // The recipe submitted as an array of `n` tasks over `jobs`, atlases into `out`: the job's id.
    std::string submit(const fs::path& jobs, const fs::path& out, int n) {
        const Result r = shell(slurm("IMPOSTOR=" + std::string(IMPOSTOR_EXE) + " sbatch --parsable --cpus-per-task=1 --mem=1500 --array=0-" +
                                     std::to_string(n - 1) + " --output " + quoted(dir / "logs/%A_%a.out") + " " +
                                     quoted(script("examples/batch/slurm_array.sh")) + " " + quoted(jobs) + " " +
                                     quoted(out) + " " + std::to_string(n)));
        EXPECT_EQ(r.status, 0) << r.output;
        return r.output.substr(0, r.output.find_first_of(";\n"));
    }

    // Waits until no task of `job` is pending or running (at most `seconds`); true if so. False at once when
    // a task waits for what the cluster can never give it (a request beyond the node: PartitionConfig).
    bool waitFor(const std::string& job, double seconds) {
        const auto t0 = std::chrono::steady_clock::now();
        while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
            const Result q = shell(slurm("squeue -h -j " + job + " -o '%T %r'"));
            if (q.status == 0 && q.output.find_first_not_of(" \n") == std::string::npos) return true;
            for (const char* never : {"PartitionConfig", "ReqNodeNotAvail", "BadConstraints", "JobHeldUser"})
                if (q.output.find(never) != std::string::npos) {
                    ADD_FAILURE() << "job " << job << " cannot run: " << q.output;
                    return false;
                }
            std::this_thread::sleep_for(std::chrono::milliseconds(300));
        }
        return false;
    }

    // Each array task's final state and exit code ("COMPLETED 0:0"), by task index.
    std::map<int, std::string> taskStates(const std::string& job) {
        std::map<int, std::string> out;
        std::istringstream lines(shell(slurm("scontrol -o show job " + job)).output);
        auto field = [](const std::string& line, const std::string& key) {
            const size_t at = line.find(" " + key + "=");
            if (at == std::string::npos) return std::string();
            const size_t from = at + key.size() + 2;
            return line.substr(from, line.find(' ', from) - from);
        };
        for (std::string line; std::getline(lines, line);)
            if (!field(line, "ArrayTaskId").empty())
                out[std::stoi(field(line, "ArrayTaskId"))] = field(line, "JobState") + " " + field(line, "ExitCode");
        return out;
    }

    std::string logs() const {
        std::string s;
        for (const auto& e : fs::directory_iterator(dir / "logs")) s += "== " + e.path().string() + "\n" + slurp(e.path());
        return s;
    }

    fs::path dir;
    bool started = false;
};

TEST_F(Farm, TheJobArrayBakesWhatOneLocalBatchBakes) {
    const fs::path jobs = writeLibrary(dir, 64, true);
    localBatch(jobs, dir / "local", dir / "local.jsonl");
    const std::string job = submit(jobs, dir / "farm", 3);
    ASSERT_FALSE(job.empty());
    ASSERT_TRUE(waitFor(job, 300)) << "the array did not finish in 300 s\n" << logs();
    // Each task ends as impostor batch does: 0, or 13 for the task whose shard holds the broken asset.
    const auto states = taskStates(job);
    ASSERT_EQ(states.size(), 3u) << shell(slurm("scontrol -o show job " + job)).output;
    std::map<std::string, int> local_count, farm_count;
    const auto local = readReports({dir / "local.jsonl"}, local_count);
    std::vector<fs::path> reports;
    for (int i = 0; i < 3; ++i) reports.push_back(dir / "farm" / ("report-" + std::to_string(i) + ".jsonl"));
    const auto farm = readReports(reports, farm_count);
    int failed_tasks = 0;
    for (const auto& [task, state] : states) {
        std::map<std::string, int> mine;
        const auto rep = readReports({reports[size_t(task)]}, mine);
        bool any_failed = false;
        for (const auto& [name, st] : rep) any_failed |= st.first == "failed";
        failed_tasks += any_failed;
        EXPECT_EQ(state, any_failed ? "FAILED 13:0" : "COMPLETED 0:0") << "task " << task << "\n" << logs();
    }
    EXPECT_EQ(failed_tasks, 1);
    // Every asset baked once, by one task, with the status the local batch gave it.
    EXPECT_EQ(farm, local);
    for (const auto& [name, n] : farm_count) EXPECT_EQ(n, 1) << name;
    EXPECT_EQ(farm.at("broken"), std::make_pair(std::string("failed"), 4));
    // The atlases, byte for byte (manifests are reproducible: no dates, no paths of the root).
    const RootListing l = listRoot(dir / "local"), f = listRoot(dir / "farm");
    EXPECT_EQ(f.atlases, l.atlases);
    EXPECT_EQ(f.other, (std::set<std::string>{"report-0.jsonl", "report-1.jsonl", "report-2.jsonl"}));
    for (const std::string& a : l.atlases) EXPECT_TRUE(files(dir / "local" / a) == files(dir / "farm" / a)) << a;
    // examples/batch/slurm_submit.sh: its dry run counts what is to do and submits nothing; submitted again
    // (for the broken asset, which fails again) it finds every other atlas up to date and joins the tasks' reports.
    const std::string submit_sh = quoted(script("examples/batch/slurm_submit.sh")) + " " + quoted(jobs) + " " +
                                  quoted(dir / "farm") + " 3";
    const std::string env = "IMPOSTOR=" + std::string(IMPOSTOR_EXE) + " ";
    Result dry = shell(slurm(env + "bash " + submit_sh + " --dry-run -c 1 --mem=1500"));
    EXPECT_EQ(dry.status, 0) << dry.output;
    // The broken mesh has no atlas: to bake (a dry run reads the jobs, not the meshes).
    EXPECT_NE(dry.output.find(std::to_string(local.size()) + " assets: 1 to bake, " + std::to_string(local.size() - 1) +
                              " up to date, 0 failing"), std::string::npos) << dry.output;
    EXPECT_NE(dry.output.find("sbatch --parsable --wait --array=0-2 -c 1 --mem=1500"), std::string::npos) << dry.output;
    EXPECT_EQ(shell(slurm("squeue -h")).output, "");
    Result again = shell("cd " + quoted(dir / "logs") + " && " + slurm(env + "bash " + submit_sh + " -c 1 --mem=1500"));
    EXPECT_EQ(again.status, 13) << again.output << logs();
    EXPECT_NE(again.output.find("done: 0 baked, 1 failed"), std::string::npos) << again.output;
    std::map<std::string, int> joined_count;
    const auto joined = readReports({dir / "farm/report.jsonl"}, joined_count);
    EXPECT_EQ(joined.size(), local.size());
    for (const auto& [name, st] : joined) EXPECT_EQ(st.first, name == "broken" ? "failed" : "skipped") << name;
}

// Preemption: both tasks' processes are stopped while an atlas is being written (its temporary folder is
// there), killed with SIGKILL, and the array is requeued. What the kill leaves is complete atlases and
// temporaries only; the rerun bakes exactly the assets that were not complete, and leaves no temporary.
TEST_F(Farm, ATaskKilledWhileWritingAndRequeuedLeavesNoHalfAtlas) {
    const fs::path jobs = writeLibrary(dir, 192, false);
    localBatch(jobs, dir / "local", dir / "local.jsonl");
    const fs::path out = dir / "farm";
    const std::string job = submit(jobs, out, 2);
    ASSERT_FALSE(job.empty());
    // Our tasks' impostor processes (srun's own command line starts with "srun").
    const std::string mine = "'^" + std::string(IMPOSTOR_EXE) + " batch .*-o " + out.string() + " '";
    auto temporaries = [&] {
        std::set<std::string> t;
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(out, ec))
            if (e.path().filename().string().find(".tmp-") != std::string::npos) t.insert(e.path().filename().string());
        return t;
    };
    bool caught = false;
    const auto t0 = std::chrono::steady_clock::now();
    while (!caught && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(240)) {
        if (!temporaries().empty()) {
            shell("pkill -STOP -f " + mine);
            if (!temporaries().empty()) {
                shell("pkill -KILL -f " + mine);
                caught = true;
            } else {
                shell("pkill -CONT -f " + mine);  // the atlas was renamed into place in between
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(caught) << "no atlas was being written in 240 s\n" << logs();
    ASSERT_TRUE(waitFor(job, 60)) << logs();
    for (const auto& [task, state] : taskStates(job)) EXPECT_NE(state, "COMPLETED 0:0") << "task " << task;
    // What the kill left: whole atlases, each the local batch's byte for byte, and temporaries.
    const RootListing killed = listRoot(out);
    EXPECT_LT(killed.atlases.size(), listRoot(dir / "local").atlases.size());
    EXPECT_FALSE(temporaries().empty());
    for (const std::string& a : killed.atlases) {
        EXPECT_EQ(impostorProcess("info " + quoted(out / a)).status, 0) << a;
        EXPECT_TRUE(files(dir / "local" / a) == files(out / a)) << a;
    }
    for (const std::string& o : killed.other) EXPECT_NE(o.find(".tmp-"), std::string::npos) << o;

    // Requeued: every task counts a restart (a task that has just ended may refuse the first request while
    // slurmctld completes it: asked again). A requeued job is held back about two minutes (its begin time):
    // the test lets it start now. That hold is what keeps a relaunch clear of the killed run's revoked
    // credential: slurmd refuses a credential created in or before the second it revoked the job's (Slurm's
    // cred_revoked: ctime <= revoked, in whole seconds), and the task then ends FAILED 1:0 without running.
    // Two seconds after the kill's end put the relaunch past that second (this test failed about half its
    // runs without them).
    std::this_thread::sleep_for(std::chrono::seconds(2));
    std::string requeued;
    for (int attempt = 0; attempt < 50 && requeued.empty(); ++attempt) {
        const Result r = shell(slurm("scontrol requeue " + job));
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        const std::string show = shell(slurm("scontrol -o show job " + job)).output;
        if (r.status == 0 && show.find("Restarts=0") == std::string::npos) requeued = show;
    }
    ASSERT_FALSE(requeued.empty()) << shell(slurm("scontrol -o show job " + job)).output;
    shell(slurm("scontrol update jobid=" + job + " StartTime=now"));
    ASSERT_TRUE(waitFor(job, 300)) << logs();
    for (const auto& [task, state] : taskStates(job))
        EXPECT_EQ(state, "COMPLETED 0:0") << "task " << task << "\n" << logs() << "== slurmd.log\n"
                                          << shell("tail -n 30 " + quoted(dir / "cluster/log/slurmd.log")).output;
    std::map<std::string, int> count;
    const auto rerun = readReports({out / "report-0.jsonl", out / "report-1.jsonl"}, count);
    std::map<std::string, int> unused;
    const auto local = readReports({dir / "local.jsonl"}, unused);
    EXPECT_EQ(rerun.size(), local.size());
    for (const auto& [name, st] : rerun)
        EXPECT_EQ(st.first, killed.atlases.count(name) ? "skipped" : "ok") << name;
    const RootListing done = listRoot(out);
    EXPECT_EQ(done.atlases, listRoot(dir / "local").atlases);
    EXPECT_EQ(done.other, (std::set<std::string>{"report-0.jsonl", "report-1.jsonl"}));
    for (const std::string& a : done.atlases) EXPECT_TRUE(files(dir / "local" / a) == files(out / a)) << a;
}

}  // namespace
