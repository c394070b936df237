// The command line's preview and verify: pictures, the triangles and the ring, the marches and their cost,
// broken atlases and GL errors; animated atlases through bake, preview and verify.
#include "analytic.h"
#include "cli_fixture.h"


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
        double costliest = 0.0;
        for (const auto& v : rep["views"]) {
            EXPECT_GT(v["steps_mean"].get<double>(), 1.0) << march;
            EXPECT_GE(v["steps_max"].get<double>(), v["steps_mean"].get<double>()) << march;
            // Every fetch over the pixels the impostor covers: each covered pixel read something, so at least
            // the mean over the pixels that read anything, and the total over those pixels.
            const double per = v["fetches_per_covered_pixel"].get<double>(), covered = v["impostor_pixels"].get<double>();
            EXPECT_GE(per, v["fetches_mean"].get<double>() * (1.0 - 1e-12)) << march;
            EXPECT_NEAR(per * covered, v["fetches_total"].get<double>(), 1e-6 * v["fetches_total"].get<double>()) << march;
            EXPECT_GT(v["fetches_total"].get<double>(), 0.0) << march;
            costliest = std::max(costliest, per);
        }
        EXPECT_EQ(rep["summary"]["fetches_per_covered_pixel_max"].get<double>(), costliest) << march;
        EXPECT_TRUE(rep["summary"].contains("steps_mean"));
        EXPECT_TRUE(rep["summary"].contains("steps_max"));
        // fetches_mean and fetches_max are the figures' names; steps_* their aliases for one version.
        EXPECT_EQ(rep["summary"]["fetches_mean"], rep["summary"]["steps_mean"]);
        EXPECT_EQ(rep["summary"]["fetches_max"], rep["summary"]["steps_max"]);
    }
}

