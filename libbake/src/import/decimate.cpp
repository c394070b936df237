#include "libbake/decimate.h"

// OpenMesh's property containers copy a default-constructed element GCC 12 cannot prove initialised
// (-Wmaybe-uninitialized inside new_allocator.h, in OpenMesh's code, not ours).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModHausdorffT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalDeviationT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#pragma GCC diagnostic pop

#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>

#include "libbake/error.h"

namespace libbake {

namespace {

struct Traits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
    VertexAttributes(OpenMesh::Attributes::Status);
    EdgeAttributes(OpenMesh::Attributes::Status);
    FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
    HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};
using HalfEdgeMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// Vertices equal in position and every attribute are one (loaders that give each triangle its own
// corners, as STL does, would otherwise lock everything as a seam). Returns vertex -> welded id; `first`
// gets each id's first vertex.
std::vector<uint32_t> weldEqual(const libtrace::Mesh& m, std::vector<uint32_t>& first) {
    std::unordered_map<std::string, uint32_t> ids;
    ids.reserve(m.positions.size());
    std::vector<uint32_t> id(m.positions.size());
    std::string key;
    for (size_t v = 0; v < m.positions.size(); ++v) {
        key.assign(reinterpret_cast<const char*>(&m.positions[v]), sizeof(glm::dvec3));
        auto add = [&](const auto& attr) {
            if (!attr.empty()) key.append(reinterpret_cast<const char*>(&attr[v]), sizeof(attr[v]));
        };
        add(m.normals);
        add(m.uv0);
        add(m.uv1);
        add(m.colors);
        const auto [it, added] = ids.try_emplace(key, uint32_t(first.size()));
        if (added) first.push_back(uint32_t(v));
        id[v] = it->second;
    }
    return id;
}

// Welded ids sharing a position with another id: the two sides of an attribute seam.
std::vector<char> seamIds(const libtrace::Mesh& m, const std::vector<uint32_t>& first) {
    std::unordered_map<std::string, uint32_t> at;  // position -> count of ids there
    at.reserve(first.size());
    auto key = [&](uint32_t i) { return std::string(reinterpret_cast<const char*>(&m.positions[first[i]]), sizeof(glm::dvec3)); };
    for (uint32_t i = 0; i < first.size(); ++i) ++at[key(i)];
    std::vector<char> seam(first.size(), 0);
    for (uint32_t i = 0; i < first.size(); ++i) seam[i] = at[key(i)] > 1;
    return seam;
}

// The output mesh's vertex for welded id `i` (copied from its first source vertex on first use).
struct OutputVertices {
    const libtrace::Mesh& src;
    const std::vector<uint32_t>& first;
    libtrace::Mesh& out;
    std::vector<uint32_t> slot;
    uint32_t operator()(uint32_t i) {
        if (slot[i] != ~0u) return slot[i];
        const uint32_t v = first[i];
        slot[i] = uint32_t(out.positions.size());
        out.positions.push_back(src.positions[v]);
        if (!src.normals.empty()) out.normals.push_back(src.normals[v]);
        if (!src.uv0.empty()) out.uv0.push_back(src.uv0[v]);
        if (!src.uv1.empty()) out.uv1.push_back(src.uv1[v]);
        if (!src.colors.empty()) out.colors.push_back(src.colors[v]);
        return slot[i];
    }
};

// The source's triangles in OpenMesh's half-edge structure, on welded vertices (seams locked); the
// triangles it refuses are listed instead, by source index.
struct Structure {
    HalfEdgeMesh m;
    OpenMesh::VPropHandleT<uint32_t> vid;   // welded id of each vertex
    OpenMesh::FPropHandleT<uint32_t> fsrc;  // source triangle of each face
    std::vector<uint32_t> unstructured;
};

void buildStructure(const libtrace::Mesh& src, const std::vector<uint32_t>& id, const std::vector<uint32_t>& first,
                    const std::vector<char>& seam, Structure& st, DecimateResult& r) {
    HalfEdgeMesh& m = st.m;
    m.reserve(first.size(), src.triangles.size() * 3 / 2, src.triangles.size());
    m.add_property(st.vid);
    m.add_property(st.fsrc);
    std::vector<HalfEdgeMesh::VertexHandle> vh(first.size());
    for (uint32_t i = 0; i < first.size(); ++i) {
        const glm::dvec3& p = src.positions[first[i]];
        vh[i] = m.add_vertex(HalfEdgeMesh::Point(p.x, p.y, p.z));
        m.property(st.vid, vh[i]) = i;
        if (seam[i]) {
            m.status(vh[i]).set_locked(true);
            ++r.locked_seam_vertices;
        }
    }
    for (uint32_t k = 0; k < src.triangles.size(); ++k) {
        const glm::uvec3 t(id[src.triangles[k].x], id[src.triangles[k].y], id[src.triangles[k].z]);
        if (t.x == t.y || t.y == t.z || t.x == t.z) continue;  // no area between welded corners: dropped
        const auto f = m.add_face(vh[t.x], vh[t.y], vh[t.z]);
        if (f.is_valid()) m.property(st.fsrc, f) = k;
        else st.unstructured.push_back(k);
    }
    r.kept_unstructured = st.unstructured.size();
    m.update_face_normals();
}

// Refuses a collapse that leaves a face whose corner normals (the mesh's own, as the renderer
// interpolates them) stray from the face by more than the bound: the quadric and OpenMesh's normal
// deviation look at face normals only, so a flat face grid collapsed to its corners took the corners'
// normals, smoothed across the edge (a box's underside 37 degrees off, FlightHelmet's stand).
template <class MeshT>
class ModCornerNormalsT : public OpenMesh::Decimater::ModBaseT<MeshT> {
  public:
    DECIMATING_MODULE(ModCornerNormalsT, MeshT, CornerNormals);
    explicit ModCornerNormalsT(MeshT& m) : Base(m, true) {}
    void set(const std::vector<glm::vec3>* normals, OpenMesh::VPropHandleT<uint32_t> vid, const std::vector<uint32_t>* first,
             double max_deg) {
        normals_ = normals, vid_ = vid, first_ = first, min_cos_ = std::cos(max_deg * M_PI / 180.0);
    }
    float collapse_priority(const CollapseInfo& ci) override {
        const Mesh& m = Base::mesh();
        for (auto fh : m.vf_range(ci.v0)) {
            if (fh == ci.fl || fh == ci.fr) continue;  // these vanish
            typename Mesh::VertexHandle v[3];
            typename Mesh::Point p[3];
            int c = 0;
            for (auto vh : m.fv_range(fh)) {
                v[c] = vh == ci.v0 ? ci.v1 : vh;
                p[c] = vh == ci.v0 ? ci.p1 : m.point(vh);
                ++c;
            }
            const auto n = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
            const double len = n.norm();
            if (len == 0.0) continue;  // degenerate: OpenMesh's own checks refuse it
            for (int k = 0; k < 3; ++k) {
                const glm::vec3 vn = (*normals_)[(*first_)[m.property(vid_, v[k])]];
                const double d = (n[0] * vn.x + n[1] * vn.y + n[2] * vn.z) / (len * glm::length(vn));
                if (d < min_cos_) return float(Base::ILLEGAL_COLLAPSE);
            }
        }
        return float(Base::LEGAL_COLLAPSE);
    }

