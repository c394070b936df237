#include "libbake/volume.h"

#include <algorithm>
#include <cmath>

namespace libbake {

namespace {

double maxDistance(const std::vector<glm::dvec3>& pts, const glm::dvec3& c, size_t* farthest = nullptr) {
    double best = 0.0;
    for (size_t i = 0; i < pts.size(); ++i) {
        double d = glm::length(pts[i] - c);
        if (d > best) {
            best = d;
            if (farthest) *farthest = i;
        }
    }
    return best;
}

}  // namespace

Sphere boundingSphere(const libtrace::Mesh& mesh) {
    std::vector<char> used(mesh.positions.size(), 0);
    for (const glm::uvec3& t : mesh.triangles)
        for (int k = 0; k < 3; ++k)
            if (t[k] < used.size()) used[t[k]] = 1;
    std::vector<glm::dvec3> pts;
    pts.reserve(mesh.positions.size());
    for (size_t i = 0; i < used.size(); ++i)
        if (used[i]) pts.push_back(mesh.positions[i]);
    if (pts.empty()) return {};

    glm::dvec3 lo(pts[0]), hi(pts[0]);
    for (const glm::dvec3& p : pts) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    Sphere box{(lo + hi) * 0.5, 0.0};
    box.radius = maxDistance(pts, box.center);

    // Badoiu-Clarkson: step towards the farthest point by 1/(i+1); converges to the minimal sphere.
    // Work relative to the box centre so large offsets do not eat precision.
    std::vector<glm::dvec3> rel(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) rel[i] = pts[i] - box.center;
    glm::dvec3 c(0.0);
    const int iterations = pts.size() > 200000 ? 60 : 200;
    for (int i = 1; i <= iterations; ++i) {
        size_t far = 0;
        maxDistance(rel, c, &far);
        c += (rel[far] - c) / double(i + 1);
    }
    Sphere bc{box.center + c, maxDistance(rel, c)};
    Sphere best = bc.radius < box.radius ? bc : box;
    // Guard the last ulp: every point must be strictly inside.
    best.radius *= 1.0 + 1e-9;
    return best;
}

Volume makeVolume(const Sphere& sphere, double padding) {
    Volume v;
    v.sphere = sphere;
    v.padding = padding;
    v.half_size = sphere.radius / (1.0 - 2.0 * padding);
    return v;
}

glm::ivec3 uvwAxes(Axis bake_axis) {
    switch (bake_axis) {
        case Axis::X:
            return {1, 2, 0};
        case Axis::Y:
            return {2, 0, 1};
        case Axis::Z:
        default:
            return {0, 1, 2};
    }
}

const char* axisName(int axis) {
    static const char* names[] = {"x", "y", "z"};
    return axis >= 0 && axis < 3 ? names[axis] : "?";
}

}  // namespace libbake