TEST_F(Cli, LayerStorage) {
    // --layer-storage: the duck (8 layers on some axis) with its later layers as pages by default and whole
    // with `dense`: info's figure is the manifest's, verify names the storage and the GPU bytes it held
    // (fewer sparse), the nearest filter's pictures are the same bytes, a bad value is a usage error.
    REQUIRE_MODELS();
    const std::string mesh = modelPath("Duck.glb"), atlas = (dir / "duck").string();
    Result r = cli("bake '" + mesh + "' -o '" + atlas + "' --resolution 96 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "duck" / "manifest.json"));
    ASSERT_GT(m["bytes"]["gpu_maps"]["depth_pages"].get<uint64_t>(), 0u);
    r = cli("info '" + atlas + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    char want[64];
    std::snprintf(want, sizeof want, "on the GPU %.1f MiB", double(m["bytes"]["gpu"].get<uint64_t>()) / 1048576.0);
    EXPECT_NE(r.output.find(want), std::string::npos) << want << "\n" << r.output;
    uint64_t held[2] = {0, 0};
    std::string picture[2];
    for (int k = 0; k < 2; ++k) {
        const std::string storage = k ? "dense" : "sparse";
        r = cli("verify '" + mesh + "' '" + atlas + "' --views 3 --size 48x48 --layer-storage " + storage + " --json '" +
                (dir / "v.json").string() + "' --quiet");
        ASSERT_EQ(r.status, 0) << r.output;
        const nlohmann::json rep = nlohmann::json::parse(std::ifstream(dir / "v.json"));
        EXPECT_EQ(rep["render"]["layer_storage"], k ? "dense" : "sparse");
        held[k] = rep["render"]["gpu_bytes"].get<uint64_t>();
        const fs::path png = dir / ("p" + storage + ".png");
        r = cli("preview '" + atlas + "' -o '" + png.string() + "' --size 96x96 --filter nearest --view 30,40 --layer-storage " +
                storage + " --quiet");
        ASSERT_EQ(r.status, 0) << r.output;
        std::ifstream in(png, std::ios::binary);
        picture[k].assign(std::istreambuf_iterator<char>(in), {});
    }
    EXPECT_EQ(held[0], m["bytes"]["gpu"].get<uint64_t>());
    EXPECT_LT(held[0], held[1]);
    EXPECT_FALSE(picture[0].empty());
    EXPECT_EQ(picture[0], picture[1]);
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' --layer-storage packed");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST_F(Cli, VerifySaysWhereTheMeshCoversNoPixel) {
    // SimpleSkin lies in the plane z = 0: ten of the 28 default views see it exactly edge-on, where the real
    // mesh covers no pixel and the impostor draws its one-texel shell. Their IoU is 0 (and counts), and
    // verify says why, in the table's note and in the summary's views_without_mesh_pixels.
    REQUIRE_MODELS();
    const std::string mesh = modelPath("SimpleSkin.gltf"), atlas = (dir / "skin").string();
    Result r = cli("bake '" + mesh + "' -o '" + atlas + "' --resolution 64 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    r = cli("verify '" + mesh + "' '" + atlas + "' --size 48x48 --json '" + (dir / "v.json").string() + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json rep = nlohmann::json::parse(std::ifstream(dir / "v.json"));
    int edge_on = 0;
    for (const auto& v : rep["views"]) edge_on += v["reference_pixels"].get<uint64_t>() == 0;
    EXPECT_GE(edge_on, 8);
    EXPECT_EQ(rep["summary"]["views_without_mesh_pixels"].get<int>(), edge_on);
    EXPECT_EQ(rep["summary"]["iou_min"].get<double>(), 0.0);
    EXPECT_NE(r.output.find("note: the mesh covers no pixel in "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("edge-on"), std::string::npos) << r.output;
    // A closed mesh from the same views has no such note.
    const std::string box = modelPath("Box.glb"), box_atlas = (dir / "box").string();
    ASSERT_EQ(cli("bake '" + box + "' -o '" + box_atlas + "' --resolution 48 --quiet").status, 0);
    r = cli("verify '" + box + "' '" + box_atlas + "' --size 48x48");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output.find("note: the mesh covers no pixel"), std::string::npos) << r.output;
}

TEST_F(Cli, InstanceCullingLeavesThePictureAsItIs) {
    // --instance-culling on (the default) and off, and --dop-clip on (the default) and off: the same ring
    // picture byte for byte, impostors and triangles alike; the summary says how many were left out; a value other than on or off is a usage error.
    // The quads' clip rectangles (--quad-clip, on by default) move rounding (tests/gl bounds it), so the
    // pictures compared byte for byte are drawn without; with them it draws too.
    REQUIRE_MODELS();
    const std::string mesh = modelPath("Box.glb"), atlas = (dir / "box").string();
    ASSERT_EQ(cli("bake '" + mesh + "' -o '" + atlas + "' --resolution 48 --quiet").status, 0);
    const std::string ring = "' --ring 3000 --size 128x96 --view 20,15 --quad-clip off";
    auto picture = [&](const std::string& name) {
        std::ifstream in(dir / name, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    Result r = cli("preview '" + atlas + "' -o '" + (dir / "on.png").string() + ring);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(" hidden)"), std::string::npos) << r.output;  // "... leaving out N of 3000 ..."
    r = cli("preview '" + atlas + "' -o '" + (dir / "off.png").string() + ring + " --instance-culling off");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output.find("leaving out"), std::string::npos) << r.output;
    EXPECT_EQ(picture("on.png"), picture("off.png"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "t_on.png").string() + ring + " --triangles '" + mesh + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("leaving out"), std::string::npos) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "t_off.png").string() + ring + " --triangles '" + mesh +
            "' --instance-culling off");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(picture("t_on.png"), picture("t_off.png"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + ring + " --instance-culling maybe");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "clip.png").string() + "' --ring 3000 --size 128x96 --view 20,15");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "clip.png"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + ring + " --quad-clip maybe");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    // The view rays' clip to each frame's 26-DOP (--dop-clip, on by default) leaves the picture as it is.
    r = cli("preview '" + atlas + "' -o '" + (dir / "no_dop.png").string() + ring + " --dop-clip off");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(picture("on.png"), picture("no_dop.png"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + ring + " --dop-clip maybe");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST_F(Cli, LevelOfDetailOptions) {
    // --lod-pixels, --lod-linear-pixels and --fetch-budget from the command line: a ring small enough that
    // every asteroid takes the far march, the levels picture and its summary, the exact march with both 0,
    // verify's report naming them, and every out-of-range value a usage error (exit 2) with no picture.
    REQUIRE_MODELS();
    const std::string mesh = modelPath("Box.glb"), atlas = (dir / "box").string();
    Result r = cli("bake '" + mesh + "' -o '" + atlas + "' --resolution 48 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "ring.png").string() + "' --ring 200 --size 96x64 --levels '" +
            (dir / "levels.png").string() + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "levels.png"));
    EXPECT_NE(r.output.find("linear 100.0%"), std::string::npos) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "exact.png").string() + "' --ring 200 --size 96x64 --lod-pixels 0 "
            "--lod-linear-pixels 0 --fetch-budget 64 --levels '" + (dir / "levels0.png").string() + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("L0 100.0%"), std::string::npos) << r.output;
    r = cli("verify '" + mesh + "' '" + atlas + "' --views 2 --size 48x48 --lod-pixels 1 --fetch-budget 500 --json '" +
            (dir / "v.json").string() + "' --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json rep = nlohmann::json::parse(std::ifstream(dir / "v.json"));
    EXPECT_EQ(rep["render"]["lod_pixels"], 1.0);
    EXPECT_EQ(rep["render"]["lod_linear_pixels"], 16.0);
    EXPECT_EQ(rep["render"]["fetch_budget"], 500);
    for (const char* bad : {"--lod-pixels -1", "--lod-pixels 65", "--lod-pixels nan", "--lod-linear-pixels -0.5",
                            "--lod-linear-pixels 5000", "--fetch-budget -1", "--fetch-budget 100001"}) {
        r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' " + bad);
        EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    }
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' --levels '" + (dir / "l.png").string() +
            "' --contact-sheet 4");
    EXPECT_EQ(r.status, 2) << r.output;
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' --levels '" + (dir / "l.png").string() +
            "' --triangles '" + mesh + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    EXPECT_FALSE(fs::exists(dir / "l.png"));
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

