// The typed atlas: what readAtlas gives an engine tool, the manifests it refuses (each with exit status 9
// naming the manifest, never a crash or a runaway allocation), frame times, and cancelling a bake.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "analytic.h"
#include "baked.h"
#include "libbake/atlas.h"
#include "libbake/atomic_write.h"
#include "libbake/bake_job.h"
#include "libbake/error.h"
#include "libbake/frames.h"

namespace fs = std::filesystem;
using namespace libbake;
using analytic::sphere;

namespace {

nlohmann::json readJson(const fs::path& p) {
    std::ifstream f(p);
    return nlohmann::json::parse(f);
}

void writeJson(const fs::path& p, const nlohmann::json& j) {
    std::ofstream(p) << j.dump(2);
}

// The error readAtlas (then readAtlasLayers) throws for the atlas in `dir`, or none.
std::optional<Error> loadError(const fs::path& dir) {
    try {
        readAtlasLayers(readAtlas(dir.string()));
    } catch (const Error& e) {
        return e;
    }
    return std::nullopt;
}

}  // namespace

TEST(Atlas, ReadsTypedFieldsOfABake) {
    auto b = bakeTo(sphere(glm::dvec3(1.0, 2.0, 3.0), 0.5, 3), 32, "typed");
    const Atlas a = readAtlas(b->dir.string());
    EXPECT_EQ(a.resolution, 32);
    EXPECT_EQ(a.primary().layers, 2);
    EXPECT_EQ(a.width, 32);
    EXPECT_EQ(a.frameCount(), 1);
    EXPECT_NEAR(a.center.y, 2.0, 1e-3);
    EXPECT_NEAR(a.radius, 0.5, 0.02);
    EXPECT_GE(a.half_size, a.radius);
    EXPECT_EQ(a.primary().axes, uvwAxes(a.axis()));
    EXPECT_EQ(a.primary().depth_files.size(), 1u);
    EXPECT_EQ(a.primary().depth_files[0].layers, (std::vector<int>{0, 1, -1, -1}));
    EXPECT_TRUE(a.has_normal);
    EXPECT_FLOAT_EQ(a.optics.ior, 1.5f);
    // The centre maps to the middle of the texture cube, the sphere's top to w or v = 0.5 + R / 2H.
    EXPECT_NEAR(glm::length(a.toTexture(a.center) - glm::dvec3(0.5)), 0.0, 1e-12);
    const LayerStack st = readAtlasLayers(a);
    EXPECT_EQ(st.depth.size(), size_t(32 * 32 * 2));
    // The frame's box: the sphere's vertices' box, widened by the shell and one texel (2 H / 32) each side.
    ASSERT_EQ(a.frame_bounds.size(), 1u);
    const double widen = 2.0 * a.half_size * (1.0 + 1.0) / 32;  // shell (1 texel, the default) + 1 texel
    for (int k = 0; k < 3; ++k) {
        const double c = k == 0 ? 1.0 : k == 1 ? 2.0 : 3.0;
        EXPECT_NEAR(a.frame_bounds[0].min[k], c - 0.5 - widen, 0.02) << k;  // the icosphere's vertices: near its poles
        EXPECT_NEAR(a.frame_bounds[0].max[k], c + 0.5 + widen, 0.02) << k;
    }
}

