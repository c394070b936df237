// The GNU parallel recipe (examples/batch/parallel.sh) over ssh: an ssh server on 127.0.0.1 made for the
// test (tests/farm/sshd.sh), the shards sent to "localhost" through it as they would be to farm hosts, and
// the atlases and reports checked against one local `impostor batch`. Skipped with one line where no server
// can start (not root, or openssh-server or GNU parallel missing).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "farm.h"

namespace {

using namespace farm;

TEST(FarmSsh, GnuParallelOverSshBakesWhatOneLocalBatchBakes) {
    if (std::system("command -v parallel > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "GNU parallel is not installed (.ci/setup installs Debian's parallel)";
    const fs::path dir = fs::temp_directory_path() / ("impostor-farm-ssh-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "lib");
    const std::string sshd = "bash " + quoted(fs::path(IMPOSTOR_SOURCE_DIR) / "tests/farm/sshd.sh");
    const Result start = shell(sshd + " start " + quoted(dir / "sshd"));
    if (start.status == 77) {
        fs::remove_all(dir);
        GTEST_SKIP() << start.output;
    }
    // Stopped and removed however the test ends.
    struct Stop {
        std::string cmd;
        fs::path dir;
        ~Stop() {
            shell(cmd);
            fs::remove_all(dir);
        }
    } stop{sshd + " stop " + quoted(dir / "sshd"), dir};
    ASSERT_EQ(start.status, 0) << start.output;
    const fs::path jobs = writeLibrary(dir, 48, true);
    localBatch(jobs, dir / "local", dir / "local.jsonl");
    // Three shards, two at a time on the one host; each through its own ssh session.
    const Result run = shell("HOSTS=2/localhost PARALLEL_SSH='ssh -F " + (dir / "sshd/ssh_config").string() + "' IMPOSTOR=" +
                             std::string(IMPOSTOR_EXE) + " bash " +
                             quoted(fs::path(IMPOSTOR_SOURCE_DIR) / "examples/batch/parallel.sh") + " " + quoted(jobs) +
                             " " + quoted(dir / "farm") + " 3");
    EXPECT_EQ(run.status, 1) << run.output;  // GNU parallel's count of shards that failed: the broken asset's
    const std::string log = slurp(dir / "sshd/sshd.log");
    int logins = 0;
    for (size_t at = log.find("Accepted publickey"); at != std::string::npos; at = log.find("Accepted publickey", at + 1))
        ++logins;
    EXPECT_GE(logins, 3) << log;  // at least one session per shard: the shards ran through ssh
    std::map<std::string, int> local_count, farm_count;
    const auto local = readReports({dir / "local.jsonl"}, local_count);
    const auto farm = readReports({dir / "farm/report.jsonl"}, farm_count);
    EXPECT_EQ(farm, local);
    for (const auto& [name, n] : farm_count) EXPECT_EQ(n, 1) << name;
    const RootListing l = listRoot(dir / "local"), f = listRoot(dir / "farm");
    EXPECT_EQ(f.atlases, l.atlases);
    EXPECT_EQ(f.other, (std::set<std::string>{"report.jsonl", "report-0.jsonl", "report-1.jsonl", "report-2.jsonl"}));
    for (const std::string& a : l.atlases) EXPECT_TRUE(files(dir / "local" / a) == files(dir / "farm" / a)) << a;
}

}  // namespace
