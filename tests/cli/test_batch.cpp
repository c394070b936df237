// impostor batch: jobs, per-asset records and exit codes, skipping what is up to date, identical bytes
// across runs and thread counts, stable shards, and the GNU parallel recipe in examples/batch.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analytic.h"
#include "cli_run.h"
#include "libbake/batch.h"
#include "libbake/error.h"

namespace fs = std::filesystem;

namespace {

class Batch : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() / ("impostor-batch-" + std::to_string(getpid()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir / "in");
    }
    void TearDown() override { fs::remove_all(dir); }

    // A small lumpy sphere as OBJ, different for each k.
    std::string mesh(const std::string& name, int k) {
        libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0 + 0.1 * k, 2);
        for (auto& p : m.positions) p.x *= 1.0 + 0.2 * k;
        const fs::path p = dir / "in" / name;
        std::ofstream f(p);
        for (const auto& v : m.positions) f << "v " << v.x << " " << v.y << " " << v.z << "\n";
        for (const auto& t : m.triangles) f << "f " << t.x + 1 << " " << t.y + 1 << " " << t.z + 1 << "\n";
        return p.string();
    }
    std::string write(const std::string& name, const std::string& text) {
        std::ofstream(dir / name) << text;
        return (dir / name).string();
    }
    // Every file below `root`, relative path -> bytes.
    static std::map<std::string, std::string> files(const fs::path& root) {
        std::map<std::string, std::string> out;
        for (const auto& e : fs::recursive_directory_iterator(root))
            if (e.is_regular_file()) {
                std::ifstream f(e.path(), std::ios::binary);
                std::stringstream s;
                s << f.rdbuf();
                out[fs::relative(e.path(), root).string()] = s.str();
            }
        return out;
    }

    fs::path dir;
};

}  // namespace

TEST_F(Batch, JsonLinesRecordEveryAssetAndOneFailureStopsNoOther) {
    mesh("a.obj", 0);
    mesh("b.obj", 1);
    mesh("c.obj", 2);
    const std::string jobs = write("in/jobs.jsonl",
                                   "# a comment, then a blank line\n\n"
                                   "{\"input\": \"a.obj\", \"resolution\": 32}\n"
                                   "{\"input\": \"b.obj\", \"output\": \"bee\", \"resolution\": 32, \"layers\": 4}\n"
                                   "{\"input\": \"missing.obj\"}\n"
                                   "not json\n"
                                   "{\"input\": \"c.obj\", \"output\": \"a\"}\n"
                                   "{\"input\": \"c.obj\", \"resolution\": \"big\"}\n"
                                   "{\"input\": \"c.obj\", \"output\": \"odd\", \"frobnicate\": 1}\n"
                                   "{\"input\": \"c.obj\", \"output\": \"../escape\"}\n");
    const fs::path out = dir / "out", rep = dir / "report.jsonl";
    Result r = cli("batch '" + jobs + "' -o '" + out.string() + "' --report '" + rep.string() + "' --quiet");
    EXPECT_EQ(r.status, 13) << r.output;  // some assets failed
    // One record per job line, in order.
    std::vector<nlohmann::json> lines;
    {
        std::ifstream f(rep);
        for (std::string line; std::getline(f, line);) lines.push_back(nlohmann::json::parse(line));
    }
    ASSERT_EQ(lines.size(), 8u);
    const std::vector<std::pair<std::string, int>> expected = {
        {"ok", 0}, {"ok", 0}, {"failed", 3}, {"failed", 2}, {"failed", 2}, {"failed", 2}, {"failed", 2}, {"failed", 2}};
    for (size_t k = 0; k < lines.size(); ++k) {
        EXPECT_EQ(lines[k]["status"], expected[k].first) << lines[k];
        EXPECT_EQ(lines[k]["exit_code"], expected[k].second) << lines[k];
    }
    auto says = [&](size_t k, const std::string& words) {
        EXPECT_NE(lines[k]["message"].get<std::string>().find(words), std::string::npos) << lines[k];
    };
    says(2, "missing.obj");
    says(3, "jobs.jsonl:6: not a JSON object");
    says(4, "already written by");
    says(4, "jobs.jsonl:3");
    says(5, "resolution");
    says(6, "frobnicate");
    says(7, "inside the output root");
    EXPECT_EQ(nlohmann::json::parse(std::ifstream(out / "bee" / "manifest.json"))["layers"]["count"], 4);
    EXPECT_GT(lines[1]["bytes"].get<uint64_t>(), 0u);
    EXPECT_TRUE(fs::exists(out / "a" / "manifest.json"));
    EXPECT_FALSE(fs::exists(out / "missing"));
    EXPECT_FALSE(fs::exists(dir / "escape"));
    for (const auto& e : fs::directory_iterator(out)) EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos);

    // Again: the two atlases are up to date and skipped; --force bakes them again; a changed default too.
    auto statuses = [&](const std::string& extra) {
        cli("batch '" + jobs + "' -o '" + out.string() + "' --report '" + rep.string() + "' --quiet " + extra);
        std::ifstream f(rep);
        std::vector<std::string> st;
        for (std::string line; std::getline(f, line);) st.push_back(nlohmann::json::parse(line)["status"]);
        return st;
    };
    auto first_two = [](const std::vector<std::string>& st) { return std::vector<std::string>(st.begin(), st.begin() + 2); };
    EXPECT_EQ(first_two(statuses("")), (std::vector<std::string>{"skipped", "skipped"}));
    EXPECT_EQ(first_two(statuses("--force")), (std::vector<std::string>{"ok", "ok"}));
    EXPECT_EQ(first_two(statuses("--max-layers 4")), (std::vector<std::string>{"ok", "ok"}))
        << "a changed default is a changed request";
    EXPECT_EQ(first_two(statuses("--max-layers 4")), (std::vector<std::string>{"skipped", "skipped"}));
}

