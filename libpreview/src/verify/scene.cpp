#include "libpreview/scene.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <random>

#include "libbake/error.h"

namespace libpreview {

libtrace::Camera CameraRig::camera(const libbake::ViewDirection& view, const glm::dvec3& centre,
                                   double radius) const {
    libtrace::Camera c = libtrace::Camera::orbit(centre, view.azimuth_deg, view.elevation_deg, distance * radius);
    if (has_eye) {
        c.eye = eye;
        c.target = has_target ? target : centre;
        const double d = glm::length(c.target - c.eye);
        if (d == 0.0) throw libbake::Error(libbake::ErrorCode::Usage, "", "the eye and the target must differ");
        c.near_plane = std::max(1e-6 * d, std::max(d - 4.0 * radius, d * 1e-3) * 0.5);
        c.far_plane = d + 4.0 * radius;
    } else if (has_target) {
        c.target = target;
    }
    c.up = up;
    c.fov_deg = fov_deg;
    c.ortho = ortho;
    c.ortho_height = 2.0 * radius * 1.05;
    c.width = width;
    c.height = height;
    return c;
}

std::vector<Instance> scatterInstances(int n, unsigned seed, const glm::dvec3& centre, double radius,
                                       double& extent) {
    std::vector<Instance> out;
    if (n <= 1) {
        out.push_back({glm::dmat4(1.0)});
        extent = radius;
        return out;
    }
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int side = int(std::ceil(std::sqrt(double(n))));
    const double spacing = kScatterSpacing * radius;
    for (int i = 0; i < n; ++i) {
        glm::dvec3 p((i % side - (side - 1) * 0.5) * spacing, 0.0, (i / side - (side - 1) * 0.5) * spacing);
        p += glm::dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * (0.4 * radius);
        // Uniform random rotation (Shoemake).
        const double a = u(rng), b = u(rng) * 2.0 * M_PI, c = u(rng) * 2.0 * M_PI;
        const glm::dquat q(std::sqrt(a) * std::cos(c), std::sqrt(1 - a) * std::sin(b), std::sqrt(1 - a) * std::cos(b),
                           std::sqrt(a) * std::sin(c));
        const double s = 0.7 + 0.6 * u(rng);
        const glm::dmat4 m = glm::translate(glm::dmat4(1.0), p) * glm::mat4_cast(q) *
                             glm::scale(glm::dmat4(1.0), glm::dvec3(s)) * glm::translate(glm::dmat4(1.0), -centre);
        out.push_back({m, 0});
    }
    extent = std::sqrt(2.0) * side * spacing * 0.5 + 1.3 * radius;
    return out;
}

std::vector<Instance> ringInstances(int n, unsigned seed, const glm::dvec3& centre, double radius, double& extent) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> spread(0.0, 1.5 * radius);
    const double inner = kRingInner * radius, outer = kRingOuter * radius;
    std::vector<Instance> out;
    out.reserve(size_t(std::max(0, n)));
    for (int i = 0; i < n; ++i) {
        // Uniform over the annulus's area, thin across its plane.
        const double r = std::sqrt(inner * inner + u(rng) * (outer * outer - inner * inner));
        const double phi = u(rng) * 2.0 * M_PI;
        const glm::dvec3 p(r * std::cos(phi), std::clamp(spread(rng), -kRingSpread * radius, kRingSpread * radius), r * std::sin(phi));
        const double a = u(rng), b = u(rng) * 2.0 * M_PI, c = u(rng) * 2.0 * M_PI;
        const glm::dquat q(std::sqrt(a) * std::cos(c), std::sqrt(1 - a) * std::sin(b), std::sqrt(1 - a) * std::cos(b),
                           std::sqrt(a) * std::sin(c));
        const double s = 0.5 + u(rng);
        out.push_back({glm::translate(glm::dmat4(1.0), p) * glm::mat4_cast(q) * glm::scale(glm::dmat4(1.0), glm::dvec3(s)) *
                           glm::translate(glm::dmat4(1.0), -centre),
                       0});
    }
    extent = outer + (kRingSpread + 2.0) * radius;  // the spread and the largest scale
    return out;
}

libtrace::Mesh globe(double radius, int rings) {
    libtrace::Mesh m;
    const int segs = 2 * rings;
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j < segs; ++j) {
            const double th = M_PI * i / rings, ph = 2.0 * M_PI * j / segs;
            const glm::dvec3 d(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
            m.positions.push_back(d * radius);
            m.normals.push_back(glm::vec3(d));
        }
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            const uint32_t a = uint32_t(i * segs + j), b = uint32_t(i * segs + (j + 1) % segs);
            const uint32_t c = uint32_t((i + 1) * segs + j), d = uint32_t((i + 1) * segs + (j + 1) % segs);
            m.triangles.push_back({a, b, d});
            m.triangles.push_back({a, d, c});
        }
    m.materials.push_back(libtrace::Material{});
    m.materials[0].base_color_factor = glm::vec4(0.35f, 0.5f, 0.8f, 1.0f);
    return m;
}

void assignFrames(std::vector<Instance>& instances, const libbake::Atlas& atlas, int frame, bool has_time,
                  double time, unsigned seed) {
    std::mt19937 rng(seed + 7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double period = atlas.period();
    for (Instance& in : instances) {
        const double offset = instances.size() > 1 ? u(rng) * period : 0.0;
        if (frame >= 0)
            in.frame = frame;
        else if (has_time)
            in.frame = atlas.frameAt(time + offset);
        else
            in.frame = instances.size() > 1 ? atlas.frameAt(offset) : 0;
    }
}

}  // namespace libpreview