TEST(Atlas, RefusesManifestsThatContradictThemselvesOrTheirFiles) {
    auto b = bakeTo(sphere(glm::dvec3(0.0), 1.0, 3), 16, "hostile");
    const fs::path mp = b->dir / "manifest.json";
    const nlohmann::json good = readJson(mp);
    using Tamper = std::function<void(nlohmann::json&)>;
    const std::vector<std::pair<std::string, Tamper>> cases = {
        {"volume.center", [](nlohmann::json& m) { m["volume"]["center"] = nlohmann::json::array(); }},
        {"volume.radius", [](nlohmann::json& m) { m["volume"]["radius"] = -1.0; }},
        {"volume.half_size", [](nlohmann::json& m) { m["volume"]["half_size"] = 0.1; }},
        {"frames.grid", [](nlohmann::json& m) { m["frames"]["grid"] = nlohmann::json::array(); }},
        {"frames.list", [](nlohmann::json& m) { m["frames"]["list"] = nlohmann::json::array(); }},
        {"axes", [](nlohmann::json& m) { m["axes"]["u"] = "y", m["axes"]["v"] = "x"; }},  // left-handed
        {"axes.w", [](nlohmann::json& m) { m["axes"]["w"] = "q"; }},
        {"resolution", [](nlohmann::json& m) { m["resolution"] = 3; }},
        {"resolution", [](nlohmann::json& m) { m["resolution"] = 16384, m["atlas"] = {{"width", 16384}, {"height", 16384}}; }},
        {"layers.count", [](nlohmann::json& m) { m["layers"]["count"] = 65; }},
        {"depth.format", [](nlohmann::json& m) { m["depth"]["format"] = nullptr; }},
        {"encoding is float", [](nlohmann::json& m) { m["depth"]["format"] = "f32"; }},  // over u16 PNGs
        {"normal.files[].layers", [](nlohmann::json& m) { m["normal"]["format"] = "xyz8"; }},  // over oct16
        {"depth.files", [](nlohmann::json& m) { m["depth"]["files"][0]["layers"] = {1, 1, nullptr, nullptr}; }},
        {"normal.files[].layers",
         [](nlohmann::json& m) { m["normal"]["files"][0]["layers"] = nlohmann::json(std::vector<int>(100001, 0)); }},
        {"depth.files[].file", [](nlohmann::json& m) { m["depth"]["files"][0]["file"] = "../outside.png"; }},
        {"depth.files[].file", [](nlohmann::json& m) { m["depth"]["files"][0]["file"] = "/etc/passwd"; }},
        {"depth.files[].file", [](nlohmann::json& m) { m["depth"]["files"][0]["file"] = std::string("a\0b", 3); }},
        {"optics.ior", [](nlohmann::json& m) { m["optics"]["ior"] = "glass"; }},
        {"true-impostor-atlas", [](nlohmann::json& m) { m["format"] = nlohmann::json::array(); }},
        {"version", [](nlohmann::json& m) { m["version"] = 99; }},
        {"frames.list[].bounds", [](nlohmann::json& m) { m["frames"]["list"][0]["bounds"] = 1; }},
        {"frames.list[].bounds", [](nlohmann::json& m) { m["frames"]["list"][0]["bounds"]["min"] = {0, 0}; }},
        {"frames.list[].bounds", [](nlohmann::json& m) { m["frames"]["list"][0]["bounds"]["max"] = {-9, 0, 0}; }},
        {"frames.list[].bounds", [](nlohmann::json& m) { m["frames"]["list"][0]["bounds"]["max"][0] = "x"; }},
    };
    for (const auto& [words, tamper] : cases) {
        nlohmann::json m = good;
        tamper(m);
        writeJson(mp, m);
        const std::optional<Error> e = loadError(b->dir);
        ASSERT_TRUE(e.has_value()) << words;
        EXPECT_EQ(e->code(), ErrorCode::BadAtlas) << e->describe();
        EXPECT_NE(e->describe().find(words), std::string::npos) << words << ": " << e->describe();
    }
    writeJson(mp, good);
    EXPECT_FALSE(loadError(b->dir).has_value());
    // A depth file that is a device (it would never end) or missing.
    fs::rename(b->dir / "depth_0.png", b->dir / "depth_0.bak");
    fs::create_symlink("/dev/zero", b->dir / "depth_0.png");
    ASSERT_TRUE(loadError(b->dir).has_value());
    EXPECT_NE(loadError(b->dir)->describe().find("not a regular file"), std::string::npos);
    fs::remove(b->dir / "depth_0.png");
    EXPECT_EQ(loadError(b->dir)->code(), ErrorCode::BadAtlas);
    fs::rename(b->dir / "depth_0.bak", b->dir / "depth_0.png");
    // manifest.json as a folder.
    fs::rename(mp, b->dir / "m.bak");
    fs::create_directory(mp);
    EXPECT_EQ(loadError(b->dir)->code(), ErrorCode::BadAtlas);
    fs::remove(mp);
    fs::rename(b->dir / "m.bak", mp);
    EXPECT_FALSE(loadError(b->dir).has_value());
}

TEST(Atlas, FrameAtWrapsAroundThePeriod) {
    Atlas a;
    a.layout.frames = 4;
    a.times = {0.0, 0.25, 0.5, 0.75};
    EXPECT_DOUBLE_EQ(a.period(), 1.0);  // span plus one step
    EXPECT_EQ(a.frameAt(0.0), 0);
    EXPECT_EQ(a.frameAt(0.3), 1);
    EXPECT_EQ(a.frameAt(0.99), 3);
    EXPECT_EQ(a.frameAt(1.26), 1);   // wraps
    EXPECT_EQ(a.frameAt(-0.2), 3);   // before the start wraps too
    EXPECT_EQ(a.frameAt(std::nan("")), 0);
    a.clip = libbake::Clip{};
    a.clip->period = 2.0;  // recorded: wins
    EXPECT_EQ(a.frameAt(1.5), 3);
    EXPECT_EQ(a.frameAt(2.3), 1);
}

TEST(Atlas, ProgressCanCancelABake) {
    BakeSettings s;
    s.resolution = 64;
    int calls = 0;
    s.progress = [&](const std::string&, double) { return ++calls < 3; };
    try {
        bake(sphere(glm::dvec3(0.0), 1.0, 3), s);
        FAIL() << "the bake should have been cancelled";
    } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::Cancelled) << e.describe();
    }
    EXPECT_GE(calls, 3);
}

