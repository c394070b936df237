// A pinhole or orthographic camera shared by the reference ray tracer and the GL preview, so both see
// exactly the same rays: pixel (x, y), row 0 at the top, is sampled through its centre.
#pragma once

#include <glm/glm.hpp>

#include "libtrace/scene.h"

namespace libtrace {

struct Camera {
    glm::dvec3 eye{0.0, 0.0, 3.0};
    glm::dvec3 target{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};  // a hint: any vector not parallel to the view direction
    double fov_deg = 40.0;         // vertical field of view (perspective)
    bool ortho = false;
    double ortho_height = 2.0;  // world height of the view (orthographic)
    int width = 512, height = 512;
    double near_plane = 0.01, far_plane = 100.0;

    // Orthonormal basis: right, true up, forward (towards the target). Defined for every direction: when
    // `up` is (nearly) parallel to the view, a perpendicular hint is chosen deterministically.
    void basis(glm::dvec3& right, glm::dvec3& true_up, glm::dvec3& forward) const;
    // World-space ray through the centre of pixel (x, y); dir is unit length, t in world units.
    void pixelRay(double x, double y, glm::dvec3& origin, glm::dvec3& dir) const;
    // OpenGL matrices (right-handed, clip z in [-1, 1]) matching pixelRay.
    glm::dmat4 view() const;
    glm::dmat4 projection() const;

    // An orbit camera: azimuth about +y from +z towards +x, elevation above the x-z plane, both in degrees;
    // distance from the target in world units.
    static Camera orbit(const glm::dvec3& target, double azimuth_deg, double elevation_deg, double distance);
};

}  // namespace libtrace
