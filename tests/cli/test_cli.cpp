// The real `impostor` executable end to end: success, and every kind of bad input with its exit status,
// its message, and no output left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "models.h"

namespace fs = std::filesystem;

namespace {

class Cli : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() / ("impostor-cli-" + std::to_string(getpid()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }

    std::string write(const std::string& name, const std::string& bytes) {
        fs::path p = dir / name;
        std::ofstream(p, std::ios::binary) << bytes;
        return p.string();
    }
    // Nothing but the inputs the test wrote: no atlas, no temporary folder.
    void expectNoOutput(const std::string& out) {
        EXPECT_FALSE(fs::exists(dir / out)) << out;
        for (const auto& e : fs::directory_iterator(dir))
            EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    }
    void expectFailure(const std::string& input, const std::string& extra, int status,
                       const std::string& words) {
        Result r =
            cli("bake '" + input + "' -o '" + (dir / "atlas").string() + "' --resolution 32 " + extra);
        EXPECT_EQ(r.status, status) << r.output;
        EXPECT_NE(r.output.find(words), std::string::npos)
            << "message should say '" << words << "': " << r.output;
        EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
        EXPECT_LT(std::count(r.output.begin(), r.output.end(), '\n'), 3)
            << "one line, not a flood: " << r.output;
        expectNoOutput("atlas");
    }

    fs::path dir;
};

std::string base64(const std::string& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
        for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
    }
    if (i < in.size()) {
        uint32_t v =
            uint32_t(uint8_t(in[i])) << 16 | (i + 1 < in.size() ? uint32_t(uint8_t(in[i + 1])) << 8 : 0);
        out += t[(v >> 18) & 63];
        out += t[(v >> 12) & 63];
        out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

// A one-triangle glTF with an embedded buffer; `tamper` edits the JSON before it is written.
std::string triangleGltf(const float (&xyz)[9], const std::function<void(nlohmann::json&)>& tamper = {}) {
    std::string bytes(reinterpret_cast<const char*>(xyz), sizeof xyz);
    const uint16_t idx[3] = {0, 1, 2};
    bytes.append(reinterpret_cast<const char*>(idx), sizeof idx);
    nlohmann::json j = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
        {"buffers",
         {{{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
          {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 6}}}},
        {"accessors",
         {{{"bufferView", 0},
           {"componentType", 5126},
           {"count", 3},
           {"type", "VEC3"},
           {"min", {0, 0, 0}},
           {"max", {1, 1, 0}}},
          {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}}}};
    if (tamper) tamper(j);
    return j.dump();
}

const float kTriangle[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};

}  // namespace

TEST_F(Cli, BakesAndDescribesAnAtlas) {
    std::string in = write("tri.gltf", triangleGltf(kTriangle));
    Result r = cli("bake '" + in + "' -o '" + (dir / "atlas").string() + "' --resolution 64");
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_TRUE(fs::exists(dir / "atlas" / "manifest.json"));
    nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "atlas" / "manifest.json"));
    EXPECT_EQ(m["format"], "true-impostor-atlas");
    EXPECT_EQ(m["version"], 2);
    EXPECT_EQ(m["resolution"], 64);
    // One flat triangle faces one axis: `--axes auto` bakes that one alone.
    ASSERT_EQ(m["axis_bakes"].size(), 1u);
    EXPECT_EQ(m["axes_selection"]["chosen"], nlohmann::json::array({"z"}));
    EXPECT_EQ(m["layers"]["count"], 2);
    EXPECT_EQ(m["source"]["triangles"], 1);
    EXPECT_EQ(m["source"]["sha1"].get<std::string>().size(), 40u);
    for (const char* key :
         {"volume", "axes", "depth", "normal", "open_surfaces", "statistics", "settings", "bake_seconds"})
        EXPECT_TRUE(m.contains(key)) << key;
    EXPECT_GT(m["statistics"]["open_surface_hits"].get<int>(), 0);  // a lone triangle is an open surface
    EXPECT_TRUE(m["maps_dropped"].contains("albedo"));              // no colour: no albedo map
    for (const auto& f : m["depth"]["files"])
        EXPECT_TRUE(fs::exists(dir / "atlas" / f["file"].get<std::string>()));

    Result info = cli("info '" + (dir / "atlas").string() + "'");
    EXPECT_EQ(info.status, 0) << info.output;
    EXPECT_NE(info.output.find("2 depth layers"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("thin-shell"), std::string::npos) << info.output;

    // Baking again replaces the atlas in place.
    r = cli("bake '" + in + "' -o '" + (dir / "atlas").string() + "' --resolution 32 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(r.output.empty()) << "--quiet prints nothing: " << r.output;
    EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "atlas" / "manifest.json"))["resolution"], 32);
}

TEST_F(Cli, HelpShowsDefaultsAndRanges) {
    Result r = cli("bake --help");
    EXPECT_EQ(r.status, 0);
    // Each option with its default as CLI11 prints it ("--max-layers INT=8"), and the ranges.
    for (const char* s : {"--resolution INT=512", "1 to 16384", "--layers TEXT=auto", "--max-layers INT=8",
                          "--axis TEXT:{auto,x,y,z}=auto", "--maps TEXT=depth,normal,albedo",
                          "--depth-format TEXT:{u8,u16,f16,f32}=u16", "--threads", "--quiet"})
        EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
}

