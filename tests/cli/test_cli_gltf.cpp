// glTF details and warnings through the command line and the library: strips, fans, mirrors and texture
// transforms, inside-out meshes, the translucent mode's optics, float32 positions far out, a cut PNG.
#include "cli_fixture.h"
#include "libbake/load_mesh.h"
#include "analytic.h"

// ---- glTF reading details, through the library ----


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
        // Closed and consistent: the topology's verdict, with the volume, not the rule on rays.
        EXPECT_EQ(r.output.find("encloses a negative volume (-8)") != std::string::npos, flip) << r.output;
        EXPECT_EQ(r.output.find("looks inside out"), std::string::npos) << r.output;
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
    // The cube and a reversed one beside it: one piece inside out, which the bake turns right (by topology,
    // the default) or leaves as it is with a hint (by rays); info says how many triangles were turned.
    std::string pair;
    for (size_t k = 0; k < 2; ++k)
        for (const auto& p : (k ? copy : both).positions)
            pair += "v " + std::to_string(p.x + 3.0 * double(k)) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
    for (size_t k = 0; k < 2; ++k)
        for (const auto& t : (k ? copy : both).triangles)
            pair += "f " + std::to_string(t.x + 1 + k * n) + " " + std::to_string(t.y + 1 + k * n) + " " +
                    std::to_string(t.z + 1 + k * n) + "\n";
    const std::string pair_in = write("pair.obj", pair);
    r = cli("bake '" + pair_in + "' -o '" + (dir / "d").string() + "' --resolution 32");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("1 closed piece is inside out (a negative volume inside no other piece): baked as if "
                            "wound the right way round"), std::string::npos) << r.output;
    r = cli("info '" + (dir / "d").string() + "'");
    EXPECT_NE(r.output.find(std::to_string(copy.triangles.size()) + " in inside-out pieces turned right"),
              std::string::npos) << r.output;
    r = cli("bake '" + pair_in + "' -o '" + (dir / "e").string() + "' --resolution 32 --open-surfaces rays");
    EXPECT_NE(r.output.find("reverse their winding for a solid bake"), std::string::npos) << r.output;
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