TEST(Atlas, SequencePatternsAreOneNumberAndExistingFilesAreNeverPatterns) {
    EXPECT_FALSE(isMeshSequence("no_such_a%s.obj"));
    EXPECT_FALSE(isMeshSequence("no_such_%d%d.obj"));
    EXPECT_FALSE(isMeshSequence("no_such_%n.obj"));
    EXPECT_TRUE(isMeshSequence("no_such_walk_%03d.obj"));
    EXPECT_TRUE(isMeshSequence("no_such_walk_%d.obj"));
    EXPECT_TRUE(isMeshSequence("frames.txt"));
    const fs::path dir = fs::temp_directory_path() / ("impostor-pattern-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const fs::path odd = dir / "tree 50%d.obj";
    std::ofstream(odd) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";
    EXPECT_FALSE(isMeshSequence(odd.string()));  // it exists: a file, not a pattern
    for (int k = 1; k <= 2; ++k)
        fs::copy_file(odd, dir / ("walk_0" + std::to_string(k) + ".obj"));
    const FrameSet set = openMeshSequence((dir / "walk_%02d.obj").string(), {});
    EXPECT_EQ(set.files.size(), 2u);
    try {
        openMeshSequence((dir / "walk_%s.obj").string(), {});
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::Usage) << e.describe();
    }
    fs::remove_all(dir);
}

TEST(Atlas, WritesCleanUpAfterKilledProcessesAndSwapInOneStep) {
    const fs::path dir = fs::temp_directory_path() / ("impostor-swap-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    // A process id that no longer runs: a child that has exited and been reaped.
    const pid_t child = fork();
    if (child == 0) _exit(0);
    waitpid(child, nullptr, 0);
    const std::string dead = std::to_string(child);
    fs::create_directories(dir / ("atlas.tmp-" + dead) / "half");  // a bake killed while writing
    fs::create_directories(dir / ("atlas.old-" + dead));           // ... or while swapping
    fs::create_directories(dir / "atlas.tmp-1");                   // pid 1 runs: not ours to touch
    std::ofstream(dir / ("pic.tmp-" + dead + ".png")) << "partial";
    libbake::writeFolderAtomically((dir / "atlas").string(), [](const fs::path& tmp) { std::ofstream(tmp / "v") << 1; });
    EXPECT_FALSE(fs::exists(dir / ("atlas.tmp-" + dead)));
    EXPECT_FALSE(fs::exists(dir / ("atlas.old-" + dead)));
    EXPECT_TRUE(fs::exists(dir / "atlas.tmp-1"));
    libbake::writeFileAtomically((dir / "pic.png").string(), [](const std::string& tmp) { std::ofstream(tmp) << "x"; });
    EXPECT_FALSE(fs::exists(dir / ("pic.tmp-" + dead + ".png")));
    // Replacing: the new folder whole, nothing of the old one, no temporaries.
    libbake::writeFolderAtomically((dir / "atlas").string(), [](const fs::path& tmp) { std::ofstream(tmp / "w") << 2; });
    EXPECT_TRUE(fs::exists(dir / "atlas" / "w"));
    EXPECT_FALSE(fs::exists(dir / "atlas" / "v"));
    size_t entries = 0;
    for (const auto& e : fs::directory_iterator(dir)) entries += e.path().filename() != "atlas.tmp-1";
    EXPECT_EQ(entries, 2u);  // atlas and pic.png
    // A failed fill leaves the earlier folder as it was.
    EXPECT_THROW(libbake::writeFolderAtomically((dir / "atlas").string(),
                                                [](const fs::path&) { throw Error(ErrorCode::OutputFailed, "", "no"); }),
                 Error);
    EXPECT_TRUE(fs::exists(dir / "atlas" / "w"));
    fs::remove_all(dir);
}

TEST(AtomicWrite, ADeviceOrPipeIsWrittenToNotReplaced) {
    // `--json /dev/null` as root renamed a regular file over /dev/null once. A FIFO stands in for it here:
    // the write must reach the reader and leave the FIFO a FIFO.
    const fs::path dir = fs::temp_directory_path() / ("impostor-fifo-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const fs::path fifo = dir / "report.json";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    // The reader opens first (without blocking), so the writer's open succeeds and nothing can hang.
    const int fd = open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
    ASSERT_GE(fd, 0);
    libbake::writeFileAtomically(fifo.string(), [](const std::string& p) { std::ofstream(p) << "{\"ok\": 1}\n"; });
    char buf[64] = {};
    const ssize_t n = read(fd, buf, sizeof buf - 1);
    close(fd);
    EXPECT_EQ(std::string(buf, n > 0 ? size_t(n) : 0), "{\"ok\": 1}\n");
    EXPECT_EQ(fs::status(fifo).type(), fs::file_type::fifo);
    size_t entries = 0;
    for (const auto& e : fs::directory_iterator(dir)) entries += e.path() != fifo;
    EXPECT_EQ(entries, 0u);  // no temporary left beside it
    fs::remove_all(dir);
}