// One run of the real executable per exit status (the rest of this file runs the CLI in-process): what a
// pipeline sees, process start-up, main and the status it returns included.
TEST_F(Cli, ProcessExitStatuses) {
    const std::string tet = write("tet 50%.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    const std::string atlas = (dir / "atlas").string();
    const std::vector<std::pair<std::string, int>> runs = {
        {"bake '" + tet + "' -o '" + atlas + "' --resolution 32 --quiet", 0},  // a % in a file's name is no pattern
        {"verify '" + tet + "' '" + atlas + "' --views 2 --size 24x24 --max-depth-error 0 --quiet", 1},
        {"bake '" + tet + "' -o '" + atlas + "' --resolution 64.5", 2},
        {"bake '" + (dir / "missing_%s.obj").string() + "' -o '" + (dir / "x").string() + "'", 3},
        {"bake '" + write("bad.glb", std::string("glTF\x02\0\0\0", 8) + std::string(200, '\x7f')) + "' -o '" +
             (dir / "x").string() + "'",
         4},
        {"bake '" + write("mesh.fbx", "Kaydara FBX Binary") + "' -o '" + (dir / "x").string() + "'", 5},
        {"bake '" + write("points.obj", "v 0 0 0\nv 1 0 0\n") + "' -o '" + (dir / "x").string() + "'", 6},
        {"bake '" + tet + "' -o '" + (dir / "x").string() + "' --resolution 16384 --max-layers 64", 7},
        {"bake '" + tet + "' -o '" + (dir / "bad.glb" / "x").string() + "'", 8},
        {"info '" + dir.string() + "'", 9},
    };
    for (const auto& [args, status] : runs) {
        const Result r = impostorProcess(args);
        EXPECT_EQ(r.status, status) << args << "\n" << r.output;
        if (status >= 2) {
            EXPECT_EQ(r.output.rfind("impostor: error: ", 0), 0u) << r.output;
        }
    }
    expectNoOutput("x");
}

TEST_F(Cli, MissingFile) {
    expectFailure((dir / "nope.glb").string(), "", 3, "no such file");
}

TEST_F(Cli, UnsupportedFormat) {
    expectFailure(write("mesh.fbx", "Kaydara FBX Binary"), "", 5, "unsupported file type");
}

TEST_F(Cli, CorruptGlb) {
    expectFailure(write("bad.glb", std::string("glTF\x02\0\0\0", 8) + std::string(200, '\x7f')), "", 4,
                  "not a valid glTF");
}

TEST_F(Cli, CorruptGltfJson) {
    expectFailure(write("bad.gltf", "{\"asset\": {\"version\": \"2.0\""), "", 4, "not a valid glTF");
}

TEST_F(Cli, TruncatedGlb) {
    REQUIRE_MODELS();
    std::ifstream f(modelPath("Duck.glb"), std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    expectFailure(write("half.glb", all.substr(0, all.size() / 2)), "", 4, "not a valid glTF");
}

TEST_F(Cli, AccessorPastItsBuffer) {
    std::string in =
        write("hostile.gltf",
              triangleGltf(kTriangle, [](nlohmann::json& j) { j["accessors"][0]["count"] = 3000000; }));
    expectFailure(in, "", 4, "do not fit");
}

TEST_F(Cli, BufferViewPastItsBuffer) {
    std::string in = write("hostile.gltf", triangleGltf(kTriangle, [](nlohmann::json& j) {
                               j["bufferViews"][0]["byteOffset"] = 1 << 30;
                           }));
    expectFailure(in, "", 4, "outside its buffer");
}

TEST_F(Cli, IndexOutOfRange) {
    // Point the indices at the vertex data: the float 1.0 (00 00 80 3f) reads as indices 0 and 16256.
    std::string in = write("idx.gltf", triangleGltf(kTriangle, [](nlohmann::json& j) {
                               j["bufferViews"][1] = {{"buffer", 0}, {"byteOffset", 12}, {"byteLength", 6}};
                           }));
    expectFailure(in, "", 4, "out of range");
}

TEST_F(Cli, CorruptObjAndTruncatedPlyAndOff) {
    expectFailure(write("bad.obj", "v 1 2 3\nf 1 2 7\n"), "", 4, "corrupt");
    REQUIRE_MODELS();
    for (const char* name : {"bun_zipper.ply", "bunny_closed.off"}) {
        std::ifstream f(modelPath(name), std::ios::binary);
        std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        expectFailure(write(std::string("cut_") + name, all.substr(0, all.size() * 2 / 3)), "", 4, "truncated");
    }
}

TEST_F(Cli, NoTriangles) {
    expectFailure(write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), "", 6, "no triangles");
    std::string in = write("points.gltf", triangleGltf(kTriangle, [](nlohmann::json& j) {
                               j["meshes"][0]["primitives"][0]["mode"] = 0;
                           }));
    expectFailure(in, "", 6, "no triangles");
}

TEST_F(Cli, NonFiniteCoordinates) {
    const float nan_xyz[9] = {0, 0, 0, std::nanf(""), 0, 0, 0, 1, 0};
    expectFailure(write("nan.gltf", triangleGltf(nan_xyz)), "", 6, "non-finite");
    const float inf_xyz[9] = {0, 0, 0, 1, 0, 0, 0, INFINITY, 0};
    expectFailure(write("inf.gltf", triangleGltf(inf_xyz)), "", 6, "non-finite");
}

TEST_F(Cli, ZeroSizeBounds) {
    const float same[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    expectFailure(write("point.gltf", triangleGltf(same)), "", 6, "zero-size");
    expectFailure(write("point.obj", "v 2 2 2\nv 2 2 2\nv 2 2 2\nf 1 2 3\n"), "", 6, "zero-size");
}

TEST_F(Cli, BadOptionValues) {
    std::string in = write("tri.gltf", triangleGltf(kTriangle));
    for (const char* opt : {"--resolution 0", "--resolution 20000", "--layers 3", "--layers many",
                            "--max-layers 1", "--axis w", "--depth-format u12", "--maps depth,colour"}) {
        Result r = cli("bake '" + in + "' -o '" + (dir / "atlas").string() + "' " + opt);
        EXPECT_EQ(r.status, 2) << opt << ": " << r.output;
        expectNoOutput("atlas");
    }
}

TEST_F(Cli, AbsurdMemoryRequest) {
    std::string in = write("tri.gltf", triangleGltf(kTriangle));
    Result r = cli("bake '" + in + "' -o '" + (dir / "atlas").string() +
                        "' --resolution 16384 --max-layers 64");
    EXPECT_EQ(r.status, 7) << r.output;
    EXPECT_NE(r.output.find("MiB"), std::string::npos) << r.output;
    expectNoOutput("atlas");
}

TEST_F(Cli, UnwritableOutput) {
    std::string in = write("tri.gltf", triangleGltf(kTriangle));
    write("file", "not a folder");
    Result r = cli("bake '" + in + "' -o '" + (dir / "file" / "atlas").string() + "'");
    EXPECT_EQ(r.status, 8) << r.output;
    r = cli("bake '" + in + "' -o /proc/impostor-atlas");
    EXPECT_EQ(r.status, 8) << r.output;
    // A folder with other things in it is not replaced.
    fs::create_directories(dir / "photos");
    write("photos/holiday.jpg", "jpeg");
    r = cli("bake '" + in + "' -o '" + (dir / "photos").string() + "'");
    EXPECT_EQ(r.status, 8) << r.output;
    EXPECT_TRUE(fs::exists(dir / "photos" / "holiday.jpg"));
}

TEST_F(Cli, InfoOnSomethingElse) {
    Result r = cli("info '" + dir.string() + "'");
    EXPECT_EQ(r.status, 9) << r.output;
    fs::create_directories(dir / "future");
    write("future/manifest.json", R"({"format": "true-impostor-atlas", "version": 99})");
    r = cli("info '" + (dir / "future").string() + "'");
    EXPECT_EQ(r.status, 9) << r.output;
    EXPECT_NE(r.output.find("version 99"), std::string::npos) << r.output;
}

// ---- preview and verify ----

namespace {

// Bakes the one-triangle glTF into dir/atlas and returns the mesh path.
std::string bakeTriangle(const fs::path& dir, const std::string& extra = "") {
    std::string in = (dir / "tri.gltf").string();
    std::ofstream(in) << triangleGltf(kTriangle);
    Result r =
        cli("bake '" + in + "' -o '" + (dir / "atlas").string() + "' --resolution 32 --quiet " + extra);
    EXPECT_EQ(r.status, 0) << r.output;
    return in;
}

}  // namespace

TEST_F(Cli, PreviewAndVerifyWork) {
    REQUIRE_MODELS();
    std::string mesh = modelPath("Box.glb");
    Result r = cli("bake '" + mesh + "' -o '" + (dir / "box").string() + "' --resolution 64 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + (dir / "box").string() + "' -o '" + (dir / "box.png").string() +
                 "' --size 96x64 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "box.png"));
    r = cli("preview '" + (dir / "box").string() + "' -o '" + (dir / "sheet.png").string() +
                 "' --size 64x64 --contact-sheet 4 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + (dir / "box").string() + "' -o '" + (dir / "herd.png").string() +
                 "' --size 96x96 --instances 20 --seed 3 --depth '" + (dir / "herd.exr").string() +
                 "' --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "herd.exr"));
    // Verify: passes loose thresholds, fails an impossible one with status 1, writes JSON and a diff.
    r = cli("verify '" + mesh + "' '" + (dir / "box").string() +
                 "' --views 6 --size 64x64 --min-iou 0.9 --json '" + (dir / "report.json").string() +
                 "' --diff '" + (dir / "diff.png").string() + "'");
    EXPECT_EQ(r.status, 0) << r.output;
    nlohmann::json rep = nlohmann::json::parse(std::ifstream(dir / "report.json"));
    EXPECT_EQ(rep["views"].size(), 6u);
    for (const char* k : {"iou_min", "depth_error_median_max", "depth_error_p95_max",
                          "normal_error_median_deg_max", "albedo_psnr_min"})
        EXPECT_TRUE(rep["summary"].contains(k)) << k;
    for (const char* k :
         {"iou", "depth_error_median", "depth_error_p95", "normal_error_median_deg", "albedo_psnr_db"})
        EXPECT_TRUE(rep["views"][0].contains(k)) << k;
    EXPECT_TRUE(fs::exists(dir / "diff.png"));
    r = cli("verify '" + mesh + "' '" + (dir / "box").string() +
                 "' --views 6 --size 48x48 --max-depth-error 0 --quiet");
    EXPECT_EQ(r.status, 1) << r.output;
}

TEST_F(Cli, PreviewDrawsTheMeshAsTriangles) {
    // --triangles: the same scene drawn from the mesh itself, for frame-time comparisons; one picture only.
    REQUIRE_MODELS();
    const std::string mesh = modelPath("Box.glb"), atlas = (dir / "box").string();
    Result r = cli("bake '" + mesh + "' -o '" + atlas + "' --resolution 48 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "t.png").string() + "' --triangles '" + mesh +
            "' --instances 9 --size 96x64");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("9 instances as triangles"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(dir / "t.png"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' --triangles '" + mesh + "' --contact-sheet 4");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' --triangles '" + (dir / "none.obj").string() + "'");
    EXPECT_EQ(r.status, 3) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST_F(Cli, PreviewRingAroundAPlanet) {
    // The paper's showcase from the command line, small: a ring of impostors and the planet's triangles.
    REQUIRE_MODELS();
    const std::string atlas = (dir / "box").string();
    Result r = cli("bake '" + modelPath("Box.glb") + "' -o '" + atlas + "' --resolution 32 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "ring.png").string() + "' --ring 300 --planet --size 96x64");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("300 instances in a ring"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("the planet's triangles"), std::string::npos) << r.output;
    for (const char* bad : {"--planet", "--ring 10 --instances 5", "--ring -1", "--ring 10 --contact-sheet 4"}) {
        r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' " + bad);
        EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    }
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST_F(Cli, MarchesAndTheirCost) {
    // --march picks the traversal; --steps maps its texture fetches; verify reports them per view.
    REQUIRE_MODELS();
    const std::string mesh = modelPath("Box.glb"), atlas = (dir / "box").string();
    Result r = cli("bake '" + mesh + "' -o '" + atlas + "' --resolution 48 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "h.png").string() + "' --steps '" + (dir / "steps.png").string() +
            "' --size 64x48");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("texture fetches per pixel: mean"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(dir / "steps.png"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "l.png").string() + "' --march linear --linear-steps 8 --steps '" +
            (dir / "steps_l.png").string() + "' --steps-scale 500 --quiet");
    EXPECT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "l.png").string() + "' --steps-scale -1");
    EXPECT_EQ(r.status, 2) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "l.png").string() + "' --march linear --linear-steps 8 --quiet");
    EXPECT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' --march cones");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--march"), std::string::npos) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' --steps '" + (dir / "s.png").string() +
            "' --contact-sheet 4");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    for (const char* march : {"auto", "linear"}) {
        r = cli("verify '" + mesh + "' '" + atlas + "' --views 4 --size 48x48 --march " + march + " --json '" +
                (dir / "v.json").string() + "' --quiet");
        ASSERT_EQ(r.status, 0) << r.output;
        const nlohmann::json rep = nlohmann::json::parse(std::ifstream(dir / "v.json"));
        EXPECT_EQ(rep["render"]["march"], std::string(march) == "auto" ? "hierarchical" : "linear");
        for (const auto& v : rep["views"]) {
            EXPECT_GT(v["steps_mean"].get<double>(), 1.0) << march;
            EXPECT_GE(v["steps_max"].get<double>(), v["steps_mean"].get<double>()) << march;
        }
        EXPECT_TRUE(rep["summary"].contains("steps_mean"));
        EXPECT_TRUE(rep["summary"].contains("steps_max"));
        // fetches_mean and fetches_max are the figures' names; steps_* their aliases for one version.
        EXPECT_EQ(rep["summary"]["fetches_mean"], rep["summary"]["steps_mean"]);
        EXPECT_EQ(rep["summary"]["fetches_max"], rep["summary"]["steps_max"]);
    }
}

TEST_F(Cli, PreviewOfABrokenAtlas) {
    bakeTriangle(dir);
    const std::string atlas = (dir / "atlas").string(), out = (dir / "p.png").string();
    auto expectPreviewFails = [&](int status, const std::string& words) {
        Result r = cli("preview '" + atlas + "' -o '" + out + "' --size 32x32");
        EXPECT_EQ(r.status, status) << r.output;
        EXPECT_NE(r.output.find(words), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out));
    };
    const fs::path depth = dir / "atlas" / "depth_0.png";
    fs::rename(depth, dir / "saved.png");
    expectPreviewFails(9, "depth_0.png");  // missing
    std::ofstream(depth) << "not a png at all";
    expectPreviewFails(9, "depth_0.png");  // corrupt
    fs::remove(depth);
    Result small = cli("bake '" + (dir / "tri.gltf").string() + "' -o '" + (dir / "other").string() +
                            "' --resolution 16 --quiet");
    ASSERT_EQ(small.status, 0);
    fs::copy_file(dir / "other" / "depth_0.png", depth);
    expectPreviewFails(9, "16 x 16");  // mismatched resolution
    fs::remove(depth);
    fs::rename(dir / "saved.png", depth);
    nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "atlas" / "manifest.json"));
    m["version"] = 7;
    std::ofstream(dir / "atlas" / "manifest.json") << m.dump();
    expectPreviewFails(9, "version 7");
}

TEST_F(Cli, PreviewSizeAndGlErrors) {
    bakeTriangle(dir);
    const std::string atlas = (dir / "atlas").string(), out = (dir / "p.png").string();
    for (const char* size : {"0x10", "10x0", "axb", "-5x5"}) {
        Result r = cli("preview '" + atlas + "' -o '" + out + "' --size " + size);
        EXPECT_EQ(r.status, 2) << size << ": " << r.output;
    }
    Result r = cli("preview '" + atlas + "' -o '" + out + "' --size 100000x100000");
    EXPECT_EQ(r.status, 7) << r.output;
    EXPECT_NE(r.output.find("limit"), std::string::npos) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "nowhere" / "p.png").string() + "'");
    EXPECT_EQ(r.status, 8) << r.output;
    // No OpenGL: a clear error, not a crash.
    r = impostorProcess("preview '" + atlas + "' -o '" + out + "'", "IMPOSTOR_NO_GL=1");
    EXPECT_EQ(r.status, 11) << r.output;
    EXPECT_NE(r.output.find("OpenGL"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
}

// Inputs from the hostile-file campaign (issue "Hostile files"): each an error with its status, at once.
TEST_F(Cli, HostileInputsAreErrorsNotCrashesOrRunawayMemory) {
    // A buffer uri outside the asset's folder is not read.
    std::ofstream(dir / "secret.bin") << std::string(64, 'x');
    fs::create_directories(dir / "asset");
    const std::string escape = (dir / "asset" / "escape.gltf").string();
    std::ofstream(escape) << triangleGltf(kTriangle, [](nlohmann::json& j) {
        j["buffers"][0]["uri"] = "../secret.bin";
        j["buffers"][0]["byteLength"] = 64;
    });
    Result r = cli("bake '" + escape + "' -o '" + (dir / "a1").string() + "'");
    EXPECT_EQ(r.status, 4) << r.output;
    EXPECT_NE(r.output.find("outside the asset's folder"), std::string::npos) << r.output;
    // An index count of 1e9 in a tiny file: refused by its bounds before anything is allocated from it.
    const std::string huge = write("huge.gltf", triangleGltf(kTriangle, [](nlohmann::json& j) {
                                       j["accessors"][1]["count"] = 1000000000;
                                   }));
    const auto t0 = std::chrono::steady_clock::now();
    r = cli("bake '" + huge + "' -o '" + (dir / "a2").string() + "' --resolution 32");
    EXPECT_EQ(r.status, 4) << r.output;
    EXPECT_NE(r.output.find("do not fit"), std::string::npos) << r.output;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    // Numbers that overflowed or were taken as "not set".
    r = cli("bake '" + huge + "' -o '" + (dir / "a3").string() + "' --padding 2147483647");
    EXPECT_EQ(r.status, 2) << r.output;
    bakeTriangle(dir);
    const std::string atlas = (dir / "atlas").string(), pic = (dir / "p.png").string();
    const std::string tri = (dir / "tri.gltf").string();
    for (const char* bad : {"--min-iou nan", "--min-iou 2", "--max-depth-error -1", "--max-normal-error 500"}) {
        r = cli("verify '" + tri + "' '" + atlas + "' --views 1 --size 16x16 " + bad);
        EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    }
    for (const char* bad : {"--frame -1", "--time nan", "--time inf"}) {
        r = cli("preview '" + atlas + "' -o '" + pic + "' --size 16x16 " + bad);
        EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    }
    // A picture larger than memory allows is refused before the framebuffer is allocated.
    r = cli("preview '" + atlas + "' -o '" + pic + "' --size 16384x16384");
    EXPECT_EQ(r.status, 7) << r.output;
    EXPECT_NE(r.output.find("MiB"), std::string::npos) << r.output;
    expectNoOutput("a1");
    expectNoOutput("a2");
    EXPECT_FALSE(fs::exists(pic));
}

// Every input kept in tests/regressions (a crash, hang or runaway allocation once) with its status.
TEST_F(Cli, RegressionInputsEndWithTheirStatus) {
    const fs::path folder = fs::path(IMPOSTOR_SOURCE_DIR) / "tests" / "regressions";
    const nlohmann::json expected = nlohmann::json::parse(std::ifstream(folder / "expected.json"));
    size_t checked = 0;
    for (const auto& [name, want] : expected.items()) {
        if (name == "_") continue;
        // A status, or [status, words the message must hold].
        const int status = want.is_array() ? want[0].get<int>() : want.get<int>();
        const std::string words = want.is_array() ? want[1].get<std::string>() : "";
        const auto t0 = std::chrono::steady_clock::now();
        Result r = cli("bake '" + (folder / name).string() + "' -o '" + (dir / "out").string() + "' --resolution 32 -q");
        EXPECT_EQ(r.status, status) << name << ": " << r.output;
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0) << name;
        if (status == 0) {
            fs::remove_all(dir / "out");
        } else {
            EXPECT_EQ(r.output.rfind("impostor: error: ", 0), 0u) << name << ": " << r.output;
            EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << name << ": one line: " << r.output;
            EXPECT_NE(r.output.find(words), std::string::npos) << name << " should say '" << words << "': " << r.output;
        }
        expectNoOutput("out");
        ++checked;
    }
    EXPECT_GE(checked, 10u);
}

