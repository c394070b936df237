#include "libpreview/scene.h"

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
    const double spacing = 2.4 * radius;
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
