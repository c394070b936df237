// The benchmarks' lumpy asteroid: a UV sphere (libpreview::globe) of `rings` x 2 `rings` quads (4 rings^2
// triangles) displaced by a few random low-frequency bumps (seeded), its normals left to the renderers
// (MeshRenderer's area-weighted ones; libtrace's faces), a rock's base colour.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "libbake/load_mesh.h"
#include "libpreview/scene.h"

inline libbake::LoadedMesh lumpyAsteroid(int rings, unsigned seed) {
    libtrace::Mesh m = libpreview::globe(1.0, rings);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<glm::dvec3> bumps;
    std::vector<double> amp;
    for (int k = 0; k < 12; ++k) {
        bumps.push_back(glm::normalize(glm::dvec3(u(rng), u(rng), u(rng))));
        amp.push_back(0.08 * u(rng));
    }
    for (glm::dvec3& p : m.positions) {
        const glm::dvec3 d = glm::normalize(p);
        double r = 1.0;
        for (size_t k = 0; k < bumps.size(); ++k) r += amp[k] * std::exp(4.0 * (glm::dot(d, bumps[k]) - 1.0)) * 2.0;
        p = d * r;
    }
    m.normals.clear();
    m.materials[0].base_color_factor = glm::vec4(0.55f, 0.5f, 0.45f, 1.0f);
    libbake::LoadedMesh lm;
    lm.mesh = std::move(m);
    lm.format = "generated";
    return lm;
}
