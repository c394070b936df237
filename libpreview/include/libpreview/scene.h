// What a preview draws: cameras around an atlas's bounding sphere and scattered instances.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "libbake/atlas.h"
#include "libbake/verify.h"
#include "libpreview/impostor_renderer.h"
#include "libtrace/camera.h"
#include "libtrace/mesh.h"

namespace libpreview {

// How a view direction becomes a camera around a sphere (centre, radius): an orbit at `distance` radii,
// or an explicit eye (and target, default the centre).
struct CameraRig {
    int width = 256, height = 256;
    double distance = 3.0;  // orbit distance in radii (above 1)
    double fov_deg = 40.0;
    bool ortho = false;  // orthographic, covering the sphere
    glm::dvec3 up{0.0, 1.0, 0.0};
    bool has_eye = false, has_target = false;
    glm::dvec3 eye{0.0}, target{0.0};

    // Error Usage when an explicit eye coincides with the target.
    libtrace::Camera camera(const libbake::ViewDirection& view, const glm::dvec3& centre, double radius) const;
};

// N impostors on a jittered grid with random orientation and scale (seeded), centred on the world origin,
// kScatterSpacing bounding radii apart;
// `extent`: the radius of a sphere around them all. One instance: the identity, extent = radius.
constexpr double kScatterSpacing = 2.4;  // radii between grid neighbours (1.2 bounding diameters)
std::vector<Instance> scatterInstances(int n, unsigned seed, const glm::dvec3& centre, double radius,
                                       double& extent);

// The paper's showcase: N impostors in a ring around the world origin (a planet's), radii 60 to 120
// bounding radii from the centre, most within a few radii of the ring's plane (y = 0), uniformly random
// orientation, scale 0.5 to 1.5 (seeded); `extent`: the radius of a sphere around them all.
constexpr double kRingInner = 60.0, kRingOuter = 120.0;  // the ring's radii, in bounding radii
constexpr double kRingSpread = 6.0;                       // at most this far from its plane
constexpr double kPlanetRadius = 40.0;                    // the planet preview --planet draws
std::vector<Instance> ringInstances(int n, unsigned seed, const glm::dvec3& centre, double radius, double& extent);
// The planet the ring circles: a UV sphere of `radius` at the origin (rings x 2 rings quads), pale blue.
libtrace::Mesh globe(double radius, int rings = 96);

// The frame each instance shows: `frame` when it is 0 or more; else the frame at `time` (when has_time)
// plus each instance's own random offset within the clip (seeded), so a herd does not move in lockstep; a
// single instance without either shows frame 0.
void assignFrames(std::vector<Instance>& instances, const libbake::Atlas& atlas, int frame, bool has_time,
                  double time, unsigned seed);

}  // namespace libpreview
