// Frames baked per second, BVH refit against rebuild, measured in one run: the shared Fox (576 triangles,
// glTF skin) and a ~100k-triangle tube skinned here with two bones (no shared model is that large).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>

#include "libbake/bake.h"
#include "libbake/frames.h"

namespace {

// A closed tube along y from 0 to 2 (radius 0.25), `rings` x `sides` quads plus caps.
libtrace::Mesh tube(int rings, int sides) {
    libtrace::Mesh m;
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j < sides; ++j) {
            double a = 2.0 * M_PI * j / sides, y = 2.0 * i / rings;
            m.positions.push_back({0.25 * std::cos(a), y, 0.25 * std::sin(a)});
            m.normals.push_back(glm::vec3(std::cos(a), 0.0, std::sin(a)));
        }
    auto id = [&](int i, int j) { return uint32_t(i * sides + (j + sides) % sides); };
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < sides; ++j) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    const uint32_t bottom = uint32_t(m.positions.size()), top = bottom + 1;
    m.positions.push_back({0, 0, 0});
    m.positions.push_back({0, 2, 0});
    m.normals.push_back({0, -1, 0});
    m.normals.push_back({0, 1, 0});
    for (int j = 0; j < sides; ++j) {
        m.triangles.push_back({bottom, id(0, j + 1), id(0, j)});
        m.triangles.push_back({top, id(rings, j), id(rings, j + 1)});
    }
    return m;
}

struct Row {
    double seconds = 0.0, bvh = 0.0;
};

Row run(const libtrace::Mesh& first, int frames, const std::function<void(int, libtrace::Mesh&)>& pose,
        int res, bool refit) {
    libbake::BakeSettings s;
    s.resolution = res;
    s.axis = 2;
    s.refit = refit;
    std::vector<double> times(static_cast<size_t>(frames));
    for (int k = 0; k < frames; ++k) times[size_t(k)] = k / 30.0;
    const auto t0 = std::chrono::steady_clock::now();
    libbake::BakeResult r = libbake::bakeFrames(first, frames, pose, times, s);
    Row row;
    row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    row.bvh = r.times.bvh_update_seconds;
    return row;
}

void report(const char* name, size_t triangles, int frames, int res, const Row& refit, const Row& rebuild) {
    std::printf("| %s | %zu | %d | %d^2 | %.1f | %.2f | %.1f | %.2f | %.1f |\n", name, triangles, frames, res,
                frames / refit.seconds, 1e3 * refit.bvh / (frames - 1), frames / rebuild.seconds,
                1e3 * rebuild.bvh / (frames - 1), rebuild.bvh / std::max(refit.bvh, 1e-9));
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    const int res = argc > 1 ? std::atoi(argv[1]) : 256;
    std::printf(
        "bench_frames: frames baked per second (whole bake: union volume, pose, BVH update, trace, "
        "fill)\n\n");
    std::printf(
        "| mesh | triangles | frames | tile | frames/s (refit) | BVH update ms/frame (refit) | frames/s "
        "(rebuild) | "
        "BVH update ms/frame (rebuild) | rebuild / refit BVH time "
        "|\n|---|---|---|---|---|---|---|---|---|\n");
    const std::string fox = std::string(IMPOSTOR_MODELS_DIR) + "/Fox.glb";
    if (std::filesystem::exists(fox)) {
        libbake::FrameRequest rq;
        rq.animation = "Walk";
        rq.frames = 16;
        libbake::FrameSet set = libbake::openGltfAnimation(fox, rq);
        report("Fox (Walk)", set.first.mesh.triangleCount(), 16, res,
               run(set.first.mesh, 16, set.pose, res, true), run(set.first.mesh, 16, set.pose, res, false));
    }
    // Two-bone linear blend skinning of a tube: the upper half bends about the middle joint.
    const libtrace::Mesh base = tube(250, 200);
    std::vector<float> weight(base.positions.size());
    for (size_t v = 0; v < base.positions.size(); ++v)
        weight[v] = float(glm::clamp((base.positions[v].y - 0.8) / 0.4, 0.0, 1.0));
    auto skin = [&](int k, libtrace::Mesh& m) {
        const double angle = 0.9 * std::sin(k * 0.4);
        const glm::dmat4 bend = glm::translate(glm::dmat4(1.0), glm::dvec3(0, 1, 0)) *
                                glm::rotate(glm::dmat4(1.0), angle, glm::dvec3(0, 0, 1)) *
                                glm::translate(glm::dmat4(1.0), glm::dvec3(0, -1, 0));
        for (size_t v = 0; v < m.positions.size(); ++v) {
            const double w = weight[v];
            const glm::dvec4 p(base.positions[v], 1.0);
            m.positions[v] = glm::dvec3(p * (1.0 - w) + (bend * p) * w);
            m.normals[v] = glm::vec3(glm::normalize(glm::dvec3(base.normals[v]) * (1.0 - w) +
                                                    glm::dmat3(bend) * glm::dvec3(base.normals[v]) * w));
        }
    };
    report("tube, 2-bone skin", base.triangleCount(), 16, res, run(base, 16, skin, res, true),
           run(base, 16, skin, res, false));
    return 0;
}
