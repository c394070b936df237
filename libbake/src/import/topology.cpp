#include "libbake/topology.h"

// OpenMesh's property containers copy a default-constructed element GCC 12 cannot prove initialised
// (-Wmaybe-uninitialized inside new_allocator.h, in OpenMesh's code, not ours).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#pragma GCC diagnostic pop

#include <algorithm>
#include <array>
#include <cstring>
#include <string>
#include <numeric>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_group.h>

namespace libbake {

namespace {

using HalfEdgeMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// Vertices welded by exact position (-0 and +0 one position): index -> welded id.
std::vector<uint32_t> weld(const std::vector<glm::dvec3>& positions, std::vector<glm::dvec3>& welded) {
    struct Hash {
        size_t operator()(const std::array<uint64_t, 3>& k) const {
            return size_t(k[0] * 0x9E3779B97F4A7C15ull ^ (k[1] + 0x7F4A7C15ull) * 0xBF58476D1CE4E5B9ull ^ k[2] * 0x94D049BB133111EBull);
        }
    };
    std::unordered_map<std::array<uint64_t, 3>, uint32_t, Hash> ids;
    ids.reserve(positions.size());
    std::vector<uint32_t> out(positions.size());
    for (size_t i = 0; i < positions.size(); ++i) {
        std::array<uint64_t, 3> key{};
        for (int c = 0; c < 3; ++c) {
            const double v = positions[i][c] == 0.0 ? 0.0 : positions[i][c];
            std::memcpy(&key[size_t(c)], &v, sizeof v);
        }
        const auto [it, added] = ids.try_emplace(key, uint32_t(ids.size()));
        if (added) welded.push_back(positions[i]);
        out[i] = it->second;
    }
    return out;
}

struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    uint32_t find(uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void join(uint32_t a, uint32_t b) { parent[find(a)] = find(b); }
};

// Boundary loops and non-manifold vertices of the triangles OpenMesh's half-edge structure takes; the
// count of those it refuses (an edge of three triangles, a second fan at a vertex, a flipped neighbour).
void halfEdgeFigures(const std::vector<glm::uvec3>& tris, uint64_t vertex_count, Topology& t) {
    static const bool quiet = [] {
        omerr().disable();  // add_face's "complex edge" lines: counted here instead
        return true;
    }();
    (void)quiet;
    HalfEdgeMesh m;
    m.reserve(vertex_count, tris.size() * 3 / 2, tris.size());
    std::vector<HalfEdgeMesh::VertexHandle> v(vertex_count);
    for (auto& h : v) h = m.add_vertex(HalfEdgeMesh::Point(0, 0, 0));  // positions play no part in topology
    for (const glm::uvec3& f : tris)
        if (!m.add_face(v[f.x], v[f.y], v[f.z]).is_valid()) ++t.faces_not_in_half_edges;
    std::vector<char> seen(m.n_halfedges(), 0);
    for (const auto& h : m.halfedges()) {
        if (!h.is_boundary() || seen[size_t(h.idx())]) continue;
        ++t.boundary_loops;
        for (auto g = h; !seen[size_t(g.idx())]; g = g.next()) seen[size_t(g.idx())] = 1;
    }
    for (const auto& vh : m.vertices())
        if (!m.is_manifold(vh)) ++t.non_manifold_vertices;
}

// The triangles that span an area, once each (the first of the same three corners, either orientation).
// `kept`, when given, maps every input triangle to its kept copy's index (kNone: degenerate).
constexpr uint32_t kNone = ~0u;
std::vector<glm::uvec3> distinctTriangles(const std::vector<glm::uvec3>& triangles, const std::vector<uint32_t>& id,
                                          Topology& t, std::vector<uint32_t>* kept = nullptr) {
    std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> keys;  // sorted corners, index
    keys.reserve(triangles.size());
    for (uint32_t k = 0; k < triangles.size(); ++k) {
        const glm::uvec3& tri = triangles[k];
        std::array<uint32_t, 3> key{id[tri.x], id[tri.y], id[tri.z]};
        if (key[0] == key[1] || key[1] == key[2] || key[0] == key[2]) {
            ++t.degenerate_triangles;
            continue;
        }
        std::sort(key.begin(), key.end());
        keys.push_back({key, k});
    }
    tbb::parallel_sort(keys.begin(), keys.end());
    std::vector<uint32_t> first(triangles.size(), kNone);  // input index -> the input index kept for it
    for (size_t i = 0; i < keys.size(); ++i) {
        if (i > 0 && keys[i].first == keys[i - 1].first) {
            ++t.duplicate_triangles;
            first[keys[i].second] = first[keys[i - 1].second];
        } else {
            first[keys[i].second] = keys[i].second;
        }
    }
    std::vector<glm::uvec3> out;
    out.reserve(keys.size() - t.duplicate_triangles);
    std::vector<uint32_t> slot(kept ? triangles.size() : 0, kNone);
    for (uint32_t k = 0; k < triangles.size(); ++k) {
        if (first[k] != k) continue;
        if (kept) slot[k] = uint32_t(out.size());
        out.push_back(glm::uvec3(id[triangles[k].x], id[triangles[k].y], id[triangles[k].z]));
    }
    if (kept) {
        kept->assign(triangles.size(), kNone);
        for (uint32_t k = 0; k < triangles.size(); ++k)
            if (first[k] != kNone) (*kept)[k] = slot[first[k]];
    }
    return out;
}

// Edges from the triangles' half-edges sorted by edge: how many triangles use each, whether they run it
// opposite ways, and the pieces the triangles form through them. `piece_open`, when given, gets per
// triangle whether its piece has a boundary edge.
void edgeFigures(const std::vector<glm::uvec3>& tris, const std::vector<glm::dvec3>& p, Topology& t,
                 std::vector<uint8_t>* piece_open = nullptr) {
    struct Half {
        uint64_t edge;
        uint32_t tri, forward;
        bool operator<(const Half& o) const { return edge < o.edge || (edge == o.edge && tri < o.tri); }
    };
    std::vector<Half> halves(tris.size() * 3);
    tbb::parallel_for(size_t(0), tris.size(), [&](size_t k) {
        for (int c = 0; c < 3; ++c) {
            const uint32_t a = tris[k][c], b = tris[k][(c + 1) % 3];
            halves[3 * k + size_t(c)] = {(uint64_t(std::min(a, b)) << 32) | std::max(a, b), uint32_t(k), a < b ? 1u : 0u};
        }
    });
    tbb::parallel_sort(halves.begin(), halves.end());
    UnionFind pieces(tris.size());
    std::vector<char> open(tris.size(), 0);
    for (size_t i = 0; i < halves.size();) {
        size_t j = i;
        uint32_t forward = 0;
        for (; j < halves.size() && halves[j].edge == halves[i].edge; ++j) {
            forward += halves[j].forward;
            pieces.join(halves[j].tri, halves[i].tri);
        }
        const size_t n = j - i;
        ++t.edges;
        if (n == 1) {
            ++t.boundary_edges;
            open[halves[i].tri] = 1;
        } else if (n >= 3) {
            ++t.non_manifold_edges;
        } else if (forward != 1) {
            ++t.inconsistent_edges;
        }
        i = j;
    }
    // Per piece: open or not, and the volume it encloses (six times it: sum of a . (b x c), about the
    // first vertex, so a mesh far from the origin loses no precision).
    std::vector<char> root_open(tris.size(), 0), is_root(tris.size(), 0);
    std::vector<double> volume(tris.size(), 0.0);
    const glm::dvec3 o = p.empty() ? glm::dvec3(0.0) : p[0];
    for (uint32_t k = 0; k < tris.size(); ++k) {
        const uint32_t r = pieces.find(k);
        is_root[r] = 1;
        root_open[r] |= open[k];
        volume[r] += glm::dot(p[tris[k].x] - o, glm::cross(p[tris[k].y] - o, p[tris[k].z] - o));
    }
    for (uint32_t k = 0; k < tris.size(); ++k) {
        if (!is_root[k]) continue;
        ++t.components;
        t.open_components += root_open[k];
        t.inward_components += !root_open[k] && volume[k] < 0.0;
        t.signed_volume += volume[k] / 6.0;
    }
    if (piece_open) {
        piece_open->resize(tris.size());
        for (uint32_t k = 0; k < tris.size(); ++k) (*piece_open)[k] = uint8_t(root_open[pieces.find(k)]);
    }
}

}  // namespace

Topology topologyOf(const libtrace::Mesh& mesh) {
    Topology t;
    t.triangles = mesh.triangles.size();
    std::vector<glm::dvec3> positions;  // one per welded vertex
    const std::vector<uint32_t> id = weld(mesh.positions, positions);
    t.vertices = positions.size();
    const std::vector<glm::uvec3> tris = distinctTriangles(mesh.triangles, id, t);
    // OpenMesh's structure is built beside our edge count (each fills its own fields).
    Topology half_edge;
    tbb::task_group both;
    both.run([&] { halfEdgeFigures(tris, t.vertices, half_edge); });
    edgeFigures(tris, positions, t);
    both.wait();
    t.boundary_loops = half_edge.boundary_loops;
    t.non_manifold_vertices = half_edge.non_manifold_vertices;
    t.faces_not_in_half_edges = half_edge.faces_not_in_half_edges;
    return t;
}

std::vector<uint8_t> openTriangles(const libtrace::Mesh& mesh) {
    Topology t;
    std::vector<glm::dvec3> positions;
    const std::vector<uint32_t> id = weld(mesh.positions, positions);
    std::vector<uint32_t> kept;
    const std::vector<glm::uvec3> tris = distinctTriangles(mesh.triangles, id, t, &kept);
    std::vector<uint8_t> piece_open;
    edgeFigures(tris, positions, t, &piece_open);
    std::vector<uint8_t> out(mesh.triangles.size(), 0);
    for (size_t k = 0; k < out.size(); ++k)
        if (kept[k] != kNone) out[k] = piece_open[kept[k]];
    return out;
}

nlohmann::json Topology::toJson() const {
    return {{"vertices", vertices},
            {"triangles", triangles},
            {"edges", edges},
            {"boundary_edges", boundary_edges},
            {"boundary_loops", boundary_loops},
            {"non_manifold_edges", non_manifold_edges},
            {"non_manifold_vertices", non_manifold_vertices},
            {"inconsistent_edges", inconsistent_edges},
            {"degenerate_triangles", degenerate_triangles},
            {"duplicate_triangles", duplicate_triangles},
            {"components", components},
            {"open_components", open_components},
            {"faces_not_in_half_edges", faces_not_in_half_edges},
            {"signed_volume", signed_volume},
            {"inward_components", inward_components},
            {"closed", closed()},
            {"inside_out", insideOut()},
            {"consistently_oriented", consistent()},
            {"method", "OpenMesh " + std::to_string(OM_GET_VER) + "." + std::to_string(OM_GET_MAJ) +
                           " half-edges on vertices welded by position"}};
}

}  // namespace libbake
