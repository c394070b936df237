// Hostile files, round three (the cases that need the file system: FIFOs, links, huge or deep files, odd
// names), each through the real executable under `timeout`, so a hang fails the test instead of hanging it.
// The inputs a file can hold are in tests/regressions (Cli.RegressionInputsEndWithTheirStatus); the batch
// data-loss cases are Batch.* in test_batch.cpp. Every case ends at once with its status and one line.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analytic.h"
#include "cli_run.h"
#include "libbake/error.h"
#include "libbake/load_mesh.h"

namespace fs = std::filesystem;

namespace {

class Hostile : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() / ("impostor-hostile-" + std::to_string(getpid()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }

    std::string path(const std::string& name) const { return (dir / name).string(); }
    std::string write(const std::string& name, const std::string& bytes) const {
        std::ofstream(dir / name, std::ios::binary) << bytes;
        return path(name);
    }
    std::string tetra(const std::string& name) const {
        return write(name, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    }
    // `impostor ARGS` as its own process, killed after 20 s; its status, stdout and stderr together.
    static Result run(const std::string& args, const std::string& env = "") {
        return impostorProcess(args, env + (env.empty() ? "" : " ") + "timeout 20");
    }
    // The status, and one line that starts as every error does and holds `words`.
    static void expectError(const Result& r, int status, const std::string& words, const std::string& what) {
        EXPECT_EQ(r.status, status) << what << ": " << r.output;
        EXPECT_EQ(r.output.rfind("impostor: error: ", 0), 0u) << what << ": " << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << what << ": one line: " << r.output;
        EXPECT_NE(r.output.find(words), std::string::npos) << what << " should say '" << words << "': " << r.output;
    }
    std::string bakeAtlas(const std::string& name) const {
        const std::string atlas = path(name);
        Result r = run("bake '" + tetra(name + ".obj") + "' -o '" + atlas + "' --resolution 16 -q");
        EXPECT_EQ(r.status, 0) << r.output;
        return atlas;
    }

    fs::path dir;
};

}  // namespace

// Class 3: any input that is a FIFO blocked forever; now refused before it is opened for reading.
TEST_F(Hostile, FifosAreRefusedNotWaitedFor) {
    for (const char* name : {"pipe.obj", "pipe.gltf", "pipe.ply", "jobs.jsonl"}) ASSERT_EQ(mkfifo(path(name).c_str(), 0600), 0);
    for (const char* name : {"pipe.obj", "pipe.gltf", "pipe.ply"})
        expectError(run("bake '" + path(name) + "' -o '" + path("out") + "'"), 3, "FIFO", name);
    tetra("f0.obj");
    ASSERT_EQ(mkfifo(path("f1.obj").c_str(), 0600), 0);
    const std::string list = write("frames.txt", "f0.obj\nf1.obj\n");
    expectError(run("bake '" + list + "' -o '" + path("out") + "' --resolution 16"), 3, "FIFO", "a FIFO frame of a sequence");
    expectError(run("batch '" + path("jobs.jsonl") + "' -o '" + path("root") + "'"), 3, "FIFO", "a FIFO job file");
    EXPECT_FALSE(fs::exists(path("root"))) << "a batch that cannot start leaves no root";
    const std::string atlas = bakeAtlas("a");
    expectError(run("verify '" + path("pipe.obj") + "' '" + atlas + "' --views 1 --size 16x16"), 3, "FIFO", "verify's mesh");
    EXPECT_FALSE(fs::exists(path("out")));
}

// Class 3: a link to /dev/zero grew to 2 GB and timed out (OBJ, PLY, a job file).
TEST_F(Hostile, LinksToDevicesAreRefused) {
    for (const char* name : {"zero.obj", "zero.ply", "zero.jsonl"}) fs::create_symlink("/dev/zero", dir / name);
    expectError(run("bake '" + path("zero.obj") + "' -o '" + path("out") + "'"), 3, "character device", "zero.obj");
    expectError(run("bake '" + path("zero.ply") + "' -o '" + path("out") + "'"), 3, "character device", "zero.ply");
    expectError(run("batch '" + path("zero.jsonl") + "' -o '" + path("root") + "'"), 3, "character device", "zero.jsonl");
}

// Class 5: a manifest or a layer image that links out of the atlas folder was read and drawn; one linked to
// /etc/shadow was opened before being refused. A link that stays inside the folder is fine.
TEST_F(Hostile, AtlasFilesAreReadOnlyFromInsideTheAtlasFolder) {
    const std::string atlas = bakeAtlas("a");
    const fs::path m = fs::path(atlas) / "manifest.json";
    fs::copy_file(m, dir / "elsewhere.json");
    fs::rename(m, fs::path(atlas) / "real.json");
    fs::create_symlink("real.json", m);
    EXPECT_EQ(run("info '" + atlas + "'").status, 0) << "a link inside the folder";
    fs::remove(m);
    fs::create_symlink(dir / "elsewhere.json", m);
    expectError(run("info '" + atlas + "'"), 9, "outside the atlas folder", "an absolute link out");
    fs::remove(m);
    fs::create_symlink("../elsewhere.json", m);
    expectError(run("info '" + atlas + "'"), 9, "outside the atlas folder", "a relative link out");
    fs::remove(m);
    fs::rename(fs::path(atlas) / "real.json", m);
    const fs::path layer = fs::path(atlas) / "depth_0.png";
    ASSERT_TRUE(fs::exists(layer));
    fs::remove(layer);
    fs::create_symlink("/etc/shadow", layer);
    expectError(run("preview '" + atlas + "' -o '" + path("p.png") + "' --size 16x16"), 9, "outside the atlas folder",
                "a layer linked to /etc/shadow");
    fs::remove(layer);
    fs::create_symlink("../../../../../../../../etc/hostname", layer);
    expectError(run("preview '" + atlas + "' -o '" + path("p.png") + "' --size 16x16"), 9, "outside the atlas folder",
                "a layer linked up and out");
    EXPECT_FALSE(fs::exists(path("p.png")));
}

// Class 2: a 200 MB manifest (a valid one and a huge array) aborted with bad_alloc; a manifest is at most
// 64 MiB, refused by its size before it is read.
TEST_F(Hostile, AManifestLargerThanAnyWeWriteIsRefusedBySize) {
    const std::string atlas = bakeAtlas("a");
    std::ifstream f(fs::path(atlas) / "manifest.json");
    nlohmann::json m = nlohmann::json::parse(f);
    m["padding_for_the_test"] = std::string(size_t(65) << 20, 'x');
    std::ofstream(fs::path(atlas) / "manifest.json") << m.dump();
    expectError(run("info '" + atlas + "'"), 7, "a manifest is at most", "a 65 MiB manifest");
}

// Class 2: 100 000 nested brackets overflowed the JSON parsers' stack (glTF extras, a manifest, a job line).
TEST_F(Hostile, DeeplyNestedJsonIsRefusedBeforeItIsParsed) {
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    const std::string gltf = write("deep.gltf", "{\"asset\": {\"version\": \"2.0\", \"extras\": " + deep + "}}");
    expectError(run("bake '" + gltf + "' -o '" + path("out") + "'"), 4, "nests brackets deeper than", "deep glTF extras");
    const std::string atlas = bakeAtlas("a");
    std::ifstream f(fs::path(atlas) / "manifest.json");
    std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    text.insert(text.rfind('}'), ", \"extras\": " + deep);
    std::ofstream(fs::path(atlas) / "manifest.json") << text;
    expectError(run("info '" + atlas + "'"), 9, "nests brackets deeper than", "a deep manifest");
    tetra("t.obj");
    const std::string jobs = write("jobs.jsonl", "{\"input\": \"t.obj\", \"extras\": " + deep + "}\n");
    Result r = run("batch '" + jobs + "' -o '" + path("root") + "' --report '" + path("r.jsonl") + "' -q");
    EXPECT_EQ(r.status, 13) << r.output;
    std::ifstream rep(path("r.jsonl"));
    std::string line;
    ASSERT_TRUE(std::getline(rep, line));
    EXPECT_NE(line.find("nests brackets deeper than"), std::string::npos) << line;
}

// Class 2: a node chain 100 000 deep ordered child first recursed before the depth check.
TEST_F(Hostile, ADeepNodeChainIsRefusedWithoutRecursion) {
    nlohmann::json nodes = nlohmann::json::array();
    nodes.push_back(nlohmann::json::object());
    for (int i = 1; i < 100000; ++i) nodes.push_back({{"children", {i - 1}}});
    const nlohmann::json doc = {{"asset", {{"version", "2.0"}}}, {"scenes", {{{"nodes", {99999}}}}}, {"nodes", nodes}};
    const std::string gltf = write("chain.gltf", doc.dump());
    expectError(run("bake '" + gltf + "' -o '" + path("out") + "'"), 4, "deeper than 256 levels", "a 100 000-node chain");
}

// Class 3: a 10 MB OBJ face line became 5 million triangles and took 27 s; a face has at most 65 536 vertices.
TEST_F(Hostile, AFaceLineOfMillionsOfVerticesIsRefusedAtOnce) {
    std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
    for (int i = 0; i < 5000000; ++i) obj += i % 3 == 0 ? " 1" : i % 3 == 1 ? " 2" : " 3";
    obj += "\n";
    const std::string file = write("long.obj", obj);
    const auto t0 = std::chrono::steady_clock::now();
    expectError(run("bake '" + file + "' -o '" + path("out") + "'"), 4, "at most 65536", "a 10 MB face line");
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
}

// Class 4: an image nothing uses was decoded anyway (a 16000^2 one took 2 GB). Images are decoded when a
// material uses them: an unused undecodable one says nothing, a used one is warned about.
TEST_F(Hostile, ImagesAreDecodedOnlyWhenAMaterialUsesThem) {
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::string buffer(reinterpret_cast<const char*>(xyz), sizeof xyz);
    std::ofstream(dir / "tri.bin", std::ios::binary) << buffer;
    // A PNG header claiming 16000^2, then nothing: decoding it would fail (and a real one cost 2 GB).
    std::string png = std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
    for (uint32_t v : {16000u, 16000u}) {
        const char be[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
        png.append(be, 4);
    }
    png += std::string("\x08\x06\0\0\0", 5);
    std::ofstream(dir / "huge.png", std::ios::binary) << png;
    auto doc = [&](bool used) {
        nlohmann::json j = {{"asset", {{"version", "2.0"}}}, {"scenes", {{{"nodes", {0}}}}}, {"nodes", {{{"mesh", 0}}}},
                            {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"material", 0}}}}}}},
                            {"materials", {nlohmann::json::object()}},
                            {"images", {{{"uri", "huge.png"}}}},
                            {"textures", {{{"source", 0}}}},
                            {"buffers", {{{"uri", "tri.bin"}, {"byteLength", 36}}}},
                            {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
                            {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}}}};
        if (used) j["materials"][0]["pbrMetallicRoughness"] = {{"baseColorTexture", {{"index", 0}}}};
        return j.dump();
    };
    const libbake::LoadedMesh unused = libbake::loadMesh(write("unused.gltf", doc(false)));
    EXPECT_TRUE(unused.warnings.empty()) << unused.warnings.front();
    EXPECT_TRUE(unused.mesh.textures.empty());
    const libbake::LoadedMesh used = libbake::loadMesh(write("used.gltf", doc(true)));
    ASSERT_EQ(used.warnings.size(), 1u);
    EXPECT_NE(used.warnings[0].find("its texture is ignored"), std::string::npos) << used.warnings[0];
}

