// bake --screen-size through the command line: the chosen atlas meets its target when verified, and an
// unmet target is exit 1 with nothing written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analytic.h"
#include "cli_run.h"
#include "libbake/error.h"
#include "models.h"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path p = fs::temp_directory_path() / ("impostor-budget-" + std::to_string(getpid()) + "-" + name);
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

std::string writeObj(const fs::path& path, const libtrace::Mesh& m) {
    std::ofstream f(path);
    f.precision(17);
    for (const auto& p : m.positions) f << "v " << p.x << " " << p.y << " " << p.z << "\n";
    for (const auto& t : m.triangles) f << "f " << t.x + 1 << " " << t.y + 1 << " " << t.z + 1 << "\n";
    return path.string();
}

nlohmann::json manifestOf(const fs::path& atlas) {
    std::ifstream f(atlas / "manifest.json");
    return nlohmann::json::parse(f);
}

// Leaves nothing beside `out` but `out` itself (no trial folder, no temporary).
void expectOnly(const fs::path& dir, const std::vector<std::string>& names) {
    std::vector<std::string> seen;
    for (const auto& e : fs::directory_iterator(dir)) seen.push_back(e.path().filename().string());
    std::sort(seen.begin(), seen.end());
    std::vector<std::string> want = names;
    std::sort(want.begin(), want.end());
    EXPECT_EQ(seen, want);
}

}  // namespace


// The command line: the chosen atlas meets the target when `impostor verify` checks it on its own; the
// manifest's `budget` and `info` report the search; what the user fixed is not searched.
TEST(CliBudget, BakeMeetsItsTargetWhenVerified) {
    const fs::path dir = scratch("cli");
    const std::string mesh = writeObj(dir / "torus.obj", analytic::torus(glm::dvec3(0.0), 0.7, 0.25, 48, 24));
    const std::string out = (dir / "atlas").string();
    const Result r = cli("bake '" + mesh + "' -o '" + out + "' --screen-size 48 --target iou=0.95,depth_p95=0.02,normal=6");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("chosen"), std::string::npos) << r.output;
    expectOnly(dir, {"torus.obj", "atlas"});
    const nlohmann::json m = manifestOf(out);
    ASSERT_TRUE(m.contains("budget")) << m.dump(2);
    const nlohmann::json& b = m["budget"];
    EXPECT_EQ(b["screen_size"].get<int>(), 48);
    EXPECT_DOUBLE_EQ(b["target"]["iou"].get<double>(), 0.95);
    EXPECT_EQ(b["verified_with"]["views"].get<int>(), 28);
    EXPECT_TRUE(b["chosen"]["meets"].get<bool>());
    EXPECT_EQ(b["chosen"]["bytes"]["texture"], m["bytes"]["texture"]);
    EXPECT_EQ(b["chosen"]["resolution"].get<int>(), m["resolution"].get<int>());
    EXPECT_EQ(m["request"]["budget"]["screen_size"].get<int>(), 48);
    const Result v = cli("verify '" + mesh + "' '" + out +
                         "' --size 48x48 --min-iou 0.95 --max-depth-error 0.02 --max-normal-error 6 -q");
    EXPECT_EQ(v.status, 0) << v.output;
    const Result info = cli("info '" + out + "'");
    EXPECT_EQ(info.status, 0);
    EXPECT_NE(info.output.find("budget: the smallest atlas found"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("trial 1:"), std::string::npos) << info.output;

    // A resolution and axes given on the command line are kept in every trial.
    const std::string fixed = (dir / "fixed").string();
    const Result f = cli("bake '" + mesh + "' -o '" + fixed + "' --screen-size 48 --resolution 64 --axes 1 --target iou=0.95,depth_p95=0.05 -q");
    ASSERT_EQ(f.status, 0) << f.output;
    const nlohmann::json fb = manifestOf(fixed)["budget"];
    for (const auto& t : fb["trials"]) {
        EXPECT_EQ(t["resolution"].get<int>(), 64);
        EXPECT_EQ(t["axes"].get<std::string>().size(), 1u);
    }
    for (const auto& s : fb["searched"]) EXPECT_NE(s.get<std::string>(), "resolution");
    fs::remove_all(dir);
}

TEST(CliBudget, UnmetIsExit1AndWritesNothing) {
    const fs::path dir = scratch("unmet");
    const std::string mesh = writeObj(dir / "sphere.obj", analytic::sphere(glm::dvec3(0.0), 1.0, 4));
    const std::string out = (dir / "atlas").string();
    // 3000 bytes hold a 24^2 atlas of 2 layers at most: far from IoU 0.999 at 64 px.
    const Result r = cli("bake '" + mesh + "' -o '" + out + "' --screen-size 64 --target iou=0.999 --max-bytes 3000");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("impostor: error: " + mesh + ": no setting within the limits meets iou >= 0.999"),
              std::string::npos)
        << r.output;
    expectOnly(dir, {"sphere.obj"});
    // Bad requests are usage errors, before anything is baked.
    for (const char* bad : {"--screen-size 8", "--screen-size 64 --target speed=1", "--screen-size 64 --target iou=2",
                                   "--screen-size 64 --max-bytes 0", "--screen-size 64 --max-bytes 12Q", "--target iou=0.9",
                                   "--max-bytes 1M"}) {
        const Result u = cli("bake '" + mesh + "' -o '" + out + "' " + std::string(bad));
        EXPECT_EQ(u.status, 2) << bad << ": " << u.output;
        EXPECT_NE(u.output.find("impostor: error:"), std::string::npos) << bad << ": " << u.output;
    }
    expectOnly(dir, {"sphere.obj"});
    fs::remove_all(dir);
}
