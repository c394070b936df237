#include "libbake/gltf_writer.h"

#include <tiny_gltf.h>

#include <OpenImageIO/imageio.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "libbake/atomic_write.h"
#include "libbake/error.h"

namespace libbake {

namespace {

// Appends `bytes` to the one buffer as a new buffer view (4-byte aligned); its index.
int addView(tinygltf::Model& g, const void* bytes, size_t n, int target) {
    std::vector<unsigned char>& data = g.buffers[0].data;
    while (data.size() % 4) data.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = data.size();
    v.byteLength = n;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + n);
    g.bufferViews.push_back(v);
    return int(g.bufferViews.size() - 1);
}

template <typename T>
int addAccessor(tinygltf::Model& g, const std::vector<T>& values, int type, int component, int target) {
    tinygltf::Accessor a;
    a.bufferView = addView(g, values.data(), values.size() * sizeof(T), target);
    a.componentType = component;
    a.type = type;
    a.count = values.size();
    g.accessors.push_back(a);
    return int(g.accessors.size() - 1);
}

int wrapMode(libtrace::Wrap w) {
    switch (w) {
        case libtrace::Wrap::ClampToEdge: return TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
        case libtrace::Wrap::MirroredRepeat: return TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT;
        default: return TINYGLTF_TEXTURE_WRAP_REPEAT;
    }
}

// The texture's pixels as PNG bytes, through a temporary file beside the output.
std::vector<unsigned char> pngBytes(const libtrace::Texture& t, const std::string& scratch) {
    OIIO::ImageSpec spec(t.width, t.height, 4, OIIO::TypeDesc::UINT8);
    // glTF's colours are not premultiplied: without this OIIO divides them by alpha on the way out (a lens
    // of alpha 0.2 came back five times brighter, white).
    spec.attribute("oiio:UnassociatedAlpha", 1);
    auto out = OIIO::ImageOutput::create(scratch);
    if (!out || !out->open(scratch, spec) || !out->write_image(OIIO::TypeDesc::UINT8, t.rgba.data()) || !out->close()) {
        std::error_code ec;
        std::filesystem::remove(scratch, ec);  // nothing half-written left beside the output
        throw Error(ErrorCode::OutputFailed, scratch, "the texture could not be encoded as PNG");
    }
    std::ifstream in(scratch, std::ios::binary);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::filesystem::remove(scratch);
    return bytes;
}

void addTextures(tinygltf::Model& g, const libtrace::Mesh& m, const std::string& scratch) {
    for (size_t k = 0; k < m.textures.size(); ++k) {
        const libtrace::Texture& t = m.textures[k];
        const std::vector<unsigned char> png = pngBytes(t, scratch + ".tex" + std::to_string(k) + ".png");
        tinygltf::Image img;
        img.name = t.name;
        img.mimeType = "image/png";
        img.bufferView = addView(g, png.data(), png.size(), 0);
        g.images.push_back(img);
        tinygltf::Sampler s;
        s.wrapS = wrapMode(t.wrap_s);
        s.wrapT = wrapMode(t.wrap_t);
        s.magFilter = t.nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST : TINYGLTF_TEXTURE_FILTER_LINEAR;
        s.minFilter = t.nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST : TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
        g.samplers.push_back(s);
        tinygltf::Texture tex;
        tex.source = int(k);
        tex.sampler = int(k);
        g.textures.push_back(tex);
    }
}

void addMaterial(tinygltf::Model& g, const libtrace::Material& mat) {
    tinygltf::Material out;
    out.name = mat.name;
    out.pbrMetallicRoughness.baseColorFactor = {mat.base_color_factor.r, mat.base_color_factor.g,
                                                mat.base_color_factor.b, mat.base_color_factor.a};
    out.pbrMetallicRoughness.metallicFactor = 0.0;
    out.pbrMetallicRoughness.roughnessFactor = 1.0;
    if (mat.base_color_texture >= 0) out.pbrMetallicRoughness.baseColorTexture.index = mat.base_color_texture;
    out.alphaMode = mat.alpha_mode == libtrace::AlphaMode::Mask ? "MASK"
                    : mat.alpha_mode == libtrace::AlphaMode::Blend ? "BLEND" : "OPAQUE";
    out.alphaCutoff = mat.alpha_cutoff;
    out.doubleSided = mat.double_sided;
    g.materials.push_back(out);
}

// One primitive: the triangles of material `mat`, with their own vertices.
void addPrimitive(tinygltf::Model& g, tinygltf::Mesh& gm, const libtrace::Mesh& m, uint32_t mat, glm::dvec3 centre) {
    static const libtrace::Material kDefault;
    const libtrace::Material& used = m.materials.empty() ? kDefault : m.materials[mat];
    const bool textured = used.base_color_texture >= 0;
    const std::vector<glm::vec2>& uv = used.base_color_transform.texcoord == 1 && !m.uv1.empty() ? m.uv1 : m.uv0;
    std::vector<uint32_t> slot(m.positions.size(), ~0u), indices;
    std::vector<float> pos, nrm, tex, col;
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    uint32_t n = 0;
    for (size_t k = 0; k < m.triangles.size(); ++k) {
        if ((m.triangle_material.empty() ? 0u : m.triangle_material[k]) != mat) continue;
        for (int c = 0; c < 3; ++c) {
            const uint32_t v = m.triangles[k][c];
            if (slot[v] == ~0u) {
                slot[v] = n++;
                for (int a = 0; a < 3; ++a) {
                    const float p = float(m.positions[v][a] - centre[a]);
                    pos.push_back(p);
                    lo[a] = std::min(lo[a], p);
                    hi[a] = std::max(hi[a], p);
                }
                if (!m.normals.empty()) nrm.insert(nrm.end(), {m.normals[v].x, m.normals[v].y, m.normals[v].z});
                if (textured && !uv.empty()) {
                    const glm::vec2 t = used.base_color_transform.apply(uv[v]);
                    tex.insert(tex.end(), {t.x, t.y});
                }
                if (!m.colors.empty()) col.insert(col.end(), {m.colors[v].r, m.colors[v].g, m.colors[v].b, m.colors[v].a});
            }
            indices.push_back(slot[v]);
        }
    }
    if (indices.empty()) return;
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.material = m.materials.empty() ? -1 : int(mat);
    const int position = addAccessor(g, pos, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
    g.accessors[size_t(position)].count = n;
    g.accessors[size_t(position)].minValues = {lo[0], lo[1], lo[2]};
    g.accessors[size_t(position)].maxValues = {hi[0], hi[1], hi[2]};
    p.attributes["POSITION"] = position;
    auto attribute = [&](const char* name, std::vector<float>& values, int type) {
        if (values.empty()) return;
        const int a = addAccessor(g, values, type, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
        g.accessors[size_t(a)].count = n;
        p.attributes[name] = a;
    };
    attribute("NORMAL", nrm, TINYGLTF_TYPE_VEC3);
    attribute("TEXCOORD_0", tex, TINYGLTF_TYPE_VEC2);
    attribute("COLOR_0", col, TINYGLTF_TYPE_VEC4);
    p.indices = addAccessor(g, indices, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                            TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    gm.primitives.push_back(p);
}

}  // namespace

void writeGlb(const libtrace::Mesh& m, const std::string& path, const std::string& generator) {
    if (m.triangles.empty()) throw Error(ErrorCode::BadGeometry, path, "a mesh without triangles is not written");
    writeFileAtomically(path, [&](const std::string& tmp) {
        tinygltf::Model g;
        g.asset.version = "2.0";
        g.asset.generator = generator;
        g.buffers.resize(1);
        addTextures(g, m, tmp);
        for (const libtrace::Material& mat : m.materials) addMaterial(g, mat);
        glm::dvec3 lo(1e300), hi(-1e300);
        for (const glm::dvec3& p : m.positions) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        const glm::dvec3 centre = 0.5 * (lo + hi);
        tinygltf::Mesh gm;
        const uint32_t materials = uint32_t(std::max<size_t>(1, m.materials.size()));
        for (uint32_t k = 0; k < materials; ++k) addPrimitive(g, gm, m, k, centre);
        g.meshes.push_back(gm);
        tinygltf::Node node;
        node.mesh = 0;
        node.translation = {centre.x, centre.y, centre.z};
        g.nodes.push_back(node);
        tinygltf::Scene scene;
        scene.nodes = {0};
        g.scenes.push_back(scene);
        g.defaultScene = 0;
        tinygltf::TinyGLTF writer;
        if (!writer.WriteGltfSceneToFile(&g, tmp, false, true, false, true))
            throw Error(ErrorCode::OutputFailed, path, "tinygltf could not write the file");
    });
}

}  // namespace libbake
