// The texture volume: the asset's bounding sphere (centre c, radius R) fitted into the unit texture cube,
// t = (p - c) / (2 H) + 0.5 with H = R / (1 - 2 * padding), so the sphere keeps `padding` (in texture
// units) clear of every cube face: no surface touches a face, a layer never equals the 1.0 sentinel and
// bilinear filtering at the border reads empty texels. Computed in double precision.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "libtrace/mesh.h"
#include "libtrace/scene.h"

namespace libbake {

enum class Axis { X = 0, Y = 1, Z = 2 };

struct Sphere {
    glm::dvec3 center{0.0};
    double radius = 0.0;
};

// A tight bounding sphere of the points the triangles use (not a minimal one, but within a few percent
// of it): the better of the box-centred sphere and a Badoiu-Clarkson refinement. Always encloses them.
Sphere boundingSphere(const libtrace::Mesh& mesh);

struct Volume {
    Sphere sphere;
    double padding = 0.0;    // texture units kept clear at each cube face
    double half_size = 0.0;  // H: half the world-space edge of the cube
    Axis axis = Axis::Z;     // the bake axis: w runs along it

    // World point -> texture cube coordinates (x, y, z order; not permuted into u, v, w).
    glm::dvec3 toCube(const glm::dvec3& p) const { return (p - sphere.center) / (2.0 * half_size) + 0.5; }
    libtrace::Placement placement() const {
        return {sphere.center, 1.0 / (2.0 * half_size), glm::dvec3(0.5)};
    }
};

Volume makeVolume(const Sphere& sphere, double padding);

// The axes of texture space: u, v and w as world-axis indices. Cyclic, so (u, v, w) is right-handed:
// bake z -> (x, y, z), bake x -> (y, z, x), bake y -> (z, x, y).
glm::ivec3 uvwAxes(Axis bake_axis);
const char* axisName(int axis);

}  // namespace libbake
