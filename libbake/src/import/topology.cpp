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
#include <cmath>
#include <functional>
#include <cstring>
#include <string>
#include <numeric>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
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

// Per distinct triangle: whether its piece is open, and whether it is inside out.
struct PieceFlags {
    std::vector<uint8_t> open, inside_out;
};

// The winding number about `q` of the triangles of `tris` whose piece root is not `skip` and is judged
// (`counted`): the sum of their signed solid angles over 4 pi (Van Oosterom and Strackee's formula), 1
// inside a closed outward piece, 0 outside every piece.
double windingNumber(const glm::dvec3& q, const std::vector<glm::uvec3>& tris, const std::vector<glm::dvec3>& p,
                     const std::vector<uint32_t>& root, const std::vector<char>& counted, uint32_t skip) {
    return tbb::parallel_reduce(
               tbb::blocked_range<size_t>(0, tris.size(), 4096), 0.0,
               [&](const tbb::blocked_range<size_t>& r, double sum) {
                   for (size_t k = r.begin(); k < r.end(); ++k) {
                       if (root[k] == skip || !counted[root[k]]) continue;
                       const glm::dvec3 a = p[tris[k].x] - q, b = p[tris[k].y] - q, c = p[tris[k].z] - q;
                       const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
                       const double num = glm::dot(a, glm::cross(b, c));
                       const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
                       sum += 2.0 * std::atan2(num, den);
                   }
                   return sum;
               },
               std::plus<double>()) /
           (4.0 * M_PI);
}

// Closed, consistently oriented pieces enclosing a negative volume that lie inside no other piece: inside
// out (the inner wall of a hollow shell lies inside its outer wall and is not). The point tested is just
// behind the piece's largest triangle, on the side its winding calls inside. Judged largest piece first
// while the work (pieces x triangles) stays under 1e8 solid angles (about a second); a piece left
// unjudged is not called inside out.
std::vector<char> insideOutPieces(const std::vector<glm::uvec3>& tris, const std::vector<glm::dvec3>& p,
                                  const std::vector<uint32_t>& root, const std::vector<char>& closed,
                                  const std::vector<double>& volume) {
    std::vector<char> out(tris.size(), 0);
    std::vector<uint32_t> largest(tris.size(), kNone), size(tris.size(), 0);
    std::vector<double> best(tris.size(), -1.0);
    for (uint32_t k = 0; k < tris.size(); ++k) {
        const uint32_t r = root[k];
        ++size[r];
        const double area = glm::length(glm::cross(p[tris[k].y] - p[tris[k].x], p[tris[k].z] - p[tris[k].x]));
        if (area > best[r]) best[r] = area, largest[r] = k;
    }
    std::vector<uint32_t> candidates;
    for (uint32_t r = 0; r < tris.size(); ++r)
        if (size[r] && closed[r] && volume[r] < 0.0 && best[r] > 0.0) candidates.push_back(r);
    std::sort(candidates.begin(), candidates.end(), [&](uint32_t a, uint32_t b) { return size[a] > size[b]; });
    double work = 0.0;
    for (uint32_t r : candidates) {
        work += double(tris.size());
        if (work > 1e8) break;
        const glm::uvec3 t = tris[largest[r]];
        const glm::dvec3 n = glm::cross(p[t.y] - p[t.x], p[t.z] - p[t.x]);
        // Behind the triangle (against its winding's normal) by a thousandth of its size.
        const glm::dvec3 q = (p[t.x] + p[t.y] + p[t.z]) / 3.0 - glm::normalize(n) * (1e-3 * std::sqrt(glm::length(n)));
        out[r] = std::abs(windingNumber(q, tris, p, root, closed, r)) < 0.5;
    }
    return out;
}

