// STL in one pass. Binary when the file is exactly 84 + 50 n bytes for the n triangles its header counts
// (float32 corners); otherwise ASCII, which must start with "solid", hold facets of exactly three vertices
// ("facet normal ...", "outer loop", three "vertex x y z", "endloop", "endfacet") and end with "endsolid".
// OpenMesh, used before 2026-12-17, baked what it read of a truncated file and dropped a facet with -inf
// without a word. Corners are welded where they coincide exactly; no normals are made (facets are flat: the
// tracer uses the face normals).
#include <cstring>
#include <string_view>

#include "mesh_building.h"
#include "text_scan.h"

namespace libbake::detail {

namespace {

void readBinary(const std::string& bytes, uint32_t n, LoadedMesh& out) {
    libtrace::Mesh& m = out.mesh;
    Welder weld;
    for (uint32_t i = 0; i < n; ++i) {
        glm::uvec3 t;
        for (int k = 0; k < 3; ++k) {
            float v[3];
            std::memcpy(v, bytes.data() + 84 + size_t(i) * 50 + 12 + size_t(k) * 12, 12);
            t[k] = weld.add(m, glm::dvec3(v[0], v[1], v[2]));
        }
        m.triangles.push_back(t);
    }
    out.float32_positions = true;
}

void readAscii(const TextErrors& err, const std::string& bytes, LoadedMesh& out) {
    libtrace::Mesh& m = out.mesh;
    Welder weld;
    LineReader lines(bytes);
    std::vector<std::string_view> w;
    std::vector<uint32_t> corners;
    bool in_facet = false, closed = false;
    size_t facets = 0;
    for (std::string_view line; !closed && lines.next(line);) {
        splitWords(line, '\0', w);
        if (w.empty()) continue;
        const size_t n = lines.lineNumber();
        if (w[0] == "facet") {
            if (in_facet) err.corrupt(n, "a facet inside facet " + std::to_string(facets));
            in_facet = true;
            corners.clear();
        } else if (w[0] == "vertex") {
            if (!in_facet) err.corrupt(n, "a vertex outside a facet");
            if (w.size() != 4) err.corrupt(n, "a vertex of " + std::to_string(w.size() - 1) + " numbers, not 3");
            const std::string what = "facet " + std::to_string(facets) + "'s vertex";
            corners.push_back(weld.add(m, {err.finite(w[1], n, what), err.finite(w[2], n, what), err.finite(w[3], n, what)}));
        } else if (w[0] == "endfacet") {
            if (!in_facet) err.corrupt(n, "endfacet without a facet");
            if (corners.size() != 3)
                err.corrupt(n, "facet " + std::to_string(facets) + " has " + std::to_string(corners.size()) + " vertices (an STL facet has 3)");
            m.triangles.push_back({corners[0], corners[1], corners[2]});
            in_facet = false;
            ++facets;
        } else if (w[0] == "endsolid") {
            closed = true;
        }
    }
    if (in_facet || !closed)
        err.corrupt(0, "truncated ascii stl: " + std::to_string(facets) + " facets complete" +
                           (in_facet ? ", one open" : "") + (closed ? "" : ", no endsolid"));
    if (m.triangles.empty()) err.corrupt(0, "an STL file without facets");
}

}  // namespace

void readStl(const std::string& path, const std::string& bytes, LoadedMesh& out) {
    const TextErrors err{path};
    uint32_t n = 0;
    if (bytes.size() >= 84) std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() >= 84 && bytes.size() == 84 + 50 * uint64_t(n)) return readBinary(bytes, n, out);
    const size_t start = bytes.compare(0, 3, "\xef\xbb\xbf") == 0 ? 3 : 0;  // a UTF-8 byte-order mark
    if (bytes.compare(start, 5, "solid") != 0) {
        if (bytes.size() >= 84)
            err.corrupt(0, "truncated or corrupt binary stl: " + std::to_string(n) + " triangles need " +
                               std::to_string(84 + 50 * uint64_t(n)) + " bytes, the file has " + std::to_string(bytes.size()));
        err.corrupt(0, "not an STL file");
    }
    readAscii(err, bytes, out);
}

}  // namespace libbake::detail