// ---- glTF reading details, through the library ----

#include "libbake/load_mesh.h"

TEST_F(Cli, GltfStripsFansMirrorsAndTextureTransform) {
    // Four vertices of a unit square; the same index list read as strip and as fan gives two triangles.
    const float quad[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    std::string bytes(reinterpret_cast<const char*>(quad), sizeof quad);
    auto gltf = [&](int mode, const nlohmann::json& node) {
        nlohmann::json j = {
            {"asset", {{"version", "2.0"}}},
            {"scenes", {{{"nodes", {0}}}}},
            {"nodes", {node}},
            {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"mode", mode}}}}}}},
            {"buffers",
             {{{"byteLength", bytes.size()},
               {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}},
            {"bufferViews", {{{"buffer", 0}, {"byteLength", bytes.size()}}}},
            {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}}}}};
        return write("q.gltf", j.dump());
    };
    for (int mode : {5, 6}) {  // TRIANGLE_STRIP, TRIANGLE_FAN
        libbake::LoadedMesh m = libbake::loadMesh(gltf(mode, {{"mesh", 0}}));
        ASSERT_EQ(m.mesh.triangles.size(), 2u) << mode;
        // The strip alternates its winding so both triangles face +z: (0 1 2), (2 1 3). The fan keeps the
        // order it lists: (0 1 2), (0 2 3) (this square's corners are not in fan order, so the second one
        // faces -z, as the file says).
        const std::vector<glm::uvec3> expected =
            mode == 5 ? std::vector<glm::uvec3>{{0, 1, 2}, {2, 1, 3}} : std::vector<glm::uvec3>{{0, 1, 2}, {0, 2, 3}};
        EXPECT_EQ(m.mesh.triangles, expected) << mode;
        if (mode == 5) {
            for (const auto& t : m.mesh.triangles)
                EXPECT_GT(glm::cross(m.mesh.positions[t.y] - m.mesh.positions[t.x],
                                     m.mesh.positions[t.z] - m.mesh.positions[t.x]).z,
                          0.0);
        }
    }
    // A mirroring node (negative scale) flips the winding back, so outside stays counter-clockwise.
    libbake::LoadedMesh plain = libbake::loadMesh(gltf(4, {{"mesh", 0}}));
    libbake::LoadedMesh mirrored = libbake::loadMesh(gltf(4, {{"mesh", 0}, {"scale", {-1.0, 1.0, 1.0}}}));
    auto normalZ = [](const libbake::LoadedMesh& m) {
        const auto& t = m.mesh.triangles[0];
        return glm::cross(m.mesh.positions[t.y] - m.mesh.positions[t.x],
                          m.mesh.positions[t.z] - m.mesh.positions[t.x])
            .z;
    };
    EXPECT_GT(normalZ(plain), 0.0);
    EXPECT_GT(normalZ(mirrored), 0.0);
    EXPECT_DOUBLE_EQ(mirrored.mesh.positions[1].x, -1.0);
    // KHR_texture_transform: scale, then rotate (counter-clockwise in uv, as three.js and the spec's
    // reference shader do), then offset.
    libtrace::TextureTransform tt;
    tt.scale = glm::vec2(2.0f, 0.5f);
    tt.rotation = 3.14159265f / 2.0f;
    tt.offset = glm::vec2(0.25f, 0.75f);
    glm::vec2 r = tt.apply(glm::vec2(1.0f, 1.0f));  // scaled (2, 0.5), rotated to (0.5, -2), offset
    EXPECT_NEAR(r.x, 0.75f, 1e-5f);
    EXPECT_NEAR(r.y, -1.25f, 1e-5f);
}

