// Raw Embree over the bake's texel rays (the limit benchmarks compare with) and the generated asteroid.
#pragma once

#include <embree3/rtcore.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include "analytic.h"
#include "libbake/volume.h"

namespace bench {

using Clock = std::chrono::steady_clock;

inline double seconds(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct CountContext {
    RTCIntersectContext ctx;  // first: Embree hands the filter a pointer to it
    uint64_t count = 0;
};

// Counts every candidate and rejects it: the cheapest possible all-hits traversal.
inline void countFilter(const RTCFilterFunctionNArguments* args) {
    auto* cc = reinterpret_cast<CountContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i)
        if (args->valid[i] == -1) {
            ++cc->count;
            args->valid[i] = 0;
        }
}

// Raw Embree: same vertices in the same texture-cube frame, rays along the bake axis. `all_hits`: a
// context filter that counts and rejects every candidate (all crossings, nothing recorded).
// `build`, when given, receives the seconds from the device's creation to the committed BVH.
inline double rawSeconds(const libtrace::Mesh& mesh, const libbake::Volume& vol, int res, bool all_hits,
                         uint64_t& hits, double* build = nullptr) {
    const auto b0 = Clock::now();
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
    if (build) *build = seconds(b0);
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

// A lumpy sphere ("asteroid"): icosphere with radial noise, `levels` subdivisions.
inline libtrace::Mesh asteroid(int levels) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, levels);
    for (auto& p : m.positions) {
        double n = 0.12 * std::sin(5.0 * p.x + 1.3) * std::sin(4.0 * p.y + 0.7) * std::sin(6.0 * p.z + 2.1) +
                   0.05 * std::sin(17.0 * p.x) * std::sin(13.0 * p.y);
        p *= 1.0 + n;
    }
    m.normals.clear();
    return m;
}

}  // namespace bench
