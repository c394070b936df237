// glTF 2.0 scenes as one mesh in world space: node transforms (resolved without recursion), morph targets,
// skins, the primitives' attributes (gltf_accessors.cpp) assembled and triangulated, materials
// (gltf_materials.cpp). The file was checked before tinygltf parsed it (gltf_document.h).
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <limits>
#include <set>
#include <sstream>

#include "libbake/system.h"
#include "libbake/error.h"
#include "libbake/gltf_asset.h"
#include "libbake/load_mesh.h"
#include "gltf_reader.h"

namespace libbake {

using tinygltf::Model;
using detail::GltfReader;

glm::dmat4 GltfReader::localMatrix(const tinygltf::Node& node) const {
    const NodePose* np = nullptr;
    if (pose_) {
        auto it = pose_->find(int(&node - model_.nodes.data()));
        if (it != pose_->end()) np = &it->second;
    }
    // An animated node has TRS by the spec (matrix is not animatable); the animation overrides parts.
    if (node.matrix.size() == 16 && !(np && (np->has_translation || np->has_rotation || np->has_scale)))
        return glm::make_mat4(node.matrix.data());
    glm::dvec3 t(0.0), sc(1.0);
    glm::dquat q(1.0, 0.0, 0.0, 0.0);
    if (node.translation.size() == 3)
        t = glm::dvec3(node.translation[0], node.translation[1], node.translation[2]);
    if (node.rotation.size() == 4)
        q = glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    if (node.scale.size() == 3) sc = glm::dvec3(node.scale[0], node.scale[1], node.scale[2]);
    if (np && np->has_translation) t = np->translation;
    if (np && np->has_rotation) q = np->rotation;
    if (np && np->has_scale) sc = np->scale;
    glm::dmat4 m = glm::translate(glm::dmat4(1.0), t);
    const double len = glm::length(q);
    if (len > 0.0) m = m * glm::mat4_cast(q / len);
    return glm::scale(m, sc);
}

void GltfReader::computeWorldMatrices() {
    world_.assign(model_.nodes.size(), glm::dmat4(1.0));
    std::vector<int> parent(model_.nodes.size(), -1);
    for (size_t n = 0; n < model_.nodes.size(); ++n)
        for (int c : model_.nodes[n].children) {
            if (c < 0 || size_t(c) >= model_.nodes.size())
                fail("node " + std::to_string(n) + " has a child that does not exist");
            if (parent[size_t(c)] != -1) fail("node " + std::to_string(c) + " has two parents");
            parent[size_t(c)] = int(n);
        }
    // Each node's chain of ancestors walked up by a loop, not a recursion (a chain 100 000 deep listed
    // child first overflowed the stack), then resolved from the top down; at most 256 levels, as visit().
    std::vector<int> state(model_.nodes.size(), 0);  // 0 todo, 1 on the chain being walked, 2 done
    std::vector<int> chain;
    for (size_t start = 0; start < model_.nodes.size(); ++start) {
        chain.clear();
        for (int n = int(start); n >= 0 && state[size_t(n)] != 2; n = parent[size_t(n)]) {
            if (state[size_t(n)] == 1) fail("the node hierarchy has a cycle at node " + std::to_string(n));
            if (chain.size() > 256) fail("the node hierarchy is deeper than 256 levels (a cycle?)");
            state[size_t(n)] = 1;
            chain.push_back(n);
        }
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
            const int n = *it, p = parent[size_t(n)];
            world_[size_t(n)] = (p >= 0 ? world_[size_t(p)] : glm::dmat4(1.0)) * localMatrix(model_.nodes[size_t(n)]);
            state[size_t(n)] = 2;
        }
    }
}


int GltfReader::attribute(const tinygltf::Primitive& prim, const char* name) {
    auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
}

// Stage 1: the vertex attributes, each checked against POSITION's count.
GltfReader::Attributes GltfReader::readAttributes(const tinygltf::Primitive& prim, const std::string& what) const {
    Attributes at;
    if (attribute(prim, "POSITION") < 0) fail(what + " has no POSITION attribute");
    int nc = 0;
    at.pos = readFloats(attribute(prim, "POSITION"), 3, 3, nc, what + " POSITION");
    at.nv = at.pos.size() / 3;
    auto read = [&](const char* name, int lo, int hi, int& comps, std::vector<float>& out) {
        if (attribute(prim, name) < 0) return;
        out = readFloats(attribute(prim, name), lo, hi, comps, what + " " + name);
        if (out.size() != at.nv * size_t(comps)) fail(what + ": " + name + " has a different vertex count than POSITION");
    };
    read("NORMAL", 3, 3, nc, at.nrm);
    read("TEXCOORD_0", 2, 2, nc, at.uv0);
    read("TEXCOORD_1", 2, 2, nc, at.uv1);
    read("COLOR_0", 3, 4, at.col_nc, at.col);
    return at;
}

