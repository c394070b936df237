// Bake throughput against raw Embree on the same machine, in one run.
//
// For each mesh: the bake's trace (every crossing per texel ray, intervals, surface data) at 1024^2, and a
// raw Embree first-hit pass over exactly the same rays with best practice (16-ray packets of 4x4 texels,
// TBB over tiles, no filter callbacks). Prints rays per second of both and their ratio.
#include <embree3/rtcore.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "analytic.h"
#include "raw_embree.h"
#include "libbake/bake.h"
#include "libbake/load_mesh.h"

namespace {

using bench::asteroid;
using bench::Clock;
using bench::rawSeconds;
using bench::seconds;

void run(const std::string& name, const libtrace::Mesh& mesh, int res) {
    libbake::BakeSettings s;
    s.resolution = res;
    s.axis = 2;
    s.max_layers = 8;
    // Warm up (page in, TBB threads), then measure.
    libbake::BakeSettings warm = s;
    warm.resolution = 64;
    libbake::bake(mesh, warm);
    const auto t0 = Clock::now();
    libbake::BakeResult r = libbake::bake(mesh, s);
    const double bake_total = seconds(t0);
    uint64_t raw_hits = 0, all_hits = 0;
    rawSeconds(mesh, r.volume, 64, false, raw_hits);  // warm-up
    const double raw = rawSeconds(mesh, r.volume, res, false, raw_hits);
    const double raw_all = rawSeconds(mesh, r.volume, res, true, all_hits);
    const double rays = double(res) * double(res);
    const double bake_rate = rays / r.primary().stats.trace_seconds, raw_rate = rays / raw, all_rate = rays / raw_all;
    std::printf("| %s | %zu | %d^2 | %d | %.2f | %.2f | %.3f | %.3f | %.2f | %.2f | %.2f | %.2f |\n",
                name.c_str(), mesh.triangleCount(), res, r.stack().layers, double(r.primary().stats.hits) / rays,
                bake_rate / 1e6, r.primary().stats.trace_seconds, bake_total, raw_rate / 1e6, all_rate / 1e6,
                bake_rate / raw_rate, bake_rate / all_rate);
    std::fprintf(stderr,
                 "  %s phases: volume %.3f s, bvh %.3f s, axis probe %.3f s, trace %.3f s, fill %.3f s\n",
                 name.c_str(), r.times.volume_seconds, r.times.bvh_seconds, r.times.probe_seconds,
                 r.primary().stats.trace_seconds, r.times.fill_seconds);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    const int res = argc > 1 ? std::atoi(argv[1]) : 1024;
    const std::string only = argc > 2 ? argv[2] : "";
    std::printf(
        "bench_bake: %d^2 texel rays, %u hardware threads; Mrays/s = million texel rays per second\n\n", res,
        std::thread::hardware_concurrency());
    std::printf(
        "| mesh | triangles | rays | layers | crossings/ray | bake trace Mrays/s | trace s | whole bake s | "
        "raw Embree first hit Mrays/s | raw Embree all hits Mrays/s | bake / raw first hit | bake / raw all "
        "hits |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    auto want = [&](const char* n) { return only.empty() || std::string(n).find(only) != std::string::npos; };
    if (want("asteroid")) run("asteroid (generated)", asteroid(6), res);  // 81,920 triangles
    if (want("torus"))
        run("torus (generated)", analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 1000, 500), res);  // 1,000,000
    const std::string helmet = std::string(IMPOSTOR_MODELS_DIR) + "/FlightHelmet/FlightHelmet.gltf";
    if (want("FlightHelmet") && std::filesystem::exists(helmet))
        run("FlightHelmet", libbake::loadMesh(helmet).mesh, res);
    const std::string bunny = std::string(IMPOSTOR_MODELS_DIR) + "/bun_zipper.ply";
    if (want("bun_zipper") && std::filesystem::exists(bunny))
        run("bun_zipper", libbake::loadMesh(bunny).mesh, res);
    return 0;
}
