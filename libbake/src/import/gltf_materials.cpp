// glTF materials and their base colour textures as the tracer's (libtrace::Material, libtrace::Texture):
// factors, KHR_texture_transform, alpha modes, the translucent mode's optics extensions.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gltf_reader.h"
#include "libbake/error.h"
#include "libbake/system.h"

namespace libbake {

using tinygltf::Model;
using detail::GltfReader;

namespace {

// A decoded image as the tracer's RGBA8 texture (16-bit channels: their high byte; grey and grey + alpha
// spread to RGB); false when its size and data disagree.
bool toTexture(const tinygltf::Image& img, libtrace::Texture& tex) {
    const size_t px = size_t(std::max(img.width, 0)) * size_t(std::max(img.height, 0));
    const int bytes = img.bits == 16 ? 2 : 1;
    if (!(img.width > 0 && img.height > 0 && img.component >= 1 && img.component <= 4 &&
          img.image.size() >= px * size_t(img.component) * size_t(bytes)))
        return false;
    tex.width = img.width;
    tex.height = img.height;
    tex.name = img.name.empty() ? img.uri : img.name;
    tex.rgba.resize(px * 4);
    for (size_t i = 0; i < px; ++i) {
        uint8_t c[4] = {0, 0, 0, 255};
        for (int k = 0; k < img.component; ++k) {
            size_t at = (i * size_t(img.component) + size_t(k)) * size_t(bytes);
            c[k] = bytes == 2 ? img.image[at + 1] : img.image[at];  // little-endian 16-bit: high byte
        }
        if (img.component == 1 || img.component == 2) {  // grey (+ alpha)
            uint8_t a = img.component == 2 ? c[1] : 255;
            c[1] = c[2] = c[0];
            c[3] = a;
        }
        std::memcpy(&tex.rgba[i * 4], c, 4);
    }
    return true;
}

}  // namespace

int GltfReader::texture(int gltf_texture) {
    if (gltf_texture < 0 || size_t(gltf_texture) >= model_.textures.size()) return -1;
    auto it = texture_map_.find(gltf_texture);
    if (it != texture_map_.end()) return it->second;
    const tinygltf::Texture& t = model_.textures[size_t(gltf_texture)];
    int result = -1;
    if (t.source >= 0 && size_t(t.source) < model_.images.size()) {
        std::string why;
        const tinygltf::Image* decoded = images_ ? images_->decoded(t.source, why) : &model_.images[size_t(t.source)];
        const tinygltf::Image& uri = model_.images[size_t(t.source)];
        if (!decoded) {
            out_.warnings.push_back("image " + std::to_string(t.source) + " (" + printable(uri.uri, 80) + ") " + why +
                                    "; its texture is ignored");
        } else if (libtrace::Texture tex; toTexture(*decoded, tex)) {
            if (t.sampler >= 0 && size_t(t.sampler) < model_.samplers.size()) {
                const tinygltf::Sampler& s = model_.samplers[size_t(t.sampler)];
                auto wrap = [](int w) {
                    if (w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return libtrace::Wrap::ClampToEdge;
                    if (w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return libtrace::Wrap::MirroredRepeat;
                    return libtrace::Wrap::Repeat;
                };
                tex.wrap_s = wrap(s.wrapS);
                tex.wrap_t = wrap(s.wrapT);
                tex.nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
            }
            result = int(out_.mesh.textures.size());
            out_.mesh.textures.push_back(std::move(tex));
        } else {
            out_.warnings.push_back("image " + std::to_string(t.source) + " (" + printable(uri.uri, 80) +
                                    ") could not be decoded; its texture is ignored");
        }
    }
    texture_map_[gltf_texture] = result;
    return result;
}

uint32_t GltfReader::material(int gltf_material) {
    auto it = material_map_.find(gltf_material);
    if (it != material_map_.end()) return it->second;
    libtrace::Material m;
    if (gltf_material >= 0 && size_t(gltf_material) < model_.materials.size()) {
        const tinygltf::Material& g = model_.materials[size_t(gltf_material)];
        m.name = g.name;
        const auto& f = g.pbrMetallicRoughness.baseColorFactor;
        if (f.size() == 4)
            m.base_color_factor = glm::vec4(float(f[0]), float(f[1]), float(f[2]), float(f[3]));
        const tinygltf::TextureInfo& ti = g.pbrMetallicRoughness.baseColorTexture;
        m.base_color_texture = texture(ti.index);
        m.base_color_transform.texcoord = ti.texCoord;
        auto ext = ti.extensions.find("KHR_texture_transform");
        if (ext != ti.extensions.end()) {
            const tinygltf::Value& v = ext->second;
            auto vec2 = [&](const char* key, glm::vec2& dst) {
                if (!v.Has(key)) return;
                const tinygltf::Value& a = v.Get(key);
                if (a.IsArray() && a.ArrayLen() == 2 && a.Get(0).IsNumber() && a.Get(1).IsNumber())
                    dst = glm::vec2(float(a.Get(0).GetNumberAsDouble()), float(a.Get(1).GetNumberAsDouble()));
            };
            vec2("offset", m.base_color_transform.offset);
            vec2("scale", m.base_color_transform.scale);
            if (v.Has("rotation") && v.Get("rotation").IsNumber())
                m.base_color_transform.rotation = float(v.Get("rotation").GetNumberAsDouble());
            if (v.Has("texCoord") && v.Get("texCoord").IsInt())
                m.base_color_transform.texcoord = v.Get("texCoord").GetNumberAsInt();
        }
        if (g.alphaMode == "MASK")
            m.alpha_mode = libtrace::AlphaMode::Mask;
        else if (g.alphaMode == "BLEND")
            m.alpha_mode = libtrace::AlphaMode::Blend;
        m.alpha_cutoff = float(g.alphaCutoff);
        m.double_sided = g.doubleSided;
        auto number = [](const tinygltf::Value& v, const char* key, float& dst) {
            if (v.Has(key) && v.Get(key).IsNumber()) dst = float(v.Get(key).GetNumberAsDouble());
        };
        if (auto e = g.extensions.find("KHR_materials_ior"); e != g.extensions.end()) {
            m.has_ior = true;
            number(e->second, "ior", m.ior);
        }
        if (auto e = g.extensions.find("KHR_materials_transmission"); e != g.extensions.end()) {
            m.has_transmission = true;
            number(e->second, "transmissionFactor", m.transmission);
        }
        if (auto e = g.extensions.find("KHR_materials_volume"); e != g.extensions.end()) {
            m.has_volume = true;
            number(e->second, "attenuationDistance", m.attenuation_distance);
            const tinygltf::Value& v = e->second;
            if (v.Has("attenuationColor") && v.Get("attenuationColor").IsArray() &&
                v.Get("attenuationColor").ArrayLen() == 3) {
                for (int c = 0; c < 3; ++c)
                    if (v.Get("attenuationColor").Get(c).IsNumber())
                        m.attenuation_color[c] = float(v.Get("attenuationColor").Get(c).GetNumberAsDouble());
            }
        }
        // Out-of-range values are the asset's error; the spec's defaults stand instead (with a warning).
        if (!(m.ior >= 1.0f || m.ior == 0.0f) || !std::isfinite(m.ior)) {
            out_.warnings.push_back("material '" + g.name + "': KHR_materials_ior ior " +
                                    std::to_string(m.ior) + " is invalid; 1.5 is used");
            m.ior = 1.5f;
        }
        if (m.ior == 0.0f) m.ior = 1.5f;  // the extension's "0: unset" (treat as the default)
        if (!(m.attenuation_distance >= 0.0f) || !std::isfinite(m.attenuation_distance))
            m.attenuation_distance = 0.0f;
        m.attenuation_color = glm::clamp(m.attenuation_color, glm::vec3(0.0f), glm::vec3(1.0f));
    }
    uint32_t index = uint32_t(out_.mesh.materials.size());
    out_.mesh.materials.push_back(m);
    material_map_[gltf_material] = index;
    return index;
}

}  // namespace libbake