// Stage 2: morph targets at the animated weights, else the mesh's default weights.
void GltfReader::applyMorphs(const tinygltf::Primitive& prim, const tinygltf::Mesh& gmesh, Attributes& at,
                             const std::string& what) const {
    const std::vector<double>& weights = has_weights_override_ ? weights_override_ : gmesh.weights;
    int nc = 0;
    for (size_t t = 0; t < prim.targets.size() && t < weights.size(); ++t) {
        const double w = weights[t];
        if (w == 0.0) continue;
        auto add = [&](const char* name, std::vector<float>& values) {
            auto it = prim.targets[t].find(name);
            if (it == prim.targets[t].end() || values.empty()) return;
            const std::vector<float> d = readFloats(it->second, 3, 3, nc, what + " morph target " + name);
            if (d.size() != values.size()) fail(what + ": morph target has a different vertex count");
            for (size_t i = 0; i < values.size(); ++i) values[i] += float(w) * d[i];
        };
        add("POSITION", at.pos);
        add("NORMAL", at.nrm);
    }
}

// The joint matrices of a skin in the pose being read: world * inverse bind.
std::vector<glm::dmat4> GltfReader::jointMatrices(int skin, const std::string& what) const {
    const tinygltf::Skin& s = model_.skins[size_t(skin)];
    std::vector<glm::dmat4> joint(s.joints.size(), glm::dmat4(1.0));
    std::vector<float> ibm;
    int nc = 0;
    if (s.inverseBindMatrices >= 0) {
        ibm = readFloats(s.inverseBindMatrices, 16, 16, nc, what + " inverseBindMatrices");
        if (ibm.size() < s.joints.size() * 16) fail(what + ": fewer inverse bind matrices than joints");
    }
    for (size_t j = 0; j < s.joints.size(); ++j) {
        const int node = s.joints[j];
        if (node < 0 || size_t(node) >= model_.nodes.size()) fail(what + ": skin joint node does not exist");
        glm::dmat4 inv(1.0);
        if (!ibm.empty()) inv = glm::dmat4(glm::make_mat4(&ibm[j * 16]));
        joint[j] = world_[size_t(node)] * inv;
    }
    return joint;
}

// Stage 3: per-vertex transforms of a skinned primitive (JOINTS_0/1 and WEIGHTS_0/1 blending the joint
// matrices); empty when the primitive is not skinned (the node's matrix applies).
std::vector<glm::dmat4> GltfReader::skinMatrices(const tinygltf::Primitive& prim, int skin, size_t nv,
                                                 const glm::dmat4& world, const std::string& what) const {
    if (skin < 0) return {};
    const std::vector<glm::dmat4> joint = jointMatrices(skin, what);
    std::vector<float> jw[2], ji[2];
    const char* jn[2] = {"JOINTS_0", "JOINTS_1"};
    const char* wn[2] = {"WEIGHTS_0", "WEIGHTS_1"};
    int nc = 0;
    for (int set = 0; set < 2; ++set) {
        if (attribute(prim, jn[set]) < 0 || attribute(prim, wn[set]) < 0) continue;
        if (size_t(attribute(prim, jn[set])) >= model_.accessors.size()) fail(what + ": " + jn[set] + "'s accessor does not exist");
        const tinygltf::Accessor& ja = model_.accessors[size_t(attribute(prim, jn[set]))];
        if (ja.normalized) fail(what + ": " + jn[set] + " must not be normalised");
        // glTF 2.0 3.7.3.1: joint indices are unsigned bytes or shorts (a FLOAT 3e38 became joint 0).
        if (ja.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ja.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)
            fail(what + ": " + jn[set] + " must be unsigned bytes or shorts");
        ji[set] = readFloats(attribute(prim, jn[set]), 4, 4, nc, what + " " + jn[set]);
        jw[set] = readFloats(attribute(prim, wn[set]), 4, 4, nc, what + " " + wn[set]);
        if (ji[set].size() != nv * 4 || jw[set].size() != nv * 4) fail(what + ": skin attributes have the wrong count");
    }
    if (ji[0].empty()) return {};
    std::vector<glm::dmat4> out(nv, glm::dmat4(0.0));
    for (size_t v = 0; v < nv; ++v) {
        double sum = 0.0;
        glm::dmat4 m(0.0);
        for (int set = 0; set < 2; ++set) {
            if (ji[set].empty()) continue;
            for (int k = 0; k < 4; ++k) {
                const double w = jw[set][v * 4 + size_t(k)];
                if (w <= 0.0) continue;
                const size_t j = size_t(ji[set][v * 4 + size_t(k)]);
                if (j >= joint.size()) fail(what + ": joint index " + std::to_string(j) + " out of range");
                m += joint[j] * w;
                sum += w;
            }
        }
        out[v] = sum > 0.0 ? m * (1.0 / sum) : world;
    }
    return out;
}