// Edges from the triangles' half-edges sorted by edge: how many triangles use each, whether they run it
// opposite ways, and the pieces the triangles form through them. `flags`, when given, gets per triangle
// whether its piece has a boundary edge and whether it is inside out (insideOutPieces).
void edgeFigures(const std::vector<glm::uvec3>& tris, const std::vector<glm::dvec3>& p, Topology& t,
                 PieceFlags* flags = nullptr) {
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
    std::vector<char> open(tris.size(), 0), odd(tris.size(), 0);  // odd: on a non-manifold or flipped edge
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
            odd[halves[i].tri] = 1;
        } else if (forward != 1) {
            ++t.inconsistent_edges;
            odd[halves[i].tri] = 1;
        }
        i = j;
    }
    // Per piece: open or not, and the volume it encloses (six times it: sum of a . (b x c), about the
    // first vertex, so a mesh far from the origin loses no precision).
    std::vector<char> root_open(tris.size(), 0), root_odd(tris.size(), 0), is_root(tris.size(), 0);
    std::vector<double> volume(tris.size(), 0.0);
    std::vector<uint32_t> root(tris.size());
    const glm::dvec3 o = p.empty() ? glm::dvec3(0.0) : p[0];
    for (uint32_t k = 0; k < tris.size(); ++k) {
        const uint32_t r = root[k] = pieces.find(k);
        is_root[r] = 1;
        root_open[r] |= open[k];
        root_odd[r] |= odd[k];
        volume[r] += glm::dot(p[tris[k].x] - o, glm::cross(p[tris[k].y] - o, p[tris[k].z] - o));
    }
    // Closed and consistently oriented pieces: what encloses a volume with a sign to trust.
    std::vector<char> closed(tris.size(), 0);
    for (uint32_t k = 0; k < tris.size(); ++k) closed[k] = is_root[k] && !root_open[k] && !root_odd[k];
    const std::vector<char> inside_out = insideOutPieces(tris, p, root, closed, volume);
    for (uint32_t k = 0; k < tris.size(); ++k) {
        if (!is_root[k]) continue;
        ++t.components;
        t.open_components += root_open[k];
        t.inward_components += !root_open[k] && volume[k] < 0.0;
        t.inside_out_components += inside_out[k];
        t.signed_volume += volume[k] / 6.0;
    }
    if (flags) {
        flags->open.resize(tris.size());
        flags->inside_out.resize(tris.size());
        for (uint32_t k = 0; k < tris.size(); ++k) {
            flags->open[k] = uint8_t(root_open[root[k]]);
            flags->inside_out[k] = uint8_t(inside_out[root[k]]);
        }
    }
}

// Whether input triangle `a` (corners through `id`) runs its corners the way welded triangle `b` does.
bool sameWinding(const glm::uvec3& a, const glm::uvec3& b, const std::vector<uint32_t>& id) {
    const glm::uvec3 w(id[a.x], id[a.y], id[a.z]);
    return w == b || w == glm::uvec3(b.y, b.z, b.x) || w == glm::uvec3(b.z, b.x, b.y);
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

TrianglePieces trianglePieces(const libtrace::Mesh& mesh) {
    Topology t;
    std::vector<glm::dvec3> positions;
    const std::vector<uint32_t> id = weld(mesh.positions, positions);
    std::vector<uint32_t> kept;
    const std::vector<glm::uvec3> tris = distinctTriangles(mesh.triangles, id, t, &kept);
    PieceFlags flags;
    edgeFigures(tris, positions, t, &flags);
    TrianglePieces out;
    out.open.assign(mesh.triangles.size(), 0);
    out.inside_out.assign(mesh.triangles.size(), 0);
    for (size_t k = 0; k < mesh.triangles.size(); ++k)
        if (kept[k] != kNone) {
            out.open[k] = flags.open[kept[k]];
            // A duplicate wound the other way than its first copy is not that copy's winding.
            out.inside_out[k] = flags.inside_out[kept[k]] && sameWinding(mesh.triangles[k], tris[kept[k]], id);
        }
    return out;
}

std::vector<uint8_t> openTriangles(const libtrace::Mesh& mesh) { return trianglePieces(mesh).open; }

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
            {"inside_out_components", inside_out_components},
            {"closed", closed()},
            {"inside_out", insideOut()},
            {"consistently_oriented", consistent()},
            {"method", "OpenMesh " + std::to_string(OM_GET_VER) + "." + std::to_string(OM_GET_MAJ) +
                           " half-edges on vertices welded by position"}};
}

}  // namespace libbake
