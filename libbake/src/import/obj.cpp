// OBJ in one pass, in double precision: "v x y z [w]" or "v x y z r g b [a]" (colour 0-1, or 0-255 when any
// exceeds 1), "vn x y z", "vt u [v [w]]" (checked, not used), faces "f i i/j i//k i/j/k" of 3 to 65 536
// vertices that exist before the face (negative: counted from the last). Normals are taken where every face
// vertex names one (the last one a vertex is given wins), else computed. Materials, groups, lines and
// points are not used. Every value is checked where it is read (a word among a vertex's numbers overflowed a
// heap buffer in OpenMesh's colour handling, used before 2026-12-17).
#include <cmath>
#include <string_view>

#include "mesh_building.h"
#include "text_scan.h"

namespace libbake::detail {

namespace {

struct ObjState {
    std::vector<glm::vec3> file_normals, colors;
    std::vector<int64_t> normal_of;  // per vertex: its vn, -1 none yet
    bool every_normal = true, any_color = false, color_255 = false;
    std::vector<uint32_t> face;
};

void readVertex(const TextErrors& err, const std::vector<std::string_view>& w, size_t line, libtrace::Mesh& m,
                ObjState& s) {
    const size_t k = w.size() - 1;
    if (k != 3 && k != 4 && k != 6 && k != 7) err.corrupt(line, "'v' with " + std::to_string(k) + " values (3, 4, 6 or 7)");
    const std::string what = "vertex " + std::to_string(m.positions.size() + 1);
    m.positions.push_back({err.finite(w[1], line, what), err.finite(w[2], line, what), err.finite(w[3], line, what)});
    glm::vec3 c(1.0f);
    if (k == 4) err.number(w[4], line, what);  // w, not used
    if (k >= 6) {  // "v x y z r g b" (and a fourth colour value after it)
        for (int i = 0; i < 3; ++i) c[i] = float(err.finite(w[size_t(4 + i)], line, what + "'s colour"));
        if (k == 7) err.finite(w[7], line, what + "'s colour");
        s.any_color = true;
    }
    if (c.x > 1.0f || c.y > 1.0f || c.z > 1.0f) s.color_255 = true;
    s.colors.push_back(c);
    s.normal_of.push_back(-1);
}

// One face: every reference checked against the vertices so far, its normal noted where it names one.
void readFace(const TextErrors& err, const std::vector<std::string_view>& w, size_t line, libtrace::Mesh& m,
              ObjState& s) {
    if (w.size() < 4) err.corrupt(line, "a face of " + std::to_string(w.size() - 1) + " vertices");
    if (w.size() - 1 > kMaxFaceVertices)
        err.corrupt(line, "a face of " + std::to_string(w.size() - 1) + " vertices (at most " +
                              std::to_string(kMaxFaceVertices) + ")");
    s.face.clear();
    const int64_t count = int64_t(m.positions.size());
    for (size_t k = 1; k < w.size(); ++k) {
        const std::string_view ref = w[k];
        const size_t slash = ref.find('/');
        const std::string_view first = ref.substr(0, slash);
        double v = 0.0;
        int64_t i = 0;
        if (parseDecimal(first, v) != Number::Ok || !wholeValue(v, -count, count, i) || i == 0)
            err.corrupt(line, "face vertex " + quotedWord(std::string(ref)) + " does not name one of the " +
                                  std::to_string(count) + " vertices before it");
        const size_t vi = size_t(i > 0 ? i - 1 : count + i);
        s.face.push_back(uint32_t(vi));
        const size_t second = slash == std::string_view::npos ? slash : ref.find('/', slash + 1);
        int64_t n = 0;
        if (second != std::string_view::npos && second + 1 < ref.size()) {
            const int64_t normals = int64_t(s.file_normals.size());
            double nv = 0.0;
            // A normal index that names no normal: this vertex has none (the mesh's are then computed).
            if (parseDecimal(ref.substr(second + 1), nv) != Number::Ok || !wholeValue(nv, -normals, normals, n)) n = 0;
        }
        const int64_t ni = n > 0 ? n - 1 : int64_t(s.file_normals.size()) + n;
        if (n != 0) s.normal_of[vi] = ni;
        else s.every_normal = false;
    }
    addFan(m, s.face);
}

}  // namespace

void readObj(const std::string& path, const std::string& bytes, LoadedMesh& out) {
    const TextErrors err{path, "corrupt obj: "};
    libtrace::Mesh& m = out.mesh;
    ObjState s;
    LineReader lines(bytes);
    std::vector<std::string_view> w;
    for (std::string_view line; lines.next(line);) {
        splitWords(line, '#', w);
        if (w.empty()) continue;
        const size_t n = lines.lineNumber();
        if (w[0] == "v") {
            readVertex(err, w, n, m, s);
        } else if (w[0] == "vn") {
            if (w.size() != 4) err.corrupt(n, "'vn' with " + std::to_string(w.size() - 1) + " values (3)");
            const std::string what = "normal " + std::to_string(s.file_normals.size() + 1);
            s.file_normals.push_back(glm::vec3(float(err.number(w[1], n, what)), float(err.number(w[2], n, what)),
                                               float(err.number(w[3], n, what))));
        } else if (w[0] == "vt") {
            if (w.size() < 2 || w.size() > 4) err.corrupt(n, "'vt' with " + std::to_string(w.size() - 1) + " values (1 to 3)");
            for (size_t k = 1; k < w.size(); ++k) err.number(w[k], n, "texture coordinate");
        } else if (w[0] == "f") {
            readFace(err, w, n, m, s);
        }
    }
    if (s.every_normal && !s.file_normals.empty()) {
        m.normals.assign(m.positions.size(), glm::vec3(0.0f));
        for (size_t v = 0; v < m.positions.size(); ++v)
            if (s.normal_of[v] >= 0) m.normals[v] = s.file_normals[size_t(s.normal_of[v])];
        normaliseNormals(m.normals);
    } else {
        computeNormals(m);
    }
    if (s.any_color) setColours(m, s.colors, s.color_255 ? 255.0f : 1.0f);
}

}  // namespace libbake::detail