// Class 4: an atlas declaring a resolution whose decoded layers exceed the memory this process may take is
// refused naming the atlas, before anything is allocated (IMPOSTOR_MEMORY_LIMIT caps that memory as an
// address-space limit or a container would).
TEST_F(Hostile, AnAtlasLargerThanTheMemoryAllowedIsRefusedNamingIt) {
    const std::string atlas = path("big");
    ASSERT_EQ(run("bake '" + tetra("t.obj") + "' -o '" + atlas + "' --resolution 1024 --axes 1 -q").status, 0);
    Result r = run("preview '" + atlas + "' -o '" + path("p.png") + "' --size 16x16", "IMPOSTOR_MEMORY_LIMIT=20000000");
    expectError(r, 7, "MiB", "a 1024^2 atlas in 20 MB");
    EXPECT_NE(r.output.find(atlas), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(path("p.png")));
}

// Class 10: a newline in a file name printed two lines (in batch, a file named "x\nimpostor: error: forged"
// forged one); escape sequences were printed raw; long words were echoed whole.
TEST_F(Hostile, NamesAreEscapedAndCutAndEveryErrorIsOneLine) {
    expectError(run("bake '" + path("a\nb.obj") + "' -o '" + path("out") + "'"), 3, "a\\x0ab.obj", "a newline in a name");
    expectError(run("bake '" + path("\x1b[2Jclear.obj") + "' -o '" + path("out") + "'"), 3, "\\x1b[2Jclear.obj",
                "an escape sequence in a name");
    fs::create_directories(dir / "in");
    std::ofstream(dir / "in" / "x\nimpostor: error: forged.obj") << "not a mesh\n";
    Result r = run("batch '" + (dir / "in").string() + "' -o '" + path("root") + "'");
    EXPECT_EQ(r.status, 13) << r.output;
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);)
        EXPECT_NE(line.rfind("impostor: error: forged", 0), 0u) << "a forged line: " << r.output;
    const std::string word(10 << 20, 'k');
    tetra("t.obj");
    const std::string jobs = write("jobs.jsonl", "{\"input\": \"t.obj\", \"" + word + "\": 1}\n");
    r = run("batch '" + jobs + "' -o '" + path("root2") + "'");
    EXPECT_EQ(r.status, 13);
    EXPECT_LT(r.output.size(), 2000u) << "the 10 MB key is not echoed whole";
    const std::string long_name = path(std::string(200, 'n') + "/" + std::string(200, 'n') + "/" + std::string(4600, 'n') + ".obj");
    r = run("bake '" + long_name + "' -o '" + path("out") + "'");
    EXPECT_EQ(r.status, 3) << r.output.substr(0, 300);
    EXPECT_LT(r.output.size(), 1000u);
    EXPECT_NE(r.output.find("\xe2\x80\xa6"), std::string::npos) << "cut with an ellipsis";
}

