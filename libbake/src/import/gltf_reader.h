// Internal: the glTF reader behind loadGltf and GltfAsset (libbake/src/load_gltf.cpp). tinygltf parses the
// JSON and the buffers; every accessor read here is bounds-checked.
#pragma once

#include <tiny_gltf.h>

#include <functional>
#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "libbake/error.h"
#include "libbake/gltf_asset.h"
#include "libbake/load_mesh.h"

namespace libbake::detail {

using tinygltf::Model;

// The asset's images, kept encoded by the loader and decoded the first time a material uses one (then kept
// for every pose): PNG and JPEG, at most 16384 texels a side, within the memory guard, so an image nothing
// uses costs its file bytes only. Decoded by tinygltf's own decoder (stb_image), as before.
class ImageCache {
  public:
    ImageCache(const Model& model, const std::string& path) : model_(model), path_(path) {}
    // Image `index` decoded (RGBA, 8 or 16 bits), or nullptr with `why` (a warning: its texture is ignored).
    const tinygltf::Image* decoded(int index, std::string& why);

  private:
    const Model& model_;
    std::string path_;
    std::mutex lock_;
    std::map<int, std::pair<std::unique_ptr<tinygltf::Image>, std::string>> done_;
};

class GltfReader {
  public:
    GltfReader(const std::string& path, const Model& model, LoadedMesh& out, const Pose* pose = nullptr,
               ImageCache* images = nullptr)
        : path_(path), model_(model), out_(out), pose_(pose), images_(images) {}

    void run();
    std::vector<float> floats(int index, int min_components, int max_components, int& components,
                              const std::string& what) const {
        return readFloats(index, min_components, max_components, components, what);
    }

  private:
    [[noreturn]] void fail(const std::string& why) const { throw Error(ErrorCode::InputCorrupt, path_, why); }

    // Accessor data as floats, `components` per element (normalised integers mapped to [0,1] / [-1,1]).
    std::vector<float> readFloats(int index, int min_components, int max_components, int& components,
                                  const std::string& what) const;
    std::vector<uint32_t> readIndices(int index, const std::string& what) const;
    // Raw element pointer access after bounds checks: calls fn(element_index, pointer to element bytes).
    // The accessor's first element after every bounds check (nullptr: sparse only, no buffer behind it).
    const unsigned char* elements(const tinygltf::Accessor& a, const std::string& what, size_t& stride) const;
    void forEachElement(const tinygltf::Accessor& a, const std::string& what,
                        const std::function<void(size_t, const unsigned char*)>& fn) const;

    glm::dmat4 localMatrix(const tinygltf::Node& node) const;
    void visit(int node, const glm::dmat4& parent, int depth);
    void computeWorldMatrices();
    // One primitive in stages: attributes, morph targets, skin, assembly in world space, triangles.
    struct Attributes {
        std::vector<float> pos, nrm, uv0, uv1, col;
        int col_nc = 0;
        size_t nv = 0;
    };

    static int attribute(const tinygltf::Primitive& prim, const char* name);
    Attributes readAttributes(const tinygltf::Primitive& prim, const std::string& what) const;
    // A warning where float32 positions cannot hold the primitive's shape (far from the origin).
    void warnPrecision(const Attributes& at, const std::string& what);
    void applyMorphs(const tinygltf::Primitive& prim, const tinygltf::Mesh& mesh, Attributes& at,
                     const std::string& what) const;
    std::vector<glm::dmat4> jointMatrices(int skin, const std::string& what) const;
    std::vector<glm::dmat4> skinMatrices(const tinygltf::Primitive& prim, int skin, size_t nv, const glm::dmat4& world,
                                         const std::string& what) const;
    static libtrace::Mesh assemble(const Attributes& at, const std::vector<glm::dmat4>& vertex_matrix,
                                   const glm::dmat4& world);
    void addTriangles(const tinygltf::Primitive& prim, int mode, bool mirrored, libtrace::Mesh& part,
                      const std::string& what) const;
    void addPrimitive(const tinygltf::Primitive& prim, const tinygltf::Mesh& mesh, const glm::dmat4& world,
                      int skin, const std::string& what);
    uint32_t material(int gltf_material);
    int texture(int gltf_texture);

    const std::string& path_;
    const Model& model_;
    LoadedMesh& out_;
    const Pose* pose_;
    ImageCache* images_;
    std::vector<double> weights_override_;  // the node being visited's animated morph weights
    bool has_weights_override_ = false;
    std::vector<glm::dmat4> world_;  // per node, default pose
    std::map<int, uint32_t> material_map_;
    std::map<int, int> texture_map_;
};

}  // namespace libbake::detail
