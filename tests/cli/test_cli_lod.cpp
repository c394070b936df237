// impostor lod: a chain of the mesh, decimated meshes and an impostor, chosen by measurement, on generated
// meshes whose answers are known: every file it names exists and reads back, a decimated level holds at
// most half the triangles, bad requests leave nothing behind, and a broken mesh is decimated around what
// the decimater cannot touch.
#include <filesystem>
#include <fstream>
#include <iterator>

#include "analytic.h"
#include "cli_fixture.h"

namespace {

std::string objText(const libtrace::Mesh& m) {
    std::string s;
    for (const auto& p : m.positions)
        s += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
    for (const auto& t : m.triangles)
        s += "f " + std::to_string(t.x + 1) + " " + std::to_string(t.y + 1) + " " + std::to_string(t.z + 1) + "\n";
    return s;
}

// One line per candidate and size: what was measured (for failure messages).
std::string table(const nlohmann::json& lod) {
    std::string t;
    for (const auto& c : lod["candidates"])
        for (const auto& [size, f] : c["figures"].items())
            t += c["file"].get<std::string>() + " at " + size + ": IoU " + std::to_string(f["iou_min"].get<double>()) +
                 ", p95 " + std::to_string(f["depth_error_p95_max"].get<double>()) + ", normal " +
                 std::to_string(f["normal_error_median_deg_max"].get<double>()) +
                 (f["meets_target"].get<bool>() ? " meets\n" : " fails\n");
    return t;
}

}  // namespace

TEST_F(Cli, LodWritesAChainWhoseFilesReadBack) {
    // A lumpy sphere (5120 triangles), depth p95 at most 0.03 R. At 512 px the IoU target is 0.992, which a
    // 128^2 impostor does not reach (0.982, measured) and a decimated level does; at 64 px it is 0.9375, and
    // the impostor's quad is the cheapest that meets it.
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 4);
    for (auto& p : m.positions) p *= 1.0 + 0.08 * std::sin(5.0 * p.x) * std::cos(4.0 * p.y);
    const std::string input = write("lumpy&co.obj", objText(m));  // a name SVG must escape
    const std::filesystem::path out = dir / "lod";
    Result r = cli("lod '" + input + "' -o '" + out.string() + "' --screen-sizes 512,64 --views 6 "
                   "--impostor-resolution 128 --target depth_p95=0.03 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json lod = nlohmann::json::parse(std::ifstream(out / "lod.json"));
    EXPECT_EQ(lod["source"]["triangles"], 5120);
    EXPECT_EQ(lod["cost"], "triangles");
    EXPECT_EQ(lod["target"]["depth_p95"], 0.03);
    ASSERT_GE(lod["levels"].size(), 3u) << table(lod);
    EXPECT_EQ(lod["levels"][0]["kind"], "mesh");
    int previous = 1 << 30;
    bool half = false;
    for (const auto& l : lod["levels"]) {
        EXPECT_LT(l["screen_size"].get<int>(), previous);  // thresholds fall level by level
        previous = l["screen_size"];
        const std::string kind = l["kind"], file = l["file"];
        if (kind == "mesh") continue;
        ASSERT_TRUE(std::filesystem::exists(out / file)) << file;
        if (kind == "decimated") {
            half = half || l["triangles"].get<uint64_t>() * 2 <= 5120;
            // What an engine or the baker reads: the level bakes.
            EXPECT_EQ(cli("bake '" + (out / file).string() + "' -o '" + (dir / "relevel").string() +
                          "' --resolution 32 --quiet").status, 0);
        } else {
            EXPECT_EQ(cli("info '" + (out / file).string() + "'").status, 0);
        }
        EXPECT_TRUE(l["figures"].contains("512"));
    }
    EXPECT_TRUE(half);
    // Every size has a choice, and the chosen level met the target there (or is the mesh).
    for (const std::string size : {"512", "64"}) {
        const std::string file = lod["choice"][size];
        for (const auto& c : lod["candidates"])
            if (c["file"] == file && c["kind"] != "mesh") {
                EXPECT_TRUE(c["figures"][size]["meets_target"]) << size;
            }
    }
    // Every candidate timed alone and in a crowd at every size: 36 instances of 64 px fill the 512^2 picture
    // (a grid 1.2 diameters apart), one of 512 px.
    EXPECT_EQ(lod["crowd"]["instances"]["64"], 36);
    EXPECT_EQ(lod["crowd"]["instances"]["512"], 1);
    for (const auto& c : lod["candidates"])
        for (const std::string size : {"512", "64"}) {
            EXPECT_GT(c["frame_ms"][size].get<double>(), 0.0) << c["file"];
            EXPECT_GT(c["crowd_ms"][size].get<double>(), 0.0) << c["file"];
        }
    // The plot beside it: a marker per candidate and size in the cost panel, per candidate but the mesh (the
    // reference) in the error panel.
    std::ifstream svg_in(out / "lod.svg");
    const std::string svg((std::istreambuf_iterator<char>(svg_in)), {});
    EXPECT_EQ(svg.rfind("<svg", 0), 0u);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_NE(svg.find("lumpy&amp;co.obj"), std::string::npos);
    EXPECT_EQ(svg.find("lumpy&co"), std::string::npos);
    size_t markers = 0;
    for (size_t at = svg.find("r='4' stroke"); at != std::string::npos; at = svg.find("r='4' stroke", at + 1)) ++markers;
    EXPECT_EQ(markers, 2 * (2 * lod["candidates"].size() - 1));
    // By measured frame time, alone or in a crowd, instead: the level chosen is the fastest that meets the
    // target there.
    for (const std::string cost : {"frame-time", "crowd"}) {
        r = cli("lod '" + input + "' -o '" + out.string() + "' --screen-sizes 64 --views 6 --impostor-resolution 64 "
                "--cost " + cost + " --quiet");
        ASSERT_EQ(r.status, 0) << r.output;
        const nlohmann::json timed = nlohmann::json::parse(std::ifstream(out / "lod.json"));
        EXPECT_EQ(timed["cost"], cost);
        const std::string key = cost == "crowd" ? "crowd_ms" : "frame_ms";
        double best = 1e30;
        std::string fastest;
        for (const auto& c : timed["candidates"])
            if ((c["kind"] == "mesh" || c["figures"]["64"]["meets_target"].get<bool>()) && c[key]["64"].get<double>() < best)
                best = c[key]["64"].get<double>(), fastest = c["file"];
        EXPECT_EQ(timed["choice"]["64"], fastest) << cost;
    }
}