TEST_F(Batch, FoldersBakeIdenticalBytesOnEveryRunAndThreadCount) {
    for (int k = 0; k < 3; ++k) mesh("rock_" + std::to_string(k) + ".obj", k);
    write("in/notes.txt", "not a mesh");
    libbake::BatchOptions o;
    o.defaults.settings.resolution = 48;
    o.defaults.settings.reproducible = true;
    const std::vector<libbake::BatchEntry> entries = libbake::readBatch((dir / "in").string());
    ASSERT_EQ(entries.size(), 3u);  // the .txt is no mesh
    std::vector<std::map<std::string, std::string>> runs;
    for (int threads : {1, 2, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        o.out_root = (dir / ("out" + std::to_string(runs.size()))).string();
        for (const auto& r : libbake::runBatch(entries, o, {})) EXPECT_EQ(r.status, "ok") << r.message;
        runs.push_back(files(o.out_root));
    }
    ASSERT_EQ(runs[0].size(), runs[1].size());
    // Per atlas: the manifest, a depth and a normal file for each of the 3 axes a rock needs (2 layers), and
    // the shader's five textures (smooth mask, normal mips, pyramid, union grid, bounds).
    EXPECT_EQ(runs[0].size(), 3u * 12u);
    for (const auto& [name, bytes] : runs[0]) {
        EXPECT_EQ(bytes, runs[1][name]) << name << " differs between 1 and 2 threads";
        EXPECT_EQ(bytes, runs[2][name]) << name << " differs between two runs";
    }
}

TEST_F(Batch, ShardsPartitionStablyAndTheirUnionIsTheWholeBatch) {
    std::vector<libbake::BatchEntry> entries;
    for (int k = 0; k < 40; ++k) {
        libbake::BatchEntry e;
        e.output = "asset_" + std::to_string(k);
        entries.push_back(e);
    }
    std::map<std::string, int> shard_of;
    for (const auto& e : entries) {
        int in = 0;
        for (int i = 0; i < 3; ++i)
            if (libbake::inShard(e, i, 3)) {
                ++in;
                shard_of[e.output] = i;
            }
        EXPECT_EQ(in, 1) << e.output;
    }
    std::set<int> used;
    for (const auto& [name, i] : shard_of) used.insert(i);
    EXPECT_EQ(used.size(), 3u);  // all three shards get work
    // Sharding looks at the asset alone: the others' order and number do not move it.
    libbake::BatchEntry late;
    late.output = "asset_7";
    EXPECT_TRUE(libbake::inShard(late, shard_of["asset_7"], 3));
    // The union of two shards baked separately is the unsharded batch.
    for (int k = 0; k < 4; ++k) mesh("r" + std::to_string(k) + ".obj", k);
    const auto real = libbake::readBatch((dir / "in").string());
    libbake::BatchOptions o;
    o.defaults.settings.resolution = 32;
    o.defaults.settings.reproducible = true;
    o.out_root = (dir / "whole").string();
    EXPECT_EQ(libbake::runBatch(real, o, {}).size(), 4u);
    o.out_root = (dir / "sharded").string();
    o.shard_count = 2;
    size_t baked = 0;
    for (o.shard_index = 0; o.shard_index < 2; ++o.shard_index) baked += libbake::runBatch(real, o, {}).size();
    EXPECT_EQ(baked, 4u);
    EXPECT_EQ(files(dir / "whole"), files(dir / "sharded"));
}

TEST_F(Batch, GnuParallelShardsEqualTheUnshardedBatch) {
    if (std::system("command -v parallel > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "GNU parallel is not installed (.ci/setup installs Debian's parallel)";
    for (int k = 0; k < 5; ++k) mesh("m" + std::to_string(k) + ".obj", k);
    const fs::path in = dir / "in";
    Result whole = cli("batch '" + in.string() + "' -o '" + (dir / "whole").string() + "' --resolution 32 --quiet");
    ASSERT_EQ(whole.status, 0) << whole.output;
    const std::string cmd = "IMPOSTOR='" + std::string(IMPOSTOR_EXE) + "' bash '" + std::string(IMPOSTOR_SOURCE_DIR) +
                            "/examples/batch/parallel.sh' '" + in.string() + "' '" + (dir / "parallel").string() +
                            "' 2 --resolution 32 > '" + (dir / "log").string() + "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << std::ifstream(dir / "log").rdbuf();
    auto sharded = files(dir / "parallel");
    std::map<std::string, std::string> atlases;
    for (const auto& [name, bytes] : sharded)
        if (name.find("report") == std::string::npos) atlases[name] = bytes;
    EXPECT_EQ(atlases, files(dir / "whole"));
    std::ifstream rep(dir / "parallel" / "report.jsonl");
    int lines = 0;
    for (std::string line; std::getline(rep, line);) ++lines;
    EXPECT_EQ(lines, 5);
}

TEST_F(Batch, BadCommandLinesAreUsageErrors) {
    mesh("a.obj", 0);
    for (const char* shard : {"2/2", "1", "-1/3", "a/b", "0/0"}) {
        Result r = cli("batch '" + (dir / "in").string() + "' -o '" + (dir / "out").string() + "' --shard " + shard);
        EXPECT_EQ(r.status, 2) << shard << ": " << r.output;
        EXPECT_NE(r.output.find("--shard"), std::string::npos) << r.output;
    }
    Result r = cli("batch '" + (dir / "nothing").string() + "' -o '" + (dir / "out").string() + "'");
    EXPECT_EQ(r.status, 3) << r.output;
    r = cli("batch '" + (dir / "in").string() + "' -o '" + (dir / "out").string() + "' --compression tiny");
    EXPECT_EQ(r.status, 2) << r.output;
}

// --dry-run: what a batch would do, asset by asset, with nothing baked or written (not even the root).
TEST_F(Batch, AReportThatNamesAnInputIsRefused) {
    // The report replaces its file when the batch ends: `--report jobs.jsonl` replaced the job list, and a
    // report naming a mesh of the batch would replace the mesh. Both are usage errors before the root is made.
    const std::string a = mesh("a.obj", 0);
    const std::string jobs = write("jobs.jsonl", "{\"input\": \"" + a + "\"}\n");
    const auto before = files(dir);
    for (const std::string& report : {jobs, (dir / "." / "jobs.jsonl").string(), a}) {
        Result r = cli("batch '" + jobs + "' -o '" + (dir / "out").string() + "' --report '" + report + "' --quiet");
        EXPECT_EQ(r.status, 2) << report << ": " << r.output;
        EXPECT_NE(r.output.find("--report names the"), std::string::npos) << r.output;
    }
    Result r = cli("batch '" + (dir / "in").string() + "' -o '" + (dir / "out").string() + "' --report '" + a + "' --quiet");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_EQ(files(dir), before);
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(Batch, DryRunSaysWhatWouldBeBakedAndWritesNothing) {
    mesh("a.obj", 0);
    mesh("b.obj", 1);
    const std::string jobs = write("in/jobs.jsonl", "{\"input\": \"a.obj\"}\n{\"input\": \"b.obj\"}\n"
                                                   "{\"input\": \"a.obj\", \"output\": \"c\", \"resolution\": 0}\n");
    const fs::path root = dir / "root";
    auto statuses = [&](const std::string& extra) {
        Result r = cli("batch '" + jobs + "' -o '" + root.string() + "' --resolution 16 --dry-run --report - " + extra);
        EXPECT_EQ(r.status, 13) << r.output;  // the bad line fails in a dry run too
        std::map<std::string, std::string> out;
        std::istringstream lines(r.output);
        for (std::string line; std::getline(lines, line);)
            if (!line.empty() && line[0] == '{') {
                const auto j = nlohmann::json::parse(line);
                out[fs::path(j["output"].get<std::string>()).filename().string()] = j["status"].get<std::string>();
            }
        return out;
    };
    using M = std::map<std::string, std::string>;
    EXPECT_EQ(statuses(""), (M{{"a", "pending"}, {"b", "pending"}, {"c", "failed"}}));
    EXPECT_FALSE(fs::exists(root));
    ASSERT_EQ(cli("batch '" + jobs + "' -o '" + root.string() + "' --resolution 16 --quiet").status, 13);
    const auto before = files(root);
    EXPECT_EQ(statuses(""), (M{{"a", "skipped"}, {"b", "skipped"}, {"c", "failed"}}));
    EXPECT_EQ(statuses("--force"), (M{{"a", "pending"}, {"b", "pending"}, {"c", "failed"}}));
    EXPECT_EQ(files(root), before);
    // A shard's dry run lists that shard's assets, each record naming its shard.
    Result r = cli("batch '" + jobs + "' -o '" + root.string() + "' --resolution 16 --dry-run --report - --shard 1/2");
    std::istringstream lines(r.output);
    int listed = 0;
    for (std::string line; std::getline(lines, line);) {
        if (line.empty() || line[0] != '{') continue;
        EXPECT_EQ(nlohmann::json::parse(line)["shard"], 1) << line;
        ++listed;
    }
    int in_shard = 0;
    for (const char* name : {"a", "b", "c"}) {
        libbake::BatchEntry e;
        e.output = name;
        in_shard += libbake::inShard(e, 1, 2);
    }
    EXPECT_EQ(listed, in_shard);
}

// Hostile files, class 1 (data loss): an input named "...obj" has the stem "..", "..obj" the stem ".". As a
// default output name they replaced the folder above the root (and the root with it) or the root itself.
// Now such an input's atlas is named from its whole file name (".._obj", "._obj"), inside the root.
TEST_F(Batch, StemsOfDotAndDotDotStayInsideTheRoot) {
    mesh("...obj", 0);
    mesh("..obj", 1);
    const fs::path parent = dir / "parent", root = parent / "root";
    fs::create_directories(root);
    std::ofstream(parent / "keep.txt") << "an earlier file beside the root\n";
    std::ofstream(root / "keep.txt") << "an earlier file in the root\n";
    const std::string jobs = write("in/jobs.jsonl", "{\"input\": \"...obj\"}\n{\"input\": \"..obj\"}\n");
    for (const std::string& source : {jobs, (dir / "in").string()}) {
        Result r = cli("batch '" + source + "' -o '" + root.string() + "' --resolution 16 --quiet");
        EXPECT_EQ(r.status, 0) << source << ": " << r.output;
        EXPECT_TRUE(fs::exists(parent / "keep.txt")) << source;
        EXPECT_TRUE(fs::exists(root / "keep.txt")) << source;
        EXPECT_TRUE(fs::exists(root / ".._obj" / "manifest.json")) << source;
        EXPECT_TRUE(fs::exists(root / "._obj" / "manifest.json")) << source;
        EXPECT_FALSE(fs::exists(root / "manifest.json")) << source;
        EXPECT_FALSE(fs::exists(parent / "manifest.json")) << source;
        fs::remove_all(root / ".._obj");
        fs::remove_all(root / "._obj");
    }
}

// Hostile files, class 6: "a" and "a/", "a/b" and "a//b" are one folder; "a" and "a/b" nest (the outer
// atlas replaces its folder whole). The later line fails naming the first; "." names the root itself.
TEST_F(Batch, OutputsThatNameOneFolderOrNestAreRefusedBeforeAnythingIsWritten) {
    mesh("a.obj", 0);
    const std::string jobs = write("in/jobs.jsonl",
                                   "{\"input\": \"a.obj\", \"output\": \"a\"}\n"
                                   "{\"input\": \"a.obj\", \"output\": \"a/\"}\n"
                                   "{\"input\": \"a.obj\", \"output\": \"b/c\"}\n"
                                   "{\"input\": \"a.obj\", \"output\": \"b//c\"}\n"
                                   "{\"input\": \"a.obj\", \"output\": \"a/inner\"}\n"
                                   "{\"input\": \"a.obj\", \"output\": \"b\"}\n"
                                   "{\"input\": \"a.obj\", \"output\": \".\"}\n"
                                   "{\"input\": \"a.obj\", \"output\": \"d/..\"}\n");
    const std::vector<libbake::BatchEntry> entries = libbake::readBatch(jobs);
    ASSERT_EQ(entries.size(), 8u);
    EXPECT_EQ(entries[0].error, "");
    EXPECT_NE(entries[1].error.find("already written by"), std::string::npos) << entries[1].error;
    EXPECT_EQ(entries[2].error, "");
    EXPECT_EQ(entries[2].output, "b/c");
    EXPECT_NE(entries[3].error.find("already written by"), std::string::npos) << entries[3].error;
    EXPECT_NE(entries[4].error.find("lies inside the atlas folder \"a\""), std::string::npos) << entries[4].error;
    EXPECT_NE(entries[5].error.find("holds the atlas folder"), std::string::npos) << entries[5].error;
    EXPECT_NE(entries[6].error.find("must name a folder inside the output root"), std::string::npos);
    EXPECT_NE(entries[7].error.find("must name a folder inside the output root"), std::string::npos);
    const fs::path root = dir / "root";
    Result r = cli("batch '" + jobs + "' -o '" + root.string() + "' --resolution 16 --quiet");
    EXPECT_EQ(r.status, 13) << r.output;
    EXPECT_TRUE(fs::exists(root / "a" / "manifest.json"));
    EXPECT_TRUE(fs::exists(root / "b" / "c" / "manifest.json"));
    EXPECT_FALSE(fs::exists(root / "a" / "inner"));
}

// Hostile files, class 1 through a link: a folder below the root that is a symlink to elsewhere would put
// the atlas outside the root; the asset fails (OutputFailed) and nothing is written there.
TEST_F(Batch, AnOutputThroughALinkOutOfTheRootFails) {
    mesh("a.obj", 0);
    const fs::path root = dir / "root", elsewhere = dir / "elsewhere";
    fs::create_directories(root);
    fs::create_directories(elsewhere);
    fs::create_directory_symlink(elsewhere, root / "link");
    const std::string jobs = write("in/jobs.jsonl", "{\"input\": \"a.obj\", \"output\": \"link/a\"}\n");
    const fs::path rep = dir / "report.jsonl";
    Result r = cli("batch '" + jobs + "' -o '" + root.string() + "' --resolution 16 --quiet --report '" + rep.string() + "'");
    EXPECT_EQ(r.status, 13) << r.output;
    EXPECT_TRUE(fs::is_empty(elsewhere));
    std::ifstream f(rep);
    std::string line;
    ASSERT_TRUE(std::getline(f, line));
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_EQ(j["exit_code"], 8) << line;
    EXPECT_NE(j["message"].get<std::string>().find("outside the output root"), std::string::npos) << line;
}

// Hostile files, classes 6 and 12: integer keys beyond an int are refused, never wrapped (4294967328 baked
// at 32); a batch whose jobs cannot be read leaves no output root behind.
TEST_F(Batch, WholeNumbersBeyondAnIntAreRefusedAndAFailedStartLeavesNoRoot) {
    mesh("a.obj", 0);
    for (const char* bad : {"\"resolution\": 4294967328", "\"layers\": 4294967300", "\"gutter\": -4294967294",
                                   "\"resolution\": 18446744073709551615"}) {
        libbake::BatchEntry e;
        e.input = (dir / "in" / "a.obj").string();
        e.output = "a";
        e.options = nlohmann::json::parse("{" + std::string(bad) + "}");
        try {
            libbake::batchJob(e, libbake::BakeJob{}, (dir / "root").string());
            ADD_FAILURE() << bad << " was accepted";
        } catch (const libbake::Error& err) {
            EXPECT_EQ(err.code(), libbake::ErrorCode::Usage) << bad;
            EXPECT_NE(std::string(err.what()).find("out of range"), std::string::npos) << err.what();
        }
    }
    const fs::path root = dir / "never";
    Result r = cli("batch '" + (dir / "missing.jsonl").string() + "' -o '" + root.string() + "' --quiet");
    EXPECT_EQ(r.status, 3) << r.output;
    EXPECT_FALSE(fs::exists(root));
}

// A library baked to a stated screen size: --screen-size for every asset, or a line's own "screen_size"; the
// search keeps what the defaults and the line fix (here the line's resolution), and the manifest records it.
TEST_F(Batch, AssetsAreBakedForAScreenSize) {
    mesh("a.obj", 0);
    mesh("b.obj", 1);
    const std::string jobs = write("in/jobs.jsonl",
                                   "{\"input\": \"a.obj\"}\n"
                                   "{\"input\": \"b.obj\", \"screen_size\": 24, \"resolution\": 32, \"target\": \"iou=0.5\"}\n");
    const std::string loose = " --target iou=0.8,depth_p95=1,normal=180";  // lumpy spheres at 24-32 px
    const fs::path root = dir / "root";
    Result r = cli("batch '" + jobs + "' -o '" + root.string() + "' --screen-size 32 --quiet" + loose);
    ASSERT_EQ(r.status, 0) << r.output;
    auto manifest = [&](const char* name) {
        std::ifstream f(root / name / "manifest.json");
        return nlohmann::json::parse(f);
    };
    const nlohmann::json a = manifest("a"), b = manifest("b");
    EXPECT_EQ(a["budget"]["screen_size"], 32);
    EXPECT_EQ(b["budget"]["screen_size"], 24);
    EXPECT_EQ(b["resolution"], 32) << "a line's resolution is kept, not searched";
    EXPECT_EQ(b["request"]["budget"]["fixed"], nlohmann::json::array({"resolution"}));
    // Up to date the second time: the request recorded is the one asked.
    r = cli("batch '" + jobs + "' -o '" + root.string() + "' --screen-size 32 --quiet --report '" + (dir / "r.jsonl").string() +
            "'" + loose);
    ASSERT_EQ(r.status, 0) << r.output;
    std::ifstream rep(dir / "r.jsonl");
    for (std::string line; std::getline(rep, line);) EXPECT_NE(line.find("\"skipped\""), std::string::npos) << line;
}
