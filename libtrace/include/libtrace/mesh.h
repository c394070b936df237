// A triangle mesh as libtrace sees it: world-space positions in double precision, optional shading
// attributes, and the few material facts that decide whether a ray passes (alpha masks) or what colour
// a hit has (base colour). Loaders live in libbake; libtrace only reads this.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace libtrace {

enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };

// An 8-bit RGBA image; colour channels are sRGB-encoded when `srgb`, alpha is always linear.
struct Texture {
    int width = 0;
    int height = 0;
    std::vector<uint8_t> rgba;  // width * height * 4, row 0 at the top (v = 0), as glTF defines
    bool srgb = true;
    Wrap wrap_s = Wrap::Repeat;
    Wrap wrap_t = Wrap::Repeat;
    bool nearest = false;  // magnification filter NEAREST; bilinear otherwise
    std::string name;

    // Linear RGBA at texture coordinate uv (glTF convention: (0,0) is the top-left corner).
    glm::vec4 sample(glm::vec2 uv) const;
};

// KHR_texture_transform: uv' = T * R * S * uv, applied to one texture reference.
struct TextureTransform {
    glm::vec2 offset{0.0f};
    glm::vec2 scale{1.0f};
    float rotation = 0.0f;  // radians, counter-clockwise in uv
    int texcoord = 0;       // which UV set the texture reads (0 or 1)

    glm::vec2 apply(glm::vec2 uv) const;
};

enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
    std::string name;
    glm::vec4 base_color_factor{1.0f};  // linear
    int base_color_texture = -1;        // index into Mesh::textures, -1 for none
    TextureTransform base_color_transform;
    AlphaMode alpha_mode = AlphaMode::Opaque;
    float alpha_cutoff = 0.5f;  // used with AlphaMode::Mask
    bool double_sided = false;
    // Optics for the translucent mode (glTF KHR_materials_ior, _transmission, _volume); has_* say whether
    // the asset set them.
    bool has_ior = false;
    float ior = 1.5f;
    bool has_transmission = false;
    float transmission = 0.0f;
    bool has_volume = false;
    glm::vec3 attenuation_color{1.0f};
    float attenuation_distance = 0.0f;  // 0: infinite (no absorption)
};

struct Mesh {
    std::vector<glm::dvec3> positions;
    std::vector<glm::vec3> normals;  // per vertex; empty: flat face normals are used
    std::vector<glm::vec2> uv0;      // per vertex; may be empty
    std::vector<glm::vec2> uv1;      // per vertex; may be empty
    std::vector<glm::vec4> colors;   // per vertex, linear RGBA; may be empty
    std::vector<glm::uvec3> triangles;
    std::vector<uint32_t> triangle_material;  // per triangle; empty: material 0 everywhere
    std::vector<Material> materials;          // empty: one default white opaque material
    std::vector<Texture> textures;

    size_t vertexCount() const { return positions.size(); }
    size_t triangleCount() const { return triangles.size(); }
    const Material& material(uint32_t triangle) const;
    // True when any surface has colour other than plain white: a texture, vertex colours or a factor.
    bool hasColor() const;
    bool hasAlphaMask() const;
    // Linear RGBA base colour of triangle `tri` at barycentric (b1, b2) (weights of vertices 1 and 2).
    glm::vec4 baseColor(uint32_t tri, float b1, float b2) const;
    // Appends another mesh (its materials and textures too), re-indexing what it refers to.
    void append(const Mesh& other);
    // Appends vertices and triangles only; `other.triangle_material` must already index this->materials.
    void appendGeometry(const Mesh& other);
};

}  // namespace libtrace