// ---- animated atlases ----

TEST_F(Cli, AnimatedBakePreviewVerifyAndBadInput) {
    REQUIRE_MODELS();
    const std::string fox = modelPath("Fox.glb");
    const std::string atlas = (dir / "fox").string();
    Result r = cli("bake '" + fox + "' -o '" + atlas +
                        "' --animation Survey --frames 4 --resolution 48 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "fox" / "manifest.json"));
    EXPECT_EQ(m["frames"]["count"], 4);
    EXPECT_EQ(m["frames"]["clip"]["name"], "Survey");
    for (const char* k : {"grid", "tile_size", "gutter", "list"}) EXPECT_TRUE(m["frames"].contains(k)) << k;
    EXPECT_TRUE(m["frames"]["list"][3].contains("statistics"));
    Result info = cli("info '" + atlas + "'");
    EXPECT_NE(info.output.find("4 frames in a 2 x 2 grid"), std::string::npos) << info.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "f.png").string() +
                 "' --frame 3 --size 48x48 --quiet");
    EXPECT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "f.png").string() + "' --frame 4 --size 48x48");
    EXPECT_EQ(r.status, 2) << r.output;
    r = cli("preview '" + atlas + "' --animate '" + (dir / "anim").string() + "' --size 48x48 --quiet");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "anim" / "frame_0003.png"));
    EXPECT_TRUE(fs::exists(dir / "anim" / "frames.png"));
    for (const auto& e : fs::directory_iterator(dir))  // written in a temporary folder, moved in whole
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    r = cli("verify '" + fox + "' '" + atlas + "' --views 6 --size 48x48 --frames 0,2 --json '" +
                 (dir / "v.json").string() + "' --quiet");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "v.json"))["views"].size(), 12u);

    auto fails = [&](const std::string& args, int status, const std::string& words) {
        const std::string res = args.find("--resolution") == std::string::npos ? " --resolution 32" : "";
        Result b = cli("bake " + args + " -o '" + (dir / "bad").string() + "'" + res);
        EXPECT_EQ(b.status, status) << args << ": " << b.output;
        EXPECT_NE(b.output.find(words), std::string::npos) << b.output;
        EXPECT_FALSE(fs::exists(dir / "bad"));
    };
    fails("'" + fox + "' --animation Dance", 2, "Survey");              // unknown clip: lists the clips
    fails("'" + fox + "' --frames 0", 2, "frames");                     // zero frames
    fails("'" + fox + "' --frames 4000 --resolution 512", 7, "16384");  // cannot fit the atlas
    fails("'" + modelPath("Box.glb") + "' --animation 0", 2, "no animations");
    // Sequences: a missing listed file, and a file with another topology.
    write("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    write("b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write("missing.txt", "a.obj\nnot-there.obj\n");
    fails("'" + (dir / "missing.txt").string() + "'", 3, "not-there.obj");
    write("mixed.txt", "a.obj\nb.obj\n");
    fails("'" + (dir / "mixed.txt").string() + "'", 4, "topology");
    write("same.txt", "a.obj\na.obj\n");
    r = cli("bake '" + (dir / "same.txt").string() + "' -o '" + (dir / "seq").string() +
                 "' --resolution 32 --quiet");
    EXPECT_EQ(r.status, 0) << r.output;
}

