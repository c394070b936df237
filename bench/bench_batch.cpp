// Asset libraries: what a batch saves, and where a single bake's time goes, in one run.
//
// 1. PNG compression: one atlas written at each zlib level (write seconds against bytes).
// 2. 100 small generated assets baked as 100 `impostor bake` processes against one `impostor batch`.
// 3. An 81,920-triangle generated scan (OBJ) at 1024^2: the single command, the same bake inside a batch
//    (its load + bake + write), and raw Embree on the same rays (load + BVH + one first-hit packet pass).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "libbake/batch.h"
#include "raw_embree.h"

namespace fs = std::filesystem;
using bench::Clock;
using bench::seconds;

namespace {

void writeObj(const libtrace::Mesh& m, const fs::path& path) {
    std::ofstream f(path);
    f.precision(9);
    for (const auto& p : m.positions) f << "v " << p.x << " " << p.y << " " << p.z << "\n";
    for (const auto& t : m.triangles) f << "f " << t.x + 1 << " " << t.y + 1 << " " << t.z + 1 << "\n";
}

double timedCommand(const std::string& cmd) {
    const auto t0 = Clock::now();
    if (std::system((cmd + " > /dev/null 2>&1").c_str()) != 0) std::fprintf(stderr, "failed: %s\n", cmd.c_str());
    return seconds(t0);
}

void compressionTable(const std::string& mesh, const fs::path& dir) {
    std::printf("\nPNG compression, %s at 1024^2 (write only, every image encoded in parallel):\n\n", mesh.c_str());
    std::printf("| --compression | zlib level | write s | atlas bytes | bytes vs level 6 |\n|---|---|---|---|---|\n");
    double default_bytes = 0.0;
    for (const auto& [name, level] :
         {std::pair<const char*, int>{"default", 6}, {"fast (the default)", 1}, {"(level 3)", 3}, {"small", 9}}) {
        libbake::BakeJob job;
        job.input = mesh;
        job.output = (dir / ("compression-" + std::to_string(level))).string();
        job.settings.resolution = 1024;
        job.settings.png_compression = level;
        job.settings.reproducible = true;
        libbake::bakeToAtlas(job);  // warm
        const libbake::BakeOutcome o = libbake::bakeToAtlas(job);
        if (level == 6) default_bytes = double(o.bytes);
        std::printf("| %s | %d | %.3f | %llu | %.2f |\n", name, level, o.write_seconds, (unsigned long long)o.bytes,
                    double(o.bytes) / default_bytes);
    }
}

void processesAgainstBatch(const fs::path& dir) {
    const fs::path in = dir / "small";
    fs::create_directories(in);
    for (int k = 0; k < 100; ++k) {
        libtrace::Mesh m = bench::asteroid(2);  // 320 triangles, a different lump each
        for (auto& p : m.positions) p *= 1.0 + 0.3 * std::sin(0.7 * k + 3.0 * p.x);
        writeObj(m, in / ("rock_" + std::to_string(k) + ".obj"));
    }
    std::string each = "set -e; for f in " + in.string() + "/*.obj; do " IMPOSTOR_EXE " bake \"$f\" -o " +
                       (dir / "each").string() + "/$(basename \"$f\" .obj) --resolution 128 --quiet; done";
    const double processes = timedCommand("bash -c '" + each + "'");
    const double batch = timedCommand(std::string(IMPOSTOR_EXE) + " batch " + in.string() + " -o " +
                                      (dir / "batch").string() + " --resolution 128 --quiet");
    std::printf("\n100 small assets (320 triangles, 128^2): 100 processes %.2f s (%.3f s each), one batch %.2f s "
                "(%.3f s each): %.1fx faster\n",
                processes, processes / 100, batch, batch / 100, processes / batch);
}

void scanAgainstRaw(const fs::path& dir) {
    const fs::path scan = dir / "scan.obj";
    writeObj(bench::asteroid(6), scan);
    const std::string out = (dir / "scan-single").string();
    timedCommand(std::string(IMPOSTOR_EXE) + " bake " + scan.string() + " -o " + out + " --resolution 1024 --quiet");
    const double single = timedCommand(std::string(IMPOSTOR_EXE) + " bake " + scan.string() + " -o " + out +
                                       " --resolution 1024 --quiet");
    libbake::BatchEntry e;
    e.input = scan.string();
    e.output = "scan";
    e.options = nlohmann::json::object();
    libbake::BatchOptions bo;
    bo.out_root = (dir / "scan-batch").string();
    bo.force = true;
    bo.defaults.settings.resolution = 1024;
    bo.defaults.settings.reproducible = true;
    libbake::runBatch({e}, bo, {});  // warm: the process's set-up is paid once per batch
    const libbake::BatchRecord r = libbake::runBatch({e}, bo, {}).front();
    bo.defaults.settings.png_compression = 6;
    const libbake::BatchRecord r6 = libbake::runBatch({e}, bo, {}).front();
    // Raw Embree: load the same file, build, one first-hit pass over the same rays.
    const auto t0 = Clock::now();
    const libbake::LoadedMesh lm = libbake::loadMesh(scan.string());
    const double load = seconds(t0);
    const libbake::Volume vol = libbake::makeVolume(libbake::boundingSphere(lm.mesh), 2.0 / 1024);
    uint64_t hits = 0;
    double build = 0.0;
    const double trace = bench::rawSeconds(lm.mesh, vol, 1024, false, hits, &build);
    const double raw = load + build + trace;
    std::printf("\n%zu-triangle scan (OBJ) at 1024^2:\n\n| run | seconds | vs raw Embree |\n|---|---|---|\n",
                lm.mesh.triangleCount());
    std::printf("| raw Embree: load %.3f + BVH %.3f + first-hit pass %.3f | %.3f | 1.00 |\n", load, build, trace, raw);
    std::printf("| one asset inside a batch, load + bake (%.3f + %.3f) | %.3f | %.2f |\n", r.load_seconds, r.bake_seconds,
                r.load_seconds + r.bake_seconds, (r.load_seconds + r.bake_seconds) / raw);
    std::printf("| one asset inside a batch with its writes, --compression fast: + write %.3f | %.3f | %.2f |\n",
                r.write_seconds, r.seconds, r.seconds / raw);
    std::printf("| the same, --compression default (zlib level 6): + write %.3f | %.3f | %.2f |\n", r6.write_seconds,
                r6.seconds, r6.seconds / raw);
    std::printf("| `impostor bake` as a command (process start-up included) | %.3f | %.2f |\n", single, single / raw);
}

}  // namespace

int main(int argc, char** argv) {
    const fs::path dir = fs::temp_directory_path() / ("impostor-bench-batch-" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::printf("bench_batch (%s)\n", IMPOSTOR_EXE);
    const std::string helmet = std::string(IMPOSTOR_MODELS_DIR) + "/FlightHelmet/FlightHelmet.gltf";
    const std::string mesh = argc > 1 ? argv[1] : fs::exists(helmet) ? helmet : std::string(IMPOSTOR_SOURCE_DIR) + "/examples/duck/Duck.glb";
    compressionTable(mesh, dir);
    processesAgainstBatch(dir);
    scanAgainstRaw(dir);
    fs::remove_all(dir);
    return 0;
}
