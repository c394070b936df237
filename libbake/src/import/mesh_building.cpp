#include "mesh_building.h"

#include <cmath>
#include <cstring>

#include "libbake/encoding.h"

namespace libbake::detail {

void addFan(libtrace::Mesh& m, const std::vector<uint32_t>& face) {
    for (size_t k = 2; k < face.size(); ++k) m.triangles.push_back({face[0], face[k - 1], face[k]});
}

void computeNormals(libtrace::Mesh& m) {
    std::vector<glm::dvec3> sum(m.positions.size(), glm::dvec3(0.0));
    for (const glm::uvec3& t : m.triangles) {
        const glm::dvec3 n = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
        const double len = glm::length(n);
        if (!(len > 0.0) || !std::isfinite(len)) continue;
        for (int k = 0; k < 3; ++k) sum[t[k]] += n / len;
    }
    m.normals.resize(m.positions.size());
    for (size_t i = 0; i < sum.size(); ++i) {
        const double len = glm::length(sum[i]);
        m.normals[i] = len > 0.0 ? glm::vec3(sum[i] / len) : glm::vec3(0.0f);
    }
}

void normaliseNormals(std::vector<glm::vec3>& normals) {
    for (glm::vec3& n : normals) {
        const float len = glm::length(n);
        n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f);
    }
}

void setColours(libtrace::Mesh& m, const std::vector<glm::vec3>& srgb, float scale) {
    m.colors.resize(srgb.size());
    for (size_t v = 0; v < srgb.size(); ++v) {
        const glm::vec3 c = srgb[v] / scale;
        m.colors[v] = glm::vec4(srgbToLinear(c.x), srgbToLinear(c.y), srgbToLinear(c.z), 1.0f);
    }
}

size_t Welder::Hash::operator()(const glm::dvec3& p) const {
    uint64_t h = 1469598103934665603ull;
    for (int c = 0; c < 3; ++c) {
        uint64_t bits;
        std::memcpy(&bits, &p[c], 8);
        h = (h ^ bits) * 1099511628211ull;
    }
    return size_t(h);
}

uint32_t Welder::add(libtrace::Mesh& m, const glm::dvec3& p) {
    const glm::dvec3 key(p.x == 0.0 ? 0.0 : p.x, p.y == 0.0 ? 0.0 : p.y, p.z == 0.0 ? 0.0 : p.z);  // -0 and 0 weld
    const auto [it, fresh] = index_.emplace(key, uint32_t(m.positions.size()));
    if (fresh) m.positions.push_back(p);
    return it->second;
}

}  // namespace libbake::detail
