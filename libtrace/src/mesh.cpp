#include "libtrace/mesh.h"

namespace libtrace {

namespace {
const Material kDefaultMaterial{};

template <typename T>
T interpolate(const std::vector<T>& v, const glm::uvec3& t, float b1, float b2) {
    return v[t.x] * (1.0f - b1 - b2) + v[t.y] * b1 + v[t.z] * b2;
}
}  // namespace

const Material& Mesh::material(uint32_t triangle) const {
    if (materials.empty()) return kDefaultMaterial;
    uint32_t m = triangle_material.empty() ? 0 : triangle_material[triangle];
    return m < materials.size() ? materials[m] : kDefaultMaterial;
}

bool Mesh::hasColor() const {
    if (!colors.empty()) return true;
    for (const Material& m : materials) {
        if (m.base_color_texture >= 0) return true;
        if (m.base_color_factor != glm::vec4(1.0f)) return true;
    }
    return false;
}

bool Mesh::hasAlphaMask() const {
    for (const Material& m : materials)
        if (m.alpha_mode == AlphaMode::Mask) return true;
    return false;
}

glm::vec4 Mesh::baseColor(uint32_t tri, float b1, float b2) const {
    const Material& m = material(tri);
    glm::vec4 c = m.base_color_factor;
    const glm::uvec3& t = triangles[tri];
    if (!colors.empty()) c *= interpolate(colors, t, b1, b2);
    if (m.base_color_texture >= 0 && size_t(m.base_color_texture) < textures.size()) {
        const std::vector<glm::vec2>& uvs = m.base_color_transform.texcoord == 1 ? uv1 : uv0;
        if (!uvs.empty()) {
            glm::vec2 uv = m.base_color_transform.apply(interpolate(uvs, t, b1, b2));
            c *= textures[size_t(m.base_color_texture)].sample(uv);
        }
    }
    return c;
}

void Mesh::appendGeometry(const Mesh& o) {
    const uint32_t vbase = uint32_t(positions.size());
    const size_t nv_old = positions.size(), nv_new = o.positions.size();
    // Optional attributes: if either side has one, both get it (with a neutral default).
    auto merge = [&](auto& mine, const auto& theirs, auto neutral) {
        if (mine.empty() && theirs.empty()) return;
        mine.resize(nv_old, neutral);
        if (theirs.empty())
            mine.resize(nv_old + nv_new, neutral);
        else
            mine.insert(mine.end(), theirs.begin(), theirs.end());
    };
    merge(normals, o.normals, glm::vec3(0.0f));
    merge(uv0, o.uv0, glm::vec2(0.0f));
    merge(uv1, o.uv1, glm::vec2(0.0f));
    merge(colors, o.colors, glm::vec4(1.0f));
    positions.insert(positions.end(), o.positions.begin(), o.positions.end());
    if (triangle_material.empty() && !o.triangle_material.empty())
        triangle_material.assign(triangles.size(), 0);
    for (size_t i = 0; i < o.triangles.size(); ++i) {
        triangles.push_back(o.triangles[i] + glm::uvec3(vbase));
        if (!triangle_material.empty())
            triangle_material.push_back(o.triangle_material.empty() ? 0 : o.triangle_material[i]);
    }
}

void Mesh::append(const Mesh& o) {
    if (materials.empty()) materials.push_back(Material{});
    if (triangle_material.empty()) triangle_material.assign(triangles.size(), 0);
    const uint32_t mbase = uint32_t(materials.size());
    const int tbase = int(textures.size());
    for (Material m : o.materials.empty() ? std::vector<Material>{Material{}} : o.materials) {
        if (m.base_color_texture >= 0) m.base_color_texture += tbase;
        materials.push_back(m);
    }
    textures.insert(textures.end(), o.textures.begin(), o.textures.end());
    Mesh geometry;
    geometry.triangles = o.triangles;
    geometry.triangle_material.resize(o.triangles.size());
    for (size_t i = 0; i < o.triangles.size(); ++i)
        geometry.triangle_material[i] = mbase + (o.triangle_material.empty() ? 0 : o.triangle_material[i]);
    geometry.positions = o.positions;
    geometry.normals = o.normals;
    geometry.uv0 = o.uv0;
    geometry.uv1 = o.uv1;
    geometry.colors = o.colors;
    appendGeometry(geometry);
}

}  // namespace libtrace