// Stage 4: the vertices in world space (positions, normals by the inverse transpose), texture
// coordinates and colours.
libtrace::Mesh GltfReader::assemble(const Attributes& at, const std::vector<glm::dmat4>& vertex_matrix,
                                    const glm::dmat4& world) {
    const size_t nv = at.nv;
    libtrace::Mesh part;
    part.positions.resize(nv);
    for (size_t v = 0; v < nv; ++v) {
        const glm::dmat4& m = vertex_matrix.empty() ? world : vertex_matrix[v];
        part.positions[v] = glm::dvec3(m * glm::dvec4(at.pos[3 * v], at.pos[3 * v + 1], at.pos[3 * v + 2], 1.0));
    }
    if (!at.nrm.empty()) {
        part.normals.resize(nv);
        for (size_t v = 0; v < nv; ++v) {
            const glm::dmat4& m = vertex_matrix.empty() ? world : vertex_matrix[v];
            const glm::dmat3 nm = glm::transpose(glm::inverse(glm::dmat3(m)));
            const glm::dvec3 n = nm * glm::dvec3(at.nrm[3 * v], at.nrm[3 * v + 1], at.nrm[3 * v + 2]);
            const double len = glm::length(n);
            part.normals[v] = len > 0.0 && std::isfinite(len) ? glm::vec3(n / len) : glm::vec3(0.0f);
        }
    }
    auto toVec2 = [nv](const std::vector<float>& f) {
        std::vector<glm::vec2> r;
        if (f.empty()) return r;
        r.resize(nv);
        for (size_t v = 0; v < nv; ++v) r[v] = glm::vec2(f[2 * v], f[2 * v + 1]);
        return r;
    };
    part.uv0 = toVec2(at.uv0);
    part.uv1 = toVec2(at.uv1);
    if (!at.col.empty()) {
        const size_t c = size_t(at.col_nc);
        part.colors.resize(nv);
        for (size_t v = 0; v < nv; ++v)
            part.colors[v] = glm::vec4(at.col[v * c], at.col[v * c + 1], at.col[v * c + 2], c == 4 ? at.col[v * 4 + 3] : 1.0f);
    }
    return part;
}

// Stage 5: triangles from the indices (or the vertex order) as a list, strip or fan; a mirroring
// transform flips the winding to keep counter-clockwise = outside.
void GltfReader::addTriangles(const tinygltf::Primitive& prim, int mode, bool mirrored, libtrace::Mesh& part,
                              const std::string& what) const {
    const size_t nv = part.positions.size();
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
        idx = readIndices(prim.indices, what + " indices");
        for (uint32_t i : idx)
            if (i >= nv)
                fail(what + ": index " + std::to_string(i) + " is out of range (" + std::to_string(nv) + " vertices)");
    } else {
        idx.resize(nv);
        for (size_t i = 0; i < nv; ++i) idx[i] = uint32_t(i);
    }
    auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
        if (mirrored) std::swap(b, c);
        part.triangles.emplace_back(a, b, c);
    };
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < idx.size(); i += 3) add(idx[i], idx[i + 1], idx[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t i = 0; i + 2 < idx.size(); ++i) {
            if (i % 2 == 0)
                add(idx[i], idx[i + 1], idx[i + 2]);
            else
                add(idx[i + 1], idx[i], idx[i + 2]);
        }
    } else {
        for (size_t i = 1; i + 1 < idx.size(); ++i) add(idx[0], idx[i], idx[i + 1]);
    }
}

