// The command line's bake and info: an atlas baked and described, the help, one real process per exit status,
// and every kind of bad input an error with its status and one line (hostile inputs: test_hostile.cpp).
#include "cli_fixture.h"
#include "libbake/atlas.h"

TEST_F(Cli, BakesAndDescribesAnAtlas) {
    std::string in = write("tri.gltf", triangleGltf(kTriangle));
    Result r = cli("bake '" + in + "' -o '" + (dir / "atlas").string() + "' --resolution 64");
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_TRUE(fs::exists(dir / "atlas" / "manifest.json"));
    nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "atlas" / "manifest.json"));
    EXPECT_EQ(m["format"], "true-impostor-atlas");
    EXPECT_EQ(m["version"], 3);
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

// --version prints what every manifest records as its generator (batch skips atlases of the same one).
TEST_F(Cli, VersionIsTheManifestsGenerator) {
    Result r = cli("--version");
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.output, std::string("impostor ") + libbake::version() + "\n");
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
    // Nor an earlier atlas's folder that holds the mesh baked, which replacing it lost (exit 0); the same for
    // impostor lod's folder.
    r = cli("bake '" + in + "' -o '" + (dir / "atlas").string() + "' --resolution 16 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    fs::copy_file(in, dir / "atlas" / "tri.gltf");
    r = cli("bake '" + (dir / "atlas" / "tri.gltf").string() + "' -o '" + (dir / "atlas").string() + "' --resolution 16");
    EXPECT_EQ(r.status, 8) << r.output;
    EXPECT_NE(r.output.find("which it reads"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(dir / "atlas" / "tri.gltf"));
    EXPECT_TRUE(fs::exists(dir / "atlas" / "manifest.json"));
    fs::create_directories(dir / "chain");
    write("chain/lod.json", "{}");
    fs::copy_file(in, dir / "chain" / "tri.gltf");
    r = cli("lod '" + (dir / "chain" / "tri.gltf").string() + "' -o '" + (dir / "chain").string() + "' --quiet");
    EXPECT_EQ(r.status, 8) << r.output;
    EXPECT_TRUE(fs::exists(dir / "chain" / "tri.gltf"));
}

TEST_F(Cli, AnOptionTakenForAnOutputIsRefused) {
    // CLI11 hands an option its required value even where the next word is an option the subcommand does
    // not know (a global one): `verify ... --json --quiet` wrote a file named "--quiet" in the working
    // folder. Every output path refuses a value that starts with '-' (but "-", standard output), status 2,
    // nothing written; ./-NAME still names such a file.
    bakeTriangle(dir);
    const std::string atlas = (dir / "atlas").string(), tri = (dir / "tri.gltf").string();
    for (const std::string& args : {"verify '" + tri + "' '" + atlas + "' --views 1 --size 16x16 --json --quiet",
                                    "verify '" + tri + "' '" + atlas + "' --views 1 --size 16x16 --diff --quiet",
                                    "preview '" + atlas + "' --size 16x16 -o --quiet",
                                    "bake '" + tri + "' -o --quiet", "batch '" + tri + "' -o --quiet",
                                    "lod '" + tri + "' -o --quiet"}) {
        const Result r = cli(args);
        EXPECT_EQ(r.status, 2) << args << ": " << r.output;
        EXPECT_NE(r.output.find("looks like an option"), std::string::npos) << args << ": " << r.output;
        EXPECT_FALSE(fs::exists("--quiet")) << args;
    }
    const Result ok = cli("verify '" + tri + "' '" + atlas + "' --views 1 --size 16x16 --json '" + (dir / "-r.json").string() + "'");
    EXPECT_EQ(ok.status, 0) << ok.output;  // a path that holds such a name elsewhere is fine
    EXPECT_TRUE(fs::exists(dir / "-r.json"));
    EXPECT_EQ(cli("verify '" + tri + "' '" + atlas + "' --views 1 --size 16x16 --quiet --json -").status, 0);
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