  private:
    const std::vector<glm::vec3>* normals_ = nullptr;
    OpenMesh::VPropHandleT<uint32_t> vid_;
    const std::vector<uint32_t>* first_ = nullptr;
    double min_cos_ = -1.0;
};

// Collapses until `want` faces remain or the bounds refuse every collapse left; how many were made.
uint64_t collapse(HalfEdgeMesh& m, const DecimateOptions& o, size_t want, const libtrace::Mesh& src,
                  OpenMesh::VPropHandleT<uint32_t> vid, const std::vector<uint32_t>& first) {
    OpenMesh::Decimater::DecimaterT<HalfEdgeMesh> dec(m);
    OpenMesh::Decimater::ModQuadricT<HalfEdgeMesh>::Handle quadric;
    dec.add(quadric);
    OpenMesh::Decimater::ModNormalDeviationT<HalfEdgeMesh>::Handle normal;
    if (o.max_normal_deviation_deg > 0.0) {
        dec.add(normal);
        dec.module(normal).set_normal_deviation(float(o.max_normal_deviation_deg));
    }
    ModCornerNormalsT<HalfEdgeMesh>::Handle corners;
    if (o.max_normal_deviation_deg > 0.0 && !src.normals.empty()) {
        dec.add(corners);
        dec.module(corners).set(&src.normals, vid, &first, o.max_normal_deviation_deg);
    }
    OpenMesh::Decimater::ModHausdorffT<HalfEdgeMesh>::Handle hausdorff;
    if (o.max_hausdorff > 0.0) {
        dec.add(hausdorff);
        dec.module(hausdorff).set_tolerance(float(o.max_hausdorff));
    }
    if (!dec.initialize()) throw Error(ErrorCode::Internal, "", "OpenMesh's decimater did not initialise");
    const uint64_t n = m.n_faces() > want ? dec.decimate_to_faces(0, want) : 0;
    m.garbage_collection();
    return n;
}

// What is left of the structure and the triangles it refused, as a mesh with the source's attributes.
void assemble(const libtrace::Mesh& src, const std::vector<uint32_t>& id, const std::vector<uint32_t>& first,
              const Structure& st, DecimateResult& r) {
    OutputVertices out{src, first, r.mesh, std::vector<uint32_t>(first.size(), ~0u)};
    const bool materials = !src.triangle_material.empty();
    for (const auto& f : st.m.faces()) {
        glm::uvec3 t;
        int c = 0;
        for (const auto& v : f.vertices()) t[c++] = out(st.m.property(st.vid, v));
        r.mesh.triangles.push_back(t);
        if (materials) r.mesh.triangle_material.push_back(src.triangle_material[st.m.property(st.fsrc, f)]);
    }
    for (uint32_t k : st.unstructured) {
        r.mesh.triangles.push_back({out(id[src.triangles[k].x]), out(id[src.triangles[k].y]), out(id[src.triangles[k].z])});
        if (materials) r.mesh.triangle_material.push_back(src.triangle_material[k]);
    }
    r.mesh.materials = src.materials;
    r.mesh.textures = src.textures;
    r.triangles = r.mesh.triangles.size();
}

}  // namespace