#include "analytic.h"

TEST_F(Cli, WarnsAboutInsideOutMeshes) {
    for (bool flip : {false, true}) {
        libtrace::Mesh cube = analytic::cube(glm::dvec3(0.0), 1.0, 2);
        std::string obj;
        for (const auto& p : cube.positions)
            obj += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
        for (const auto& t : cube.triangles)
            obj += "f " + std::to_string(t.x + 1) + " " + std::to_string((flip ? t.z : t.y) + 1) + " " +
                   std::to_string((flip ? t.y : t.z) + 1) + "\n";
        std::string in = write(flip ? "inside_out.obj" : "cube.obj", obj);
        Result r =
            cli("bake '" + in + "' -o '" + (dir / (flip ? "a" : "b")).string() + "' --resolution 32");
        EXPECT_EQ(r.status, 0) << r.output;
        EXPECT_EQ(r.output.find("inside out") != std::string::npos, flip) << r.output;
        EXPECT_EQ(r.output.find("coincident"), std::string::npos) << r.output;
    }
    // The cube with an inside-out copy of itself: its first crossing is a front face, so the inside-out
    // rule is silent, but every crossing is a coincident opposite pair.
    libtrace::Mesh both = analytic::cube(glm::dvec3(0.0), 1.0, 2);
    const size_t n = both.positions.size();
    libtrace::Mesh copy = both;
    for (auto& t : copy.triangles) std::swap(t.y, t.z);
    std::string obj;
    for (const auto* m : {&both, &copy})
        for (const auto& p : m->positions)
            obj += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
    for (size_t k = 0; k < 2; ++k)
        for (const auto& t : (k ? copy : both).triangles)
            obj += "f " + std::to_string(t.x + 1 + k * n) + " " + std::to_string(t.y + 1 + k * n) + " " +
                   std::to_string(t.z + 1 + k * n) + "\n";
    Result r = cli("bake '" + write("doubled.obj", obj) + "' -o '" + (dir / "c").string() + "' --resolution 32");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("coincident opposite faces"), std::string::npos) << r.output;
}