TEST_F(Cli, OutputsThatNameOneFileOrAnInputAreRefused) {
    // Two pictures to one file kept only the last written (preview -o a.png --steps a.png: the steps map, exit
    // 0), and verify --json MESH replaced the mesh with the report: both are usage errors now, before anything
    // is drawn or written, whatever the spelling of the path; a folder as a picture is named as such.
    bakeTriangle(dir);
    const std::string atlas = (dir / "atlas").string(), out = (dir / "p.png").string(), mesh = (dir / "tri.gltf").string();
    auto bytes = [](const std::string& path) {
        std::ifstream f(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    };
    const std::string mesh_bytes = bytes(mesh);
    for (const std::string& extra : {"--steps '" + out + "'", "--depth '" + (dir / "." / "p.png").string() + "'",
                                     "--levels '" + (dir / "atlas" / ".." / "p.png").string() + "'",
                                     "--steps '" + (dir / "s.png").string() + "' --levels '" + (dir / "s.png").string() + "'"}) {
        Result r = cli("preview '" + atlas + "' -o '" + out + "' --size 32x32 " + extra);
        EXPECT_EQ(r.status, 2) << extra << ": " << r.output;
        EXPECT_NE(r.output.find("name the same file"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out)) << extra;
        EXPECT_FALSE(fs::exists(dir / "s.png")) << extra;
    }
    Result r = cli("preview '" + atlas + "' -o '" + out + "' --size 32x32 --triangles '" + mesh + "' --depth '" + mesh + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("names the mesh it reads"), std::string::npos) << r.output;
    r = cli("preview '" + atlas + "' -o '" + out + "' --size 32x32 --steps '" + dir.string() + "'");
    EXPECT_EQ(r.status, 8) << r.output;
    EXPECT_NE(r.output.find("is a folder"), std::string::npos) << r.output;
    r = cli("verify '" + mesh + "' '" + atlas + "' --size 32x32 --views 2 --json '" + mesh + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("names the mesh it reads"), std::string::npos) << r.output;
    const std::string report = (dir / "r.json").string();
    r = cli("verify '" + mesh + "' '" + atlas + "' --size 32x32 --views 2 --json '" + report + "' --diff '" + report + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_FALSE(fs::exists(report));
    EXPECT_EQ(bytes(mesh), mesh_bytes);
    // Nor a file of the atlas drawn (preview -o ATLAS/depth_0.png replaced a layer of it); a new file in its
    // folder is fine.
    const std::string layer = (dir / "atlas" / "depth_0.png").string(), layer_bytes = bytes(layer);
    r = cli("preview '" + atlas + "' -o '" + layer + "' --size 32x32");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("names the atlas file it reads"), std::string::npos) << r.output;
    r = cli("verify '" + mesh + "' '" + atlas + "' --size 32x32 --views 2 --json '" + (dir / "atlas" / "manifest.json").string() + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_EQ(bytes(layer), layer_bytes);
    EXPECT_TRUE(nlohmann::json::parse(bytes((dir / "atlas" / "manifest.json").string())).contains("bytes"));
    r = cli("preview '" + atlas + "' -o '" + (dir / "atlas" / "preview.png").string() + "' --size 32x32");
    EXPECT_EQ(r.status, 0) << r.output;
    // Distinct files (and the report on standard output) still work: the views are checked (0 or 1, not 2).
    r = cli("verify '" + mesh + "' '" + atlas + "' --size 32x32 --views 2 --json - --diff '" + (dir / "d.png").string() + "'");
    EXPECT_LE(r.status, 1) << r.output;
    EXPECT_TRUE(fs::exists(dir / "d.png"));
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

// --gl: EGL and OSMesa draw the same picture here (both llvmpipe); verify's JSON says which drew; a way that
// does not exist is a usage error, an IMPOSTOR_GL that does not is GL unavailable; neither leaves a picture.
TEST_F(Cli, PreviewAndVerifyThroughEglOrOsMesa) {
    const std::string mesh = bakeTriangle(dir);
    const std::string atlas = (dir / "atlas").string();
    auto bytes = [](const fs::path& p) {
        std::ifstream f(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), {});
    };
    for (const char* way : {"egl", "osmesa"}) {
        Result r = cli("preview '" + atlas + "' -o '" + (dir / (std::string(way) + ".png")).string() +
                       "' --size 96x64 --view 30,20 --gl " + way);
        ASSERT_EQ(r.status, 0) << r.output;
        EXPECT_NE(r.output.find(way == std::string("egl") ? ", EGL)" : ", OSMesa)"), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("timer query"), std::string::npos) << r.output;
    }
    EXPECT_FALSE(bytes(dir / "egl.png").empty());
    EXPECT_EQ(bytes(dir / "egl.png"), bytes(dir / "osmesa.png"));
    // The timed draw is a game's (the port's shader, colour and depth only) unless --all-targets, --steps or
    // --levels ask for the verification targets; the picture is the same either way, and the line says which.
    Result all = cli("preview '" + atlas + "' -o '" + (dir / "all.png").string() + "' --size 96x64 --view 30,20 --all-targets");
    ASSERT_EQ(all.status, 0) << all.output;
    EXPECT_NE(all.output.find("every verification target"), std::string::npos) << all.output;
    EXPECT_EQ(bytes(dir / "all.png"), bytes(dir / "osmesa.png"));
    Result steps = cli("preview '" + atlas + "' -o '" + (dir / "s.png").string() + "' --size 96x64 --view 30,20 --steps '" +
                       (dir / "steps.png").string() + "'");
    ASSERT_EQ(steps.status, 0) << steps.output;
    EXPECT_NE(steps.output.find("every verification target"), std::string::npos) << steps.output;
    Result game = cli("preview '" + atlas + "' -o '" + (dir / "g.png").string() + "' --size 96x64 --view 30,20");
    EXPECT_NE(game.output.find("colour and depth only"), std::string::npos) << game.output;
    Result r = cli("verify '" + mesh + "' '" + atlas + "' --views 2 --size 48x48 --gl egl --json '" +
                   (dir / "v.json").string() + "' --quiet");
    ASSERT_NE(r.status, 2) << r.output;
    const nlohmann::json rep = nlohmann::json::parse(std::ifstream(dir / "v.json"));
    EXPECT_EQ(rep["render"]["gl"], "egl");
    EXPECT_NE(rep["render"]["renderer"].get<std::string>().find("EGL"), std::string::npos);
    r = cli("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "' --gl vulkan");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--gl"), std::string::npos) << r.output;
    r = impostorProcess("preview '" + atlas + "' -o '" + (dir / "x.png").string() + "'", "IMPOSTOR_GL=vulkan");
    EXPECT_EQ(r.status, 11) << r.output;
    EXPECT_NE(r.output.find("IMPOSTOR_GL=vulkan"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

// Inputs from the hostile-file campaign (issue "Hostile files"): each an error with its status, at once.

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



// verify MESH OTHER_MESH: two meshes compared by verify's metrics, both traced (no atlas, no GL). A sphere
// against itself is exact; against a coarser tessellation (162 vertices against 2562) the silhouette and
// depth differ by the facets' sag, about 1 - cos(9.2 degrees) = 0.013 R radially at a facet's middle; the
// 95th percentile of depth along the view rays is larger because rays near the silhouette graze the
// facets (measured 0.050 R; bounded at 0.08).
TEST_F(Cli, VerifyComparesTwoMeshes) {
    auto obj = [&](const std::string& name, int levels) {
        const libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, levels);
        std::string s;
        for (const auto& p : m.positions)
            s += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
        for (const auto& t : m.triangles)
            s += "f " + std::to_string(t.x + 1) + " " + std::to_string(t.y + 1) + " " + std::to_string(t.z + 1) + "\n";
        return write(name, s);
    };
    const std::string fine = obj("fine.obj", 4), coarse = obj("coarse.obj", 2);
    const std::string json = (dir / "report.json").string();
    Result r = cli("verify '" + fine + "' '" + fine + "' --views 6 --size 96x96 --json '" + json + "' --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    nlohmann::json rep = nlohmann::json::parse(std::ifstream(json));
    EXPECT_EQ(rep["summary"]["iou_min"], 1.0);
    EXPECT_EQ(rep["summary"]["depth_error_p95_max"], 0.0);
    EXPECT_EQ(rep["other_mesh"], fine);
    r = cli("verify '" + fine + "' '" + coarse + "' --views 6 --size 96x96 --json '" + json + "' --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    rep = nlohmann::json::parse(std::ifstream(json));
    const double iou = rep["summary"]["iou_min"], depth = rep["summary"]["depth_error_p95_max"];
    EXPECT_LT(iou, 1.0);
    EXPECT_GT(iou, 0.95);
    EXPECT_GT(depth, 0.005);
    EXPECT_LT(depth, 0.08);
    EXPECT_EQ(rep["triangles"]["mesh"], 20 * 256);
    EXPECT_EQ(rep["triangles"]["other_mesh"], 20 * 16);
    // Thresholds judge it as they judge an atlas; --frames has nothing to pick.
    EXPECT_EQ(cli("verify '" + fine + "' '" + coarse + "' --views 6 --size 96x96 --min-iou 0.9999 --quiet").status, 1);
    EXPECT_EQ(cli("verify '" + fine + "' '" + coarse + "' --frames 0 --quiet").status, 2);
}

// verify --draw-command: another renderer draws the atlas. verify hands it every camera in cameras.json,
// runs it once, and reads its pictures; a command that fails, writes nothing or writes the wrong size is
// exit 13 naming what is wrong. (web/test/verify.test.mjs runs the real one, the WebGL2 port.)
TEST_F(Cli, VerifyDrawCommandReadsAnotherRenderersPictures) {
    REQUIRE_MODELS();
    const std::string mesh = modelPath("Box.glb"), atlas = (dir / "box").string();
    ASSERT_EQ(cli("bake '" + mesh + "' -o '" + atlas + "' --resolution 64 --quiet").status, 0);
    const std::string capture = (dir / "cameras.json").string(), json = (dir / "report.json").string();
    // A drawer that keeps the request and writes every picture empty (12 zero floats a pixel: nothing
    // covered, black) or, with BAD set, one picture of the wrong size.
    const std::string drawer = write("drawer.sh",
                                     "cp \"$1\" '" + capture + "'\n"
                                     "n=$(grep -c '\"eye\"' \"$1\")\n"
                                     "i=0; while [ $i -lt $n ]; do head -c $((48 * 40 * 48)) /dev/zero > \"$2/view_$i.f32\"; i=$((i + 1)); done\n"
                                     "if [ -n \"$BAD\" ]; then head -c 100 /dev/zero > \"$2/view_0.f32\"; fi\n"
                                     "echo '{\"renderer\": \"a test\"}' > \"$2/renderer.json\"\n");
    Result r = cli("verify '" + mesh + "' '" + atlas + "' --views 6 --size 48x40 --draw-command 'sh " + drawer +
                   "' --json '" + json + "' --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json cams = nlohmann::json::parse(std::ifstream(capture));
    ASSERT_EQ(cams["cameras"].size(), 6u);
    EXPECT_EQ(cams["cameras"][0]["width"], 48);
    EXPECT_EQ(cams["cameras"][0]["height"], 40);
    EXPECT_EQ(cams["render"]["march"], "hierarchical");
    EXPECT_TRUE(fs::path(cams["atlas"].get<std::string>()).is_absolute());
    const nlohmann::json rep = nlohmann::json::parse(std::ifstream(json));
    EXPECT_EQ(rep["views"].size(), 6u);
    EXPECT_EQ(rep["summary"]["iou_min"], 0.0);  // nothing drawn: the metrics say so
    EXPECT_EQ(rep["render"]["renderer"], "a test");
    EXPECT_EQ(rep["render"]["draw_command"], "sh " + drawer);
    r = cli("verify '" + mesh + "' '" + atlas + "' --views 6 --size 48x40 --draw-command 'sh " + drawer +
            "' --min-iou 0.5 --quiet");
    EXPECT_EQ(r.status, 1) << r.output;
    r = cli("verify '" + mesh + "' '" + atlas + "' --views 6 --size 48x40 --draw-command false --quiet");
    EXPECT_EQ(r.status, 13) << r.output;
    EXPECT_NE(r.output.find("exited with status 1"), std::string::npos) << r.output;
    r = cli("verify '" + mesh + "' '" + atlas + "' --views 6 --size 48x40 --draw-command true --quiet");
    EXPECT_EQ(r.status, 13) << r.output;
    EXPECT_NE(r.output.find("view_0.f32"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("no picture"), std::string::npos) << r.output;
    setenv("BAD", "1", 1);
    r = cli("verify '" + mesh + "' '" + atlas + "' --views 6 --size 48x40 --draw-command 'sh " + drawer + "' --quiet");
    unsetenv("BAD");
    EXPECT_EQ(r.status, 13) << r.output;
    EXPECT_NE(r.output.find("wrote 100 bytes"), std::string::npos) << r.output;
    // A FIFO where a picture should be is no picture (not a read that waits for ever).
    const std::string fifo = write("fifo.sh", "mkfifo \"$2/view_0.f32\"\n");
    r = cli("verify '" + mesh + "' '" + atlas + "' --views 6 --size 48x40 --draw-command 'sh " + fifo + "' --quiet");
    EXPECT_EQ(r.status, 13) << r.output;
    EXPECT_NE(r.output.find("view_0.f32: --draw-command wrote no picture"), std::string::npos) << r.output;
    EXPECT_EQ(cli("verify '" + mesh + "' '" + mesh + "' --draw-command true --quiet").status, 2);
}

// --textures bc and astc through every command: bake, info (the block formats named), preview, verify (within
// their bounds of the PNG atlas's: the depth maps are the same PNGs) and batch (the job key `textures`).
TEST_F(Cli, BlockMapsThroughEveryCommand) {
    REQUIRE_MODELS();
    const std::string mesh = modelPath("Box.glb");
    for (const char* t : {"png", "bc", "astc"}) {
        Result r = cli("bake '" + mesh + "' -o '" + (dir / t).string() + "' --resolution 64 --textures " + t + " --quiet");
        ASSERT_EQ(r.status, 0) << r.output;
        r = cli("verify '" + mesh + "' '" + (dir / t).string() + "' --views 6 --size 64x64 --json '" +
                (dir / (std::string(t) + ".json")).string() + "' --quiet");
        EXPECT_EQ(r.status, 0) << r.output;
    }
    Result info = cli("info '" + (dir / "bc").string() + "'");
    EXPECT_EQ(info.status, 0) << info.output;
    EXPECT_NE(info.output.find("normal (oct16, BC5_UNORM_BLOCK) albedo (BC1_RGBA_SRGB_BLOCK)"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("normal_layers.ktx2"), std::string::npos) << info.output;
    info = cli("info '" + (dir / "astc").string() + "'");
    EXPECT_EQ(info.status, 0) << info.output;
    EXPECT_NE(info.output.find("normal (oct16, ASTC_4x4_UNORM_BLOCK) albedo (ASTC_4x4_SRGB_BLOCK)"), std::string::npos) << info.output;
    Result r;
    for (const char* t : {"bc", "astc"}) {
        r = cli("preview '" + (dir / t).string() + "' -o '" + (dir / (std::string(t) + ".png")).string() + "' --size 64x64 --quiet");
        EXPECT_EQ(r.status, 0) << r.output;
        const nlohmann::json p = nlohmann::json::parse(std::ifstream(dir / "png.json"))["summary"];
        const nlohmann::json b = nlohmann::json::parse(std::ifstream(dir / (std::string(t) + ".json")))["summary"];
        EXPECT_EQ(b["iou_min"], p["iou_min"]) << t;
        EXPECT_EQ(b["depth_error_p95_max"], p["depth_error_p95_max"]) << t;
        EXPECT_LT(b["normal_error_median_deg_max"].get<double>(), p["normal_error_median_deg_max"].get<double>() + 1.5) << t;
        EXPECT_GT(b["albedo_psnr_min"].get<double>(), p["albedo_psnr_min"].get<double>() - 1.0) << t;
    }
    // A block map cut short: preview and verify refuse the atlas with status 9 naming the file, no picture.
    {
        const fs::path f = dir / "bc" / "normal_layers.ktx2";
        const auto n = fs::file_size(f);
        fs::resize_file(f, n / 2);
        Result bad = cli("preview '" + (dir / "bc").string() + "' -o '" + (dir / "cut.png").string() + "' --size 32x32 --quiet");
        EXPECT_EQ(bad.status, 9) << bad.output;
        EXPECT_NE(bad.output.find("normal_layers.ktx2"), std::string::npos) << bad.output;
        EXPECT_FALSE(fs::exists(dir / "cut.png"));
        bad = cli("verify '" + mesh + "' '" + (dir / "bc").string() + "' --views 2 --size 32x32 --quiet");
        EXPECT_EQ(bad.status, 9) << bad.output;
    }
    // Batch: the key is the flag's name.
    const std::string jobs = write("jobs.jsonl", "{\"input\": \"" + mesh + "\", \"output\": \"box\", \"resolution\": 32, \"textures\": \"bc\"}\n");
    r = cli("batch '" + jobs + "' -o '" + (dir / "farm").string() + "' --quiet");
    EXPECT_EQ(r.status, 0) << r.output;
    const nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "farm" / "box" / "manifest.json"));
    EXPECT_EQ(m["version"], 4);
    EXPECT_EQ(m["normal"]["compression"], "bc");
    EXPECT_EQ(m["settings"]["textures"], "bc");
}