DecimateResult decimate(const libtrace::Mesh& src, const DecimateOptions& o) {
    if (!(o.target_ratio > 0.0 && o.target_ratio <= 1.0))
        throw Error(ErrorCode::Usage, "", "the decimation ratio must be above 0 and at most 1");
    if (!(o.max_normal_deviation_deg >= 0.0 && o.max_normal_deviation_deg <= 180.0) || !(o.max_hausdorff >= 0.0))
        throw Error(ErrorCode::Usage, "", "the decimation bounds must be 0 (none) or positive");
    static const bool quiet = [] {
        omerr().disable();  // add_face's "complex edge" lines: counted instead
        omlog().disable();
        return true;
    }();
    (void)quiet;
    DecimateResult r;
    r.source_triangles = src.triangles.size();
    std::vector<uint32_t> first;
    const std::vector<uint32_t> id = weldEqual(src, first);
    Structure st;
    buildStructure(src, id, first, seamIds(src, first), st, r);
    const size_t want_total = size_t(std::ceil(o.target_ratio * double(src.triangles.size())));
    const size_t want = want_total > st.unstructured.size() ? want_total - st.unstructured.size() : 0;
    r.collapses = collapse(st.m, o, want, src, st.vid, first);
    assemble(src, id, first, st, r);
    r.reached_target = r.triangles <= want_total;
    if (r.kept_unstructured)
        r.note = std::to_string(r.kept_unstructured) +
                 " triangles kept as they are (an edge of three or more triangles, a second fan at a vertex, or a "
                 "flipped neighbour: OpenMesh's half-edge structure cannot hold them)";
    if (!r.reached_target)
        r.note += std::string(r.note.empty() ? "" : "; ") + "stopped at " + std::to_string(r.triangles) + " of the " +
                  std::to_string(want_total) + " triangles asked for (" + std::to_string(r.locked_seam_vertices) +
                  " seam vertices locked; the normal-deviation and Hausdorff bounds refuse the rest)";
    return r;
}

}  // namespace libbake