// glTF stores positions as float32: far from the origin their steps are coarse. Where a primitive's extent
// spans fewer than 1000 of them the shape is already quantised in the file (a unit sphere at 1e7 is a
// box of 1-unit steps); the bake keeps what the file holds, and says so.
void GltfReader::warnPrecision(const Attributes& at, const std::string& what) {
    if (at.nv == 0) return;
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    double far = 0.0;
    for (size_t i = 0; i < at.nv; ++i)
        for (int c = 0; c < 3; ++c) {
            const double v = at.pos[i * 3 + size_t(c)];
            if (!std::isfinite(v)) return;  // refused elsewhere
            lo[c] = std::min(lo[c], v);
            hi[c] = std::max(hi[c], v);
            far = std::max(far, std::abs(v));
        }
    const double extent = std::max(hi.x - lo.x, std::max(hi.y - lo.y, hi.z - lo.z));
    const double step = far * std::ldexp(1.0, -23);  // float32 spacing at that magnitude (within 2x)
    if (!(extent > 0.0) || extent >= 1000.0 * step) return;
    std::ostringstream o;
    o.precision(3);
    o << what << " POSITION: values up to " << far << " from the origin, where float32 positions are about "
      << step << " apart; the primitive's extent " << extent << " spans only " << extent / step
      << " such steps, so its shape is quantised in the file itself (move it near the origin and place it "
         "with a node transform, which is kept in double)";
    out_.warnings.push_back(o.str());
}

void GltfReader::addPrimitive(const tinygltf::Primitive& prim, const tinygltf::Mesh& gmesh,
                              const glm::dmat4& world, int skin, const std::string& what) {
    ++out_.source_primitives;
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        ++out_.skipped_primitives;
        return;
    }
    Attributes at = readAttributes(prim, what);
    applyMorphs(prim, gmesh, at, what);
    warnPrecision(at, what);
    const std::vector<glm::dmat4> vertex_matrix = skinMatrices(prim, skin, at.nv, world, what);
    libtrace::Mesh part = assemble(at, vertex_matrix, world);
    const bool mirrored = vertex_matrix.empty() && glm::determinant(glm::dmat3(world)) < 0.0;
    addTriangles(prim, mode, mirrored, part, what);
    part.triangle_material.assign(part.triangles.size(), material(prim.material));
    out_.mesh.appendGeometry(part);
}

void GltfReader::visit(int node, const glm::dmat4& parent, int depth) {
    if (node < 0 || size_t(node) >= model_.nodes.size())
        fail("the scene refers to node " + std::to_string(node) + ", which does not exist");
    if (depth > 256) fail("the node hierarchy is deeper than 256 levels (a cycle?)");
    (void)parent;
    const tinygltf::Node& n = model_.nodes[size_t(node)];
    if (n.mesh >= 0) {
        if (size_t(n.mesh) >= model_.meshes.size())
            fail("node " + std::to_string(node) + " refers to a mesh that does not exist");
        const tinygltf::Mesh& m = model_.meshes[size_t(n.mesh)];
        int skin = n.skin;
        if (skin >= 0 && size_t(skin) >= model_.skins.size())
            fail("node " + std::to_string(node) + " refers to a skin that does not exist");
        has_weights_override_ = false;
        if (pose_) {
            auto it = pose_->find(node);
            if (it != pose_->end() && !it->second.weights.empty()) {
                weights_override_ = it->second.weights;
                has_weights_override_ = true;
            }
        }
        for (size_t p = 0; p < m.primitives.size(); ++p)
            addPrimitive(m.primitives[p], m, world_[size_t(node)], skin,
                         "mesh " + std::to_string(n.mesh) + " primitive " + std::to_string(p));
    }
    for (int c : n.children) visit(c, world_[size_t(node)], depth + 1);
}

void GltfReader::run() {
    computeWorldMatrices();
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
        int s = model_.defaultScene >= 0 && size_t(model_.defaultScene) < model_.scenes.size()
                    ? model_.defaultScene
                    : 0;
        roots = model_.scenes[size_t(s)].nodes;
    } else {
        std::set<int> children;
        for (const auto& n : model_.nodes)
            for (int c : n.children) children.insert(c);
        for (size_t n = 0; n < model_.nodes.size(); ++n)
            if (!children.count(int(n))) roots.push_back(int(n));
    }
    for (int r : roots) visit(r, glm::dmat4(1.0), 0);
    if (out_.mesh.materials.empty()) out_.mesh.materials.push_back(libtrace::Material{});
}


LoadedMesh loadGltf(const std::string& path) {
    return GltfAsset::open(path)->mesh(nullptr);
}

}  // namespace libbake
