// bake --screen-size on shared models: the search, run by the library, finds far fewer bytes enough for a
// sphere than for the Duck; the chosen atlas verified independently.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analytic.h"
#include "libbake/error.h"
#include "libpreview/budget.h"
#include "libpreview/gl_context.h"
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

}  // namespace


// The test: for the same target at the same screen size a sphere needs far fewer bytes than the
// Duck (a smooth convex shape: one axis, two layers; the Duck's beak, eyes and tail need layers and axes).
TEST(BudgetSharedModel, SphereNeedsFarFewerBytesThanTheDuck) {
    REQUIRE_MODELS();
    const fs::path dir = scratch("duck-sphere");
    libpreview::GlContext gl(16, 16);
    libpreview::BudgetRequest rq;
    rq.screen_size = 64;
    auto run = [&](const std::string& input, const std::string& name) {
        libbake::BakeJob job;
        job.input = input;
        job.output = (dir / name).string();
        job.settings.reproducible = true;
        return libpreview::bakeForBudget(job, rq);
    };
    const std::string sphere = writeObj(dir / "sphere.obj", analytic::sphere(glm::dvec3(0.0), 1.0, 5));
    const libpreview::BudgetResult s = run(sphere, "sphere");
    const libpreview::BudgetResult d = run(modelPath("Duck.glb"), "duck");
    const uint64_t sb = s.trials[s.chosen].texture_bytes, db = d.trials[d.chosen].texture_bytes;
    std::printf("sphere: %llu texture bytes in %zu trials; Duck: %llu in %zu\n", (unsigned long long)sb, s.trials.size(),
                (unsigned long long)db, d.trials.size());
    EXPECT_EQ(s.trials[s.chosen].layers, 2);
    EXPECT_LE(sb * 4, db) << "sphere " << sb << " bytes, Duck " << db;
    for (const libpreview::BudgetResult* r : {&s, &d}) {
        const libpreview::BudgetTrial& c = r->trials[r->chosen];
        EXPECT_TRUE(c.meets);
        EXPECT_GE(c.iou_min, libpreview::defaultBudgetIou(64));  // 0.9375
        EXPECT_LE(c.depth_error_p95_max, rq.target.depth_p95);
        EXPECT_LE(c.normal_error_median_deg_max, rq.target.normal_deg);
        // The smallest that met: no trial that met has fewer bytes.
        for (const libpreview::BudgetTrial& t : r->trials)
            if (t.meets) {
                EXPECT_GE(t.texture_bytes, c.texture_bytes);
            }
        // What was written is that trial's atlas.
        EXPECT_EQ(r->outcome.manifest["bytes"]["texture"].get<uint64_t>(), c.texture_bytes);
        EXPECT_EQ(r->outcome.manifest["resolution"].get<int>(), c.resolution);
    }
    fs::remove_all(dir);
}