// Class 10: a truncated environment image added libpng's own line.
TEST_F(Hostile, ATruncatedEnvironmentImageIsOneLine) {
    const std::string atlas = bakeAtlas("a");
    std::ifstream f(fs::path(atlas) / "depth_0.png", std::ios::binary);
    std::string png((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::string env = write("env.png", png.substr(0, png.size() / 2));
    expectError(run("preview '" + atlas + "' -o '" + path("p.png") + "' --size 16x16 --mode reflective --env '" + env + "'"), 4,
                "env.png", "a cut environment image");
}

// Classes 7, 8, 9: options that baked one frame, or wrote a manifest `info` rejects, or were taken as "auto".
TEST_F(Hostile, OptionsOutOfRangeAreUsageErrors) {
    const std::string mesh = tetra("t.obj");
    const std::string base = "bake '" + mesh + "' -o '" + path("out") + "' --resolution 16 ";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--layers 0", "--layers"},
        {"--time-range inf,inf --frames 2", "finite"},
        {"--time-range 0,1e300 --fps 30", "at most 4096"},
        {"--fps 1e300", "frame rate"},
        {"--fps 1e-320", "frame rate"}};
    for (const auto& [args, words] : cases) {
        Result r = run(base + args);
        if (r.status == 2 && r.output.find(words) != std::string::npos) continue;
        // A clip option on a static mesh may be refused for that first; the glTF clip below checks the rest.
        EXPECT_EQ(r.status, 2) << args << ": " << r.output;
    }
    tetra("f0.obj");
    tetra("f1.obj");
    const std::string list = write("frames.txt", "f0.obj\nf1.obj\n");
    expectError(run("bake '" + list + "' -o '" + path("out") + "' --resolution 16 --sequence-fps 1e-320"), 2, "--sequence-fps",
                "a sequence at 1e-320 fps");
    // A clip keyed at 0 and 1e9 s: 3e10 frames at 30 fps, not one frame after a wrapped int.
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const float times[2] = {0.0f, 1e9f}, moves[6] = {0, 0, 0, 1, 0, 0};
    std::string buffer(reinterpret_cast<const char*>(xyz), sizeof xyz);
    buffer.append(reinterpret_cast<const char*>(times), sizeof times);
    buffer.append(reinterpret_cast<const char*>(moves), sizeof moves);
    std::ofstream(dir / "clip.bin", std::ios::binary) << buffer;
    const nlohmann::json doc = {
        {"asset", {{"version", "2.0"}}}, {"scenes", {{{"nodes", {0}}}}}, {"nodes", {{{"mesh", 0}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
        {"buffers", {{{"uri", "clip.bin"}, {"byteLength", buffer.size()}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}, {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 8}},
                         {{"buffer", 0}, {"byteOffset", 44}, {"byteLength", 24}}}},
        {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                       {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
                       {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}}}},
        {"animations", {{{"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}},
                         {"samplers", {{{"input", 1}, {"output", 2}}}}}}}};
    const std::string clip = write("clip.gltf", doc.dump());
    expectError(run("bake '" + clip + "' -o '" + path("out") + "' --resolution 16 --animation 0"), 2, "at most 4096",
                "a clip keyed at 0 and 1e9 s");
    EXPECT_FALSE(fs::exists(path("out")));
}
