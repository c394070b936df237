#include "libtrace/camera.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace libtrace {

void Camera::basis(glm::dvec3& right, glm::dvec3& true_up, glm::dvec3& forward) const {
    forward = glm::normalize(target - eye);
    glm::dvec3 hint = glm::length(up) > 0.0 ? glm::normalize(up) : glm::dvec3(0, 1, 0);
    if (std::fabs(glm::dot(hint, forward)) > 0.999999) {
        // Looking along the hint (straight up or down): pick the world axis least aligned with the view.
        glm::dvec3 a = glm::abs(forward);
        hint = a.x <= a.y && a.x <= a.z ? glm::dvec3(1, 0, 0)
                                        : (a.y <= a.z ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1));
        // Keep the image orientation continuous with views just off the vertical: "up" is -z looking
        // down at the x-z plane from above, +z looking up from below.
        if (std::fabs(forward.y) > 0.5) hint = glm::dvec3(0, 0, forward.y < 0 ? -1 : 1);
    }
    right = glm::normalize(glm::cross(forward, hint));
    true_up = glm::cross(right, forward);
}

void Camera::pixelRay(double x, double y, glm::dvec3& origin, glm::dvec3& dir) const {
    glm::dvec3 r, u, f;
    basis(r, u, f);
    const double aspect = double(width) / double(height);
    const double sx = ((x + 0.5) / width * 2.0 - 1.0), sy = (1.0 - (y + 0.5) / height * 2.0);
    if (ortho) {
        const double h = ortho_height * 0.5;
        origin = eye + r * (sx * h * aspect) + u * (sy * h);
        dir = f;
    } else {
        const double t = std::tan(glm::radians(fov_deg) * 0.5);
        origin = eye;
        dir = glm::normalize(f + r * (sx * t * aspect) + u * (sy * t));
    }
}

glm::dmat4 Camera::view() const {
    glm::dvec3 r, u, f;
    basis(r, u, f);
    return glm::lookAt(eye, eye + f, u);
}

glm::dmat4 Camera::projection() const {
    const double aspect = double(width) / double(height);
    if (ortho) {
        const double h = ortho_height * 0.5;
        return glm::ortho(-h * aspect, h * aspect, -h, h, near_plane, far_plane);
    }
    return glm::perspective(glm::radians(fov_deg), aspect, near_plane, far_plane);
}

Camera Camera::orbit(const glm::dvec3& target, double az, double el, double distance) {
    Camera c;
    const double a = glm::radians(az), e = glm::radians(el);
    c.target = target;
    c.eye = target + distance * glm::dvec3(std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a));
    c.up = glm::dvec3(0, 1, 0);
    c.near_plane = distance * 1e-3;
    c.far_plane = distance * 10.0;
    return c;
}

}  // namespace libtrace