TEST_F(Cli, LodRefusesBadRequestsAndDecimatesBrokenMeshes) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 3);
    const std::string input = write("sphere.obj", objText(m));
    for (const std::string bad : {"--ratios 1.5", "--ratios 0.5,x", "--screen-sizes 8", "--target iou=2",
                                  "--cost fast", "--screen-sizes 16,,32", "--impostor-resolution 8"}) {
        const std::filesystem::path out = dir / "bad";
        Result r = cli("lod '" + input + "' -o '" + out.string() + "' " + bad + " --quiet");
        EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
        EXPECT_FALSE(std::filesystem::exists(out)) << bad;
        // The value is named, not the mesh (a bad screen size once read "sphere.obj: a screen size must be").
        EXPECT_EQ(r.output.find("sphere.obj"), std::string::npos) << bad << ": " << r.output;
    }
    EXPECT_NE(cli("lod '" + input + "' -o '" + (dir / "bad").string() + "' --screen-sizes 16,4000 --quiet")
                  .output.find("screen size 4000 is not 16 to 2048 pixels"),
              std::string::npos);
    EXPECT_EQ(cli("lod '" + (dir / "missing.obj").string() + "' -o '" + (dir / "m").string() + "' --quiet").status, 3);
    // The output is never someone's file or folder: a regular file, a folder without lod.json.
    auto text = [](const std::string& p) {
        std::ifstream in(p);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string file = write("notes.txt", "keep me");
    EXPECT_EQ(cli("lod '" + input + "' -o '" + file + "' --quiet").status, 8);
    EXPECT_EQ(text(file), "keep me");
    std::filesystem::create_directories(dir / "photos");
    const std::string photo = write("photos/a.jpg", "jpeg");
    EXPECT_EQ(cli("lod '" + input + "' -o '" + (dir / "photos").string() + "' --quiet").status, 8);
    EXPECT_EQ(text(photo), "jpeg");
    // A flipped triangle and a fin of three triangles on one edge: analysed, decimated around, baked.
    std::swap(m.triangles[5].y, m.triangles[5].z);
    const uint32_t a = m.triangles[40].x, b = m.triangles[40].y;
    m.positions.push_back(glm::dvec3(1.5, 0.0, 0.0));
    m.triangles.push_back({a, b, uint32_t(m.positions.size() - 1)});
    const std::string broken = write("broken.obj", objText(m));
    const std::filesystem::path out = dir / "broken";
    Result r = cli("lod '" + broken + "' -o '" + out.string() + "' --screen-sizes 64 --views 6 --ratios 0.5 "
                   "--impostor-resolution 64 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json lod = nlohmann::json::parse(std::ifstream(out / "lod.json"));
    bool named = false;
    for (const auto& c : lod["candidates"])
        if (c["kind"] == "decimated") {
            EXPECT_LT(c["triangles"].get<uint64_t>(), m.triangles.size());
            named = c.contains("note") && c["note"].get<std::string>().find("kept as they are") != std::string::npos;
        }
    EXPECT_TRUE(named) << lod["candidates"].dump(1);
}
