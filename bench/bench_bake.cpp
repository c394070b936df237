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
#include "libbake/bake.h"
#include "libbake/load_mesh.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct CountContext {
    RTCIntersectContext ctx;  // first: Embree hands the filter a pointer to it
    uint64_t count = 0;
};

// Counts every candidate and rejects it: the cheapest possible all-hits traversal.
void countFilter(const RTCFilterFunctionNArguments* args) {
    auto* cc = reinterpret_cast<CountContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i)
        if (args->valid[i] == -1) {
            ++cc->count;
            args->valid[i] = 0;
        }
}

// Raw Embree: same vertices in the same texture-cube frame, rays along the bake axis. `all_hits`: a
// context filter that counts and rejects every candidate (all crossings, nothing recorded).
double rawSeconds(const libtrace::Mesh& mesh, const libbake::Volume& vol, int res, bool all_hits,
                  uint64_t& hits) {
    RTCDevice dev = rtcNewDevice(nullptr);
    RTCScene scene = rtcNewScene(dev);
    if (all_hits) rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, mesh.positions.size()));
    auto* ib = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, mesh.triangles.size()));
    const libtrace::Placement pl = vol.placement();
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        glm::vec3 p(pl.toLocal(mesh.positions[i]));
        vb[3 * i] = p.x, vb[3 * i + 1] = p.y, vb[3 * i + 2] = p.z;
    }
    for (size_t i = 0; i < mesh.triangles.size(); ++i)
        ib[3 * i] = mesh.triangles[i].x, ib[3 * i + 1] = mesh.triangles[i].y,
               ib[3 * i + 2] = mesh.triangles[i].z;
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    const glm::ivec3 uvw = libbake::uvwAxes(vol.axis);
    std::atomic<uint64_t> total{0};
    const auto t0 = Clock::now();
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, res / 4, 8, 0, res / 4, 8), [&](const tbb::blocked_range2d<int>& r) {
            uint64_t local = 0;
            CountContext cc;
            RTCIntersectContext& ctx = cc.ctx;
            rtcInitIntersectContext(&ctx);
            ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
            if (all_hits) ctx.filter = countFilter;
            for (int by = r.rows().begin(); by < r.rows().end(); ++by)
                for (int bx = r.cols().begin(); bx < r.cols().end(); ++bx) {
                    alignas(64) RTCRayHit16 rh;
                    alignas(64) int valid[16];
                    for (int k = 0; k < 16; ++k) {
                        const int x = bx * 4 + (k & 3), y = by * 4 + (k >> 2);
                        float o[3] = {0, 0, 0}, d[3] = {0, 0, 0};
                        o[uvw.x] = (float(x) + 0.5f) / float(res);
                        o[uvw.y] = (float(y) + 0.5f) / float(res);
                        d[uvw.z] = 1.0f;
                        rh.ray.org_x[k] = o[0], rh.ray.org_y[k] = o[1], rh.ray.org_z[k] = o[2];
                        rh.ray.dir_x[k] = d[0], rh.ray.dir_y[k] = d[1], rh.ray.dir_z[k] = d[2];
                        rh.ray.tnear[k] = 0.0f, rh.ray.tfar[k] = 1.0f, rh.ray.time[k] = 0.0f;
                        rh.ray.mask[k] = 0xFFFFFFFFu, rh.ray.id[k] = unsigned(k), rh.ray.flags[k] = 0;
                        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
                        valid[k] = -1;
                    }
                    rtcIntersect16(valid, scene, &ctx, &rh);
                    for (int k = 0; k < 16; ++k) local += rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
                }
            total += all_hits ? cc.count : local;
        });
    const double s = seconds(t0);
    hits = total;
    rtcReleaseScene(scene);
    rtcReleaseDevice(dev);
    return s;
}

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
    const double bake_rate = rays / r.stats.trace_seconds, raw_rate = rays / raw, all_rate = rays / raw_all;
    std::printf("| %s | %zu | %d^2 | %d | %.2f | %.2f | %.3f | %.3f | %.2f | %.2f | %.2f | %.2f |\n",
                name.c_str(), mesh.triangleCount(), res, r.stack().layers, double(r.stats.hits) / rays,
                bake_rate / 1e6, r.stats.trace_seconds, bake_total, raw_rate / 1e6, all_rate / 1e6,
                bake_rate / raw_rate, bake_rate / all_rate);
    std::fprintf(stderr,
                 "  %s phases: volume %.3f s, bvh %.3f s, axis probe %.3f s, trace %.3f s, fill %.3f s\n",
                 name.c_str(), r.stats.volume_seconds, r.stats.bvh_seconds, r.stats.probe_seconds,
                 r.stats.trace_seconds, r.stats.fill_seconds);
    std::fflush(stdout);
}

// A lumpy sphere ("asteroid"): icosphere with radial noise, `levels` subdivisions.
libtrace::Mesh asteroid(int levels) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, levels);
    for (auto& p : m.positions) {
        double n = 0.12 * std::sin(5.0 * p.x + 1.3) * std::sin(4.0 * p.y + 0.7) * std::sin(6.0 * p.z + 2.1) +
                   0.05 * std::sin(17.0 * p.x) * std::sin(13.0 * p.y);
        p *= 1.0 + n;
    }
    m.normals.clear();
    return m;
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