TEST_F(Cli, TranslucentModeOpticsFromGltfAndBadInput) {
    // A glTF material with KHR_materials_ior / _transmission / _volume: the bake records them as the
    // translucent mode's defaults; preview and verify run in every mode; bad optics and environment
    // images fail cleanly before anything is written.
    const float tetra[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::string in = write(
        "glass.gltf", triangleGltf(tetra, [](nlohmann::json& j) {
            j["extensionsUsed"] = {"KHR_materials_ior", "KHR_materials_transmission", "KHR_materials_volume"};
            j["materials"] = {{{"name", "glass"},
                               {"extensions",
                                {{"KHR_materials_ior", {{"ior", 1.33}}},
                                 {"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
                                 {"KHR_materials_volume",
                                  {{"thicknessFactor", 0.1},
                                   {"attenuationColor", {0.5, 0.25, 1.0}},
                                   {"attenuationDistance", 2.0}}}}}}};
            j["meshes"][0]["primitives"][0]["material"] = 0;
        }));
    const std::string atlas = (dir / "glass").string();
    Result r = cli("bake '" + in + "' -o '" + atlas + "' --resolution 48 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "glass" / "manifest.json"));
    ASSERT_TRUE(m.contains("optics")) << m.dump(2);
    EXPECT_NEAR(m["optics"]["ior"].get<double>(), 1.33, 1e-6);
    EXPECT_EQ(m["optics"]["material"], "glass");
    EXPECT_NEAR(m["optics"]["absorption"][0].get<double>(), -std::log(0.5) / 2.0, 1e-6);
    EXPECT_NEAR(m["optics"]["absorption"][1].get<double>(), -std::log(0.25) / 2.0, 1e-6);
    EXPECT_NEAR(m["optics"]["absorption"][2].get<double>(), 0.0, 1e-9);
    EXPECT_NEAR(m["optics"]["transmission"].get<double>(), 1.0, 1e-9);
    r = cli("info '" + atlas + "'");
    EXPECT_NE(r.output.find("IOR 1.33"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("material 'glass'"), std::string::npos) << r.output;

    const std::string pic = (dir / "p.png").string();
    for (const char* mode : {"opaque", "reflective", "translucent"}) {
        r = cli("preview '" + atlas + "' -o '" + pic + "' --size 40x40 --shadows --quiet --mode " +
                     mode);
        ASSERT_EQ(r.status, 0) << mode << ": " << r.output;
    }
    // The picture just written serves as an environment image (8-bit, so read as sRGB).
    const std::string env = (dir / "env.png").string();
    fs::rename(pic, env);
    r = cli("preview '" + atlas + "' -o '" + pic + "' --size 40x40 --mode translucent --ior 1.5 " +
                 "--absorption 0.5,1,2 --max-bounces 4 --env '" + env + "' --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_TRUE(fs::exists(pic));
    fs::remove(pic);
    r = cli("verify '" + in + "' '" + atlas + "' --views 6 --size 40x40 --mode translucent --env '" +
                 env + "' --json '" + (dir / "v.json").string() + "' --diff '" + (dir / "d.png").string() +
                 "'");
    ASSERT_EQ(r.status, 0) << r.output;
    nlohmann::json v = nlohmann::json::parse(std::ifstream(dir / "v.json"));
    EXPECT_EQ(v["render"]["mode"], "translucent");
    EXPECT_NEAR(v["render"]["ior"].get<double>(), 1.33, 1e-6);  // the glTF's, as no --ior was given
    EXPECT_EQ(v["render"]["filter"], "smooth");
    EXPECT_TRUE(v["summary"].contains("color_psnr_min"));
    EXPECT_TRUE(v["views"][0].contains("image_psnr_db"));
    EXPECT_TRUE(fs::exists(dir / "d.png"));
    fs::remove(dir / "d.png");
    fs::remove(dir / "v.json");

    // An atlas whose recorded optics are not numbers: a bad atlas (9), nothing written.
    {
        fs::copy(dir / "glass", dir / "badoptics", fs::copy_options::recursive);
        nlohmann::json bad = nlohmann::json::parse(std::ifstream(dir / "badoptics" / "manifest.json"));
        bad["optics"]["ior"] = "glass";
        std::ofstream(dir / "badoptics" / "manifest.json") << bad.dump();
        r = cli("preview '" + (dir / "badoptics").string() + "' -o '" + pic +
                     "' --size 40x40 --mode translucent");
        EXPECT_EQ(r.status, 9) << r.output;
        EXPECT_NE(r.output.find("optics"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(pic));
    }
    const std::string corrupt =
        write("corrupt.png", std::string("\x89PNG\r\n\x1a\nthis is not a picture", 28));
    for (const auto& [args, status, words] :
         {std::tuple<std::string, int, std::string>{"--mode translucent --ior 0", 2, "--ior"},
          {"--mode translucent --ior -1.5", 2, "--ior"},
          {"--mode translucent --ior nan", 2, "--ior"},
          {"--mode translucent --ior inf", 2, "--ior"},
          {"--mode translucent --ior glass", 2, "--ior"},
          {"--mode translucent --max-bounces 0", 2, "--max-bounces"},
          {"--mode translucent --absorption -1", 2, "--absorption"},
          {"--mode translucent --absorption 1,2", 2, "--absorption"},
          {"--mode glass", 2, "--mode"},
          {"--normal-lod 7", 2, "--normal-lod"},
          {"--mode translucent --env '" + (dir / "missing.exr").string() + "'", 3, "missing.exr"},
          {"--mode reflective --env '" + corrupt + "'", 4, "corrupt.png"}}) {
        r = cli("preview '" + atlas + "' -o '" + pic + "' --size 40x40 " + args);
        EXPECT_EQ(r.status, status) << args << ": " << r.output;
        EXPECT_NE(r.output.find(words), std::string::npos) << args << ": " << r.output;
        EXPECT_FALSE(fs::exists(pic)) << args;
        r = cli("verify '" + in + "' '" + atlas + "' --views 6 --size 40x40 --json '" +
                     (dir / "v.json").string() + "' " + args);
        EXPECT_EQ(r.status, status) << "verify " << args << ": " << r.output;
        EXPECT_FALSE(fs::exists(dir / "v.json")) << args;
    }
}

TEST_F(Cli, FarFloatPositionsAreReportedNotBakedSilently) {
    // glTF positions are float32: a unit triangle 1e7 from the origin has 1.2-unit steps, so its shape is
    // quantised in the file. The bake says so, with the numbers; near the origin nothing is said.
    const float far[9] = {1e7f, 1e7f, 1e7f, 1e7f + 1.0f, 1e7f, 1e7f, 1e7f, 1e7f + 1.0f, 1e7f};
    const libbake::LoadedMesh lm = libbake::loadMesh(write("far.gltf", triangleGltf(far)));
    ASSERT_EQ(lm.warnings.size(), 1u);
    EXPECT_NE(lm.warnings[0].find("quantised"), std::string::npos) << lm.warnings[0];
    EXPECT_NE(lm.warnings[0].find("1e+07"), std::string::npos) << lm.warnings[0];
    EXPECT_TRUE(libbake::loadMesh(write("near.gltf", triangleGltf(kTriangle))).warnings.empty());
    // 1e3 from the origin a unit triangle still has 8000 steps across: no warning (at 1e4, 840: a warning,
    // its steps are 0.12% of its size, a texel at 1024^2).
    const float mid[9] = {1e3f, 0, 0, 1e3f + 1.0f, 0, 0, 1e3f, 1.0f, 0};
    EXPECT_TRUE(libbake::loadMesh(write("mid.gltf", triangleGltf(mid))).warnings.empty());
}

TEST_F(Cli, FarObjCoordinatesAreReadInDouble) {
    // OBJ coordinates are read in double (OpenMesh's float32 reads quantised a unit triangle at 1e7 and
    // collapsed it to a point at 1e9): both load without a warning, and the one at 1e9 bakes.
    const std::string far7 = write("far7.obj", "v 10000000 10000000 10000000\nv 10000001 10000000 10000000\n"
                                               "v 10000000 10000001 10000000\nf 1 2 3\n");
    EXPECT_TRUE(libbake::loadMesh(far7).warnings.empty());
    const std::string far9 = write("far9.obj", "v 1000000000 1000000000 1000000000\nv 1000000001 1000000000 1000000000\n"
                                               "v 1000000000 1000000001 1000000000\nf 1 2 3\n");
    const Result r = cli("bake '" + far9 + "' -o '" + (dir / "a9").string() + "' --resolution 32");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "a9" / "manifest.json"));
}

TEST_F(Cli, ACutPngInAnAtlasIsOneLineNamingIt) {
    // OpenImageIO stacks libpng's messages under its own, and libpng prints a line of its own to standard
    // error: the error is still exactly one line, naming the file.
    const std::string obj = write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    const fs::path atlas = dir / "atlas";
    ASSERT_EQ(cli("bake '" + obj + "' -o '" + atlas.string() + "' --resolution 32 --quiet").status, 0);
    const fs::path png = atlas / "depth_0.png";
    const std::string bytes = [&] {
        std::ifstream f(png, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }();
    std::ofstream(png, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
    const Result r = cli("preview '" + atlas.string() + "' -o '" + (dir / "p.png").string() + "'");
    EXPECT_EQ(r.status, 9) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_EQ(r.output.rfind("impostor: error: " + png.string() + ": ", 0), 0u) << r.output;
}
