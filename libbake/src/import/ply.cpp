// PLY in one pass, ASCII or binary of either byte order: the header's grammar ("ply", a format of version
// 1.0, elements with counts in range, properties of known types only after an element, "end_header"; in
// OpenMesh's reader, used before 2026-12-17, a property before any element was a SIGSEGV and a word among an
// ASCII body's numbers a hang), then the body with every value checked where it is read: the vertex
// element's x, y, z (finite), nx, ny, nz and red, green, blue (uchar 0-255, or float 0-1; finite), the face
// element's vertex_indices (or vertex_index) list of 3 to 65 536 indices that exist, a list's count and an
// index whole numbers whatever their type (4.5 is not 4); other elements and properties are skipped.
#include <cmath>
#include <cstring>
#include <map>
#include <string_view>

#include "mesh_building.h"
#include "text_scan.h"

namespace libbake::detail {

namespace {

struct PlyProperty {
    bool list = false;
    int bytes = 1;  // of a scalar, or of a list's items
    std::string name, type, count_type;
    bool floating = false, count_floating = false;
};
struct PlyElement {
    std::string name;
    int64_t count = 0;
    std::vector<PlyProperty> properties;
};
struct PlyHeader {
    bool ascii = false, big = false;
    std::vector<PlyElement> elements;
    size_t body = 0;
};

int typeBytes(std::string_view t) {
    static const std::map<std::string_view, int> sizes = {
        {"char", 1},   {"uchar", 1},   {"int8", 1},   {"uint8", 1},   {"short", 2},  {"ushort", 2},
        {"int16", 2},  {"uint16", 2},  {"int", 4},    {"uint", 4},    {"int32", 4},  {"uint32", 4},
        {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
    auto it = sizes.find(t);
    return it == sizes.end() ? 0 : it->second;
}

bool floatingType(std::string_view t) {
    return t == "float" || t == "float32" || t == "double" || t == "float64";
}

PlyProperty property(const TextErrors& err, const std::vector<std::string_view>& w, size_t n) {
    PlyProperty p;
    const bool list = w.size() > 1 && w[1] == "list";
    if (w.size() != (list ? 5u : 3u))
        err.corrupt(n, "a PLY property line of " + std::to_string(w.size()) + " words, not " + (list ? "5" : "3"));
    if (list) {
        p.list = true;
        p.count_type = std::string(w[2]);
        p.type = std::string(w[3]);
        if (!typeBytes(w[2]) || !typeBytes(w[3]))
            err.corrupt(n, "a PLY list property of unknown types " + quotedWord(p.count_type) + ", " + quotedWord(p.type));
        p.count_floating = floatingType(w[2]);
    } else {
        p.type = std::string(w[1]);
        if (!typeBytes(w[1])) err.corrupt(n, "a PLY property of unknown type " + quotedWord(p.type));
    }
    p.bytes = typeBytes(p.type);
    p.floating = floatingType(p.type);
    p.name = std::string(w.back());
    return p;
}

PlyHeader readHeader(const TextErrors& err, const std::string& bytes) {
    LineReader lines(bytes);
    std::string_view line;
    if (!lines.next(line) || line.substr(0, 3) != "ply") err.corrupt(0, "not a PLY file (no \"ply\" line)");
    PlyHeader h;
    bool format = false, end = false;
    std::vector<std::string_view> w;
    for (int k = 0; k < 10000 && lines.next(line); ++k) {
        splitWords(line, '\0', w);
        const size_t n = lines.lineNumber();
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
        if (w[0] == "end_header") {
            end = true;
            break;
        }
        if (w[0] == "format") {
            if (w.size() != 3) err.corrupt(n, "a PLY format line of " + std::to_string(w.size()) + " words, not 3");
            if (w[2] != "1.0") err.corrupt(n, "PLY format version " + quotedWord(std::string(w[2])) + " (1.0 is read)");
            h.ascii = w[1] == "ascii";
            h.big = w[1] == "binary_big_endian";
            if (!h.ascii && !h.big && w[1] != "binary_little_endian")
                err.corrupt(n, "unknown PLY format " + quotedWord(std::string(w[1])));
            format = true;
        } else if (w[0] == "element") {
            if (w.size() != 3) err.corrupt(n, "a PLY element line of " + std::to_string(w.size()) + " words, not 3");
            h.elements.push_back({std::string(w[1]), err.whole(w[2], n, 0, 0x7fffffff, "element " + quotedWord(std::string(w[1])) + "'s count"), {}});
        } else if (w[0] == "property") {
            if (h.elements.empty()) err.corrupt(n, "a property before any element in the PLY header");
            h.elements.back().properties.push_back(property(err, w, n));
        } else {
            err.corrupt(n, "unexpected PLY header line " + quotedWord(std::string(line)));
        }
    }
    if (!end || !format) err.corrupt(0, "PLY header without a format or end_header");
    if (h.elements.empty() || h.elements.front().name != "vertex" || h.elements.front().properties.size() < 3)
        err.corrupt(0, "PLY header without a first element vertex of x, y, z");
    h.body = lines.offset();
    // Every element needs at least a byte per property (ASCII: a digit and a separator): counts beyond the
    // file are refused before anything is reserved from them.
    uint64_t need = 0;
    for (const PlyElement& e : h.elements) {
        uint64_t per = 0;
        for (const PlyProperty& p : e.properties) per += h.ascii ? 2 : (p.list ? uint64_t(typeBytes(p.count_type)) : uint64_t(p.bytes));
        need += uint64_t(e.count) * std::max<uint64_t>(per, 1);
    }
    if (need > bytes.size() - h.body)
        err.corrupt(0, "truncated ply: the header's elements need at least " + std::to_string(need) + " bytes, " +
                           std::to_string(bytes.size() - h.body) + " follow it");
    return h;
}

double binaryValue(const std::string& bytes, size_t at, std::string_view type, bool big) {
    const int n = typeBytes(type);
    unsigned char b[8];
    for (int k = 0; k < n; ++k) b[k] = uint8_t(bytes[at + size_t(big ? n - 1 - k : k)]);
    auto as = [&](auto v) {
        std::memcpy(&v, b, sizeof v);
        return double(v);
    };
    if (type == "char" || type == "int8") return as(int8_t());
    if (type == "uchar" || type == "uint8") return as(uint8_t());
    if (type == "short" || type == "int16") return as(int16_t());
    if (type == "ushort" || type == "uint16") return as(uint16_t());
    if (type == "int" || type == "int32") return as(int32_t());
    if (type == "uint" || type == "uint32") return as(uint32_t());
    if (type == "float" || type == "float32") return as(float());
    return as(double());
}

// The body's values in order: ASCII (every element on a line of its own) or binary.
class Body {
  public:
    Body(const TextErrors& err, const std::string& bytes, const PlyHeader& h)
        : err_(err), bytes_(bytes), h_(h), lines_(bytes, h.body), at_(h.body) {}
    void startElement() {
        if (h_.ascii) word_ = words_.size();  // the next value starts a new line
    }
    // The next value (`type` in a binary body); the element's name and index for a truncated body.
    double next(std::string_view type, const PlyElement& e, int64_t i) {
        if (h_.ascii) {
            while (word_ >= words_.size()) {
                std::string_view line;
                if (!lines_.next(line)) cut(e, i);
                splitWords(line, '\0', words_);
                word_ = 0;
            }
            double v = 0.0;
            const Number kind = parseDecimal(words_[word_], v);
            if (kind == Number::NotANumber)
                err_.corrupt(lines_.lineNumber(), e.name + " " + std::to_string(i) + ": " + quotedWord(std::string(words_[word_])) +
                                                      " is not a decimal number");
            ++word_;
            return kind == Number::NotFinite ? INFINITY : v;
        }
        const size_t n = size_t(typeBytes(type));
        if (n > bytes_.size() - at_) cut(e, i);
        const double v = binaryValue(bytes_, at_, type, h_.big);
        at_ += n;
        return v;
    }

  private:
    [[noreturn]] void cut(const PlyElement& e, int64_t i) const {
        err_.corrupt(0, "truncated ply: " + e.name + " " + std::to_string(i) + " is cut short");
    }
    const TextErrors& err_;
    const std::string& bytes_;
    const PlyHeader& h_;
    LineReader lines_;
    std::vector<std::string_view> words_;
    size_t word_ = 0, at_ = 0;
};

struct VertexData {
    bool has_normal = false, has_color = false, color_float = false;
    std::vector<glm::vec3> normals, colors;
};

// One list property of element i: its count and items, whole numbers where they must be; a face's indices
// into `face` (checked against the vertices read).
void readList(const TextErrors& err, Body& body, const PlyElement& e, int64_t i, const PlyProperty& p, bool indices,
              size_t vertices, std::vector<uint32_t>& face) {
    int64_t items = 0;
    if (!wholeValue(body.next(p.count_type, e, i), 0, int64_t(kMaxFaceVertices), items))
        err.corrupt(0, e.name + " " + std::to_string(i) + ": a list count that is not a whole number from 0 to 65536");
    if (indices) face.clear();
    for (int64_t k = 0; k < items; ++k) {
        const double v = body.next(p.type, e, i);
        if (!indices) continue;
        int64_t index = 0;
        if (!wholeValue(v, 0, int64_t(vertices) - 1, index))
            err.corrupt(0, "face " + std::to_string(i) + " has an index that is not one of the " + std::to_string(vertices) +
                               " vertices (" + std::to_string(v) + ")");
        face.push_back(uint32_t(index));
    }
    if (indices && face.size() < 3) err.corrupt(0, "face " + std::to_string(i) + " has " + std::to_string(face.size()) + " vertices");
}

void readElement(const TextErrors& err, Body& body, const PlyElement& e, VertexData& vd, LoadedMesh& out) {
    libtrace::Mesh& m = out.mesh;
    const bool vertex = e.name == "vertex", faces = e.name == "face";
    std::vector<uint32_t> face;
    for (int64_t i = 0; i < e.count; ++i) {
        body.startElement();
        glm::dvec3 p(0.0);
        glm::vec3 n(0.0f), c(1.0f);
        for (const PlyProperty& prop : e.properties) {
            if (prop.list) {
                const bool indices = faces && (prop.name == "vertex_indices" || prop.name == "vertex_index");
                readList(err, body, e, i, prop, indices, m.positions.size(), face);
                if (indices) addFan(m, face);
                continue;
            }
            const double v = body.next(prop.type, e, i);
            if (!vertex) continue;
            const std::string& name = prop.name;
            const bool position = name == "x" || name == "y" || name == "z";
            const bool colour = name == "red" || name == "green" || name == "blue";
            if ((position || colour) && !std::isfinite(v))
                err.geometry("vertex " + std::to_string(i) + "'s " + name + " is not finite (NaN, Inf or beyond a double)");
            if (name == "x") p.x = v;
            else if (name == "y") p.y = v;
            else if (name == "z") p.z = v;
            else if (name == "nx") n.x = float(v);
            else if (name == "ny") n.y = float(v);
            else if (name == "nz") n.z = float(v);
            else if (name == "red") c.x = float(v);
            else if (name == "green") c.y = float(v);
            else if (name == "blue") c.z = float(v);
        }
        if (!vertex) continue;
        m.positions.push_back(p);
        if (vd.has_normal) vd.normals.push_back(n);
        if (vd.has_color) vd.colors.push_back(vd.color_float ? c : c / 255.0f);
    }
}

}  // namespace

void readPly(const std::string& path, const std::string& bytes, LoadedMesh& out) {
    const TextErrors err{path};
    const PlyHeader h = readHeader(err, bytes);
    libtrace::Mesh& m = out.mesh;
    VertexData vd;
    for (const PlyProperty& p : h.elements.front().properties) {
        if (p.name == "nx") vd.has_normal = true;
        if (p.name == "red") {
            vd.has_color = true;
            vd.color_float = p.floating;
        }
        if ((p.name == "x" || p.name == "y" || p.name == "z") && !h.ascii && (p.type == "float" || p.type == "float32"))
            out.float32_positions = true;
    }
    m.positions.reserve(size_t(h.elements.front().count));
    Body body(err, bytes, h);
    for (const PlyElement& e : h.elements) readElement(err, body, e, vd, out);
    if (vd.has_normal) {
        m.normals = vd.normals;
        normaliseNormals(m.normals);
    } else {
        computeNormals(m);
    }
    if (vd.has_color) setColours(m, vd.colors, 1.0f);
}

}  // namespace libbake::detail
