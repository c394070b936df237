// OBJ, PLY, OFF and STL, read here in double precision: OpenMesh's readers (used before) went through
// float32 whatever the file held, so a unit sphere 1e7 from the origin became a box. Each file is checked
// first (check*: counts in range and fitting the file, numbers where numbers belong, indices that exist;
// every input that once crashed or hung a reader is kept in tests/regressions), then read. Faces of more
// than three vertices become fans; vertices without normals get the normalised sum of their faces' unit
// normals (STL: none, its facets are flat); vertex colours (OBJ's and OFF's 0-1 or 0-255, PLY's uchar or
// float) are sRGB and stored linear. Binary STL, binary OFF and PLY's float properties hold float32: the
// mesh says so (LoadedMesh::float32_positions), and loadMesh warns where that quantises the shape.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "libbake/error.h"
#include "libbake/load_mesh.h"

namespace libbake {

namespace {

[[noreturn]] void corrupt(const std::string& path, const std::string& why) {
    throw Error(ErrorCode::InputCorrupt, path, why);
}

// A count from a header: a whole number from 0 to 2^31 - 1.
long headerCount(const std::string& word, const std::string& path, const std::string& what) {
    size_t used = 0;
    long v = -1;
    try {
        v = std::stol(word, &used);
    } catch (const std::exception&) {
        corrupt(path, what + " '" + word + "' is not a count");
    }
    if (used != word.size() || v < 0 || v > 0x7fffffffL) corrupt(path, what + " " + word + " is out of range");
    return v;
}

// The text of a file's non-empty, non-comment lines (OFF: '#' comments).
std::vector<std::string> dataLines(std::istream& f, bool hash_comments, size_t limit) {
    std::vector<std::string> out;
    for (std::string raw; out.size() < limit && std::getline(f, raw);) {
        const std::string text = hash_comments ? raw.substr(0, raw.find('#')) : raw;
        if (text.find_first_not_of(" \t\r") != std::string::npos) out.push_back(text);
    }
    return out;
}

// OFF checked before it is read (OpenMesh's reader, used before, hung on a face of -1 or 1e11 vertices
// and allocated from counts it had not checked): the counts, every vertex finite, every face 3 to 65536 indices in range.
void checkOff(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::vector<std::string> words;
    std::string text;
    bool header = false;
    while (words.size() < 3 && std::getline(f, text)) {
        std::istringstream ls(text.substr(0, text.find('#')));
        // The keyword's line holds the keyword only; the counts follow on the next line.
        const bool keyword_line = !header;
        for (std::string w; ls >> w;) {
            if (!header) {
                // The keyword exactly: [ST][C][N]OFF (4D and nOFF are not read).
                static const std::set<std::string> keywords = {"OFF",   "COFF",   "NOFF",   "CNOFF",
                                                               "STOFF", "STCOFF", "STNOFF", "STCNOFF"};
                if (!keywords.count(w)) corrupt(path, "not an OFF file: the first word is '" + w.substr(0, 20) + "'");
                header = true;
                std::string more;
                if (keyword_line && ls >> more && more != "BINARY")
                    corrupt(path, "the OFF keyword's line holds more than the keyword (the counts go on the next line)");
                if (more == "BINARY") return;
            } else if (w == "BINARY") {
                return;  // binary OFF: checked as it is read (readOffBinary)
            } else {
                words.push_back(w);
            }
        }
    }
    if (!header || words.size() < 3)
        corrupt(path, "not an OFF file: no \"OFF\" and vertex, face and edge counts");
    if (words.size() > 3) corrupt(path, "the OFF counts' line holds more than the three counts");
    const long nv = headerCount(words[0], path, "vertex count"), nf = headerCount(words[1], path, "face count");
    headerCount(words[2], path, "edge count");
    std::error_code ec;
    const uint64_t bytes = std::filesystem::file_size(path, ec);
    if (uint64_t(nv) * 6 + uint64_t(nf) * 8 > bytes)
        corrupt(path, "truncated off: " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                          " faces cannot fit in " + std::to_string(bytes) + " bytes");
    const std::vector<std::string> lines = dataLines(f, true, size_t(nv + nf));
    if (lines.size() < size_t(nv + nf)) corrupt(path, "truncated off: fewer lines than the header's counts");
    for (long i = 0; i < nv; ++i) {
        std::istringstream ls(lines[size_t(i)]);
        double c[3];
        for (double& x : c) {
            std::string w;
            char* end = nullptr;
            if (!(ls >> w) || (x = std::strtod(w.c_str(), &end), end != w.c_str() + w.size()))
                corrupt(path, "vertex " + std::to_string(i) + " is not three numbers");
        }
        if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
            throw Error(ErrorCode::BadGeometry, path, "vertex " + std::to_string(i) + " is not finite (NaN, Inf or beyond a double)");
    }
    for (long i = 0; i < nf; ++i) {
        std::istringstream ls(lines[size_t(nv + i)]);
        long k = -1;
        if (!(ls >> k) || k < 3 || k > 65536)
            corrupt(path, "face " + std::to_string(i) + " has " + std::to_string(k) + " vertices (3 to 65536)");
        for (long j = 0; j < k; ++j) {
            long v = -1;
            if (!(ls >> v) || v < 0 || v >= nv)
                corrupt(path, "face " + std::to_string(i) + " has an index out of range (" + std::to_string(nv) + " vertices)");
        }
    }
}

// OBJ checked before it is read (a word among a vertex's numbers overflowed a heap buffer in OpenMesh's
// colour handling, used before): "v" lines are 3, 4, 6 or 7 numbers, "vn" 3, "vt" 1 to 3, faces at least 3 references
// "i", "i/j", "i//k" or "i/j/k" to existing vertices (negative: from the end); other keywords are left to
// the reader.
void checkObj(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    long vertices = 0, n = 0;
    auto number = [](const std::string& w) {
        char* end = nullptr;
        std::strtod(w.c_str(), &end);
        return !w.empty() && end == w.c_str() + w.size();
    };
    for (std::string line; std::getline(f, line);) {
        ++n;
        const std::string text = line.substr(0, line.find('#'));
        std::istringstream ls(text);
        std::string key;
        if (!(ls >> key)) continue;
        std::vector<std::string> words;
        for (std::string w; ls >> w;) words.push_back(w);
        auto bad = [&](const std::string& why) { corrupt(path, "corrupt obj: line " + std::to_string(n) + ": " + why); };
        if (key == "v" || key == "vn" || key == "vt") {
            const size_t k = words.size();
            const bool ok = key == "v" ? (k == 3 || k == 4 || k == 6 || k == 7) : key == "vn" ? k == 3 : (k >= 1 && k <= 3);
            if (!ok) bad("'" + key + "' with " + std::to_string(k) + " values");
            for (const std::string& w : words)
                if (!number(w)) bad("'" + w.substr(0, 20) + "' is not a number");
            if (key == "v") ++vertices;
        } else if (key == "f") {
            if (words.size() < 3) bad("a face of " + std::to_string(words.size()) + " vertices");
            for (const std::string& w : words) {
                const std::string first = w.substr(0, w.find('/'));
                long i = 0;
                try {
                    size_t used = 0;
                    i = std::stol(first, &used);
                    if (used != first.size()) i = 0;
                } catch (const std::exception&) {
                    i = 0;
                }
                if (i == 0 || i > vertices || -i > vertices)
                    bad("face vertex '" + w.substr(0, 20) + "' does not name one of the " + std::to_string(vertices) + " vertices before it");
            }
        }
    }
}

// STL checked before it is read (OpenMesh, used before, baked what it read of a truncated file and
// dropped a facet with -inf without a word): a binary file must be 84 + 50 n bytes for its n triangles; an ASCII one must close
// every facet and the solid, with finite vertices.
void checkStl(const std::string& path) {
    std::error_code ec;
    const uint64_t bytes = std::filesystem::file_size(path, ec);
    std::ifstream f(path, std::ios::binary);
    char head[84] = {0};
    f.read(head, sizeof head);
    const std::string start(head, size_t(std::max<std::streamsize>(f.gcount(), 0)));
    uint32_t n = 0;
    if (start.size() == 84) std::memcpy(&n, head + 80, 4);
    const bool binary = start.size() == 84 && bytes == 84 + 50 * uint64_t(n);
    if (binary) return;
    if (start.compare(0, 5, "solid") != 0) {
        if (start.size() == 84)
            corrupt(path, "truncated or corrupt binary stl: " + std::to_string(n) + " triangles need " +
                              std::to_string(84 + 50 * uint64_t(n)) + " bytes, the file has " + std::to_string(bytes));
        corrupt(path, "not an STL file");
    }
    f.seekg(0);
    uint64_t facets = 0, ends = 0, vertices = 0;
    bool closed = false;
    for (std::string line; std::getline(f, line);) {
        std::istringstream ls(line);
        std::string key;
        ls >> key;
        if (key == "facet") ++facets;
        else if (key == "endfacet") ++ends;
        else if (key == "endsolid") closed = true;
        else if (key == "vertex") {
            ++vertices;
            for (int c = 0; c < 3; ++c) {
                std::string w;
                char* end = nullptr;
                double x = 0.0;
                if (!(ls >> w) || (x = std::strtod(w.c_str(), &end), end != w.c_str() + w.size()))
                    corrupt(path, "vertex " + std::to_string(vertices - 1) + " is not three numbers");
                if (!std::isfinite(x))
                    throw Error(ErrorCode::BadGeometry, path,
                                "vertex " + std::to_string(vertices - 1) + " is not finite (NaN, Inf or beyond a double)");
            }
        }
    }
    if (!closed || facets != ends || vertices != 3 * facets)
        corrupt(path, "truncated ascii stl: " + std::to_string(ends) + " of " + std::to_string(facets) +
                          " facets complete" + (closed ? "" : ", no endsolid"));
}

struct PlyProperty {
    bool list = false;
    int bytes = 1;  // of a scalar, or of a list's items
    std::string name, type, count_type;  // type: of the scalar or the items; count_type: a list's count
};
struct PlyElement {
    std::string name;
    long count = 0;
    std::vector<PlyProperty> properties;
};

struct PlyHeader {
    std::string format;  // ascii, binary_little_endian, binary_big_endian
    std::vector<PlyElement> elements;
    uint64_t body = 0;   // the body's first byte
};

int plyTypeBytes(const std::string& t) {
    static const std::map<std::string, int> sizes = {
        {"char", 1},   {"uchar", 1},   {"int8", 1},   {"uint8", 1},   {"short", 2},  {"ushort", 2},
        {"int16", 2},  {"uint16", 2},  {"int", 4},    {"uint", 4},    {"int32", 4},  {"uint32", 4},
        {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
    auto it = sizes.find(t);
    return it == sizes.end() ? 0 : it->second;
}

// Every element's lines of an ASCII PLY body: the numbers its properties need, a list's count 0 to 65536
// (OpenMesh's reader, used before, looped forever on a word where it expects a number).
void checkPlyAscii(std::istream& f, const std::vector<PlyElement>& elements, const std::string& path) {
    std::string line;
    for (const PlyElement& e : elements)
        for (long i = 0; i < e.count; ++i) {
            do {
                if (!std::getline(f, line)) corrupt(path, "truncated ply: fewer lines than the header's elements");
            } while (line.find_first_not_of(" \t\r") == std::string::npos);
            std::istringstream ls(line);
            auto number = [&](double& v) {
                std::string w;
                char* end = nullptr;
                return ls >> w && (v = std::strtod(w.c_str(), &end), end == w.c_str() + w.size());
            };
            for (const PlyProperty& p : e.properties) {
                double v = 0.0;
                if (!number(v)) corrupt(path, e.name + " " + std::to_string(i) + ": not the numbers its properties need");
                if (!p.list) continue;
                if (v < 0 || v > 65536 || v != std::floor(v)) corrupt(path, e.name + " " + std::to_string(i) + ": a list of " + std::to_string(v) + " items");
                const long items = long(v);
                for (long k = 0; k < items; ++k)
                    if (!number(v)) corrupt(path, e.name + " " + std::to_string(i) + ": a list shorter than its count");
            }
        }
}

// A PLY file checked before it is read (in OpenMesh's reader, used before, a property before any element
// was a SIGSEGV, a word among an ASCII body's numbers a hang): "ply", a format, elements with counts in range, properties of known types
// only after an element, "end_header"; the counts must fit the bytes that follow, and an ASCII body must
// hold every element's numbers.
PlyHeader checkPly(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string line;
    if (!std::getline(f, line) || line.substr(0, 3) != "ply") corrupt(path, "not a PLY file (no \"ply\" line)");
    bool ascii = false, format = false, end = false;
    std::string kind_read;
    std::vector<PlyElement> elements;
    for (int n = 0; n < 10000 && std::getline(f, line); ++n) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream ls(line);
        std::string key;
        ls >> key;
        if (key == "end_header") {
            end = true;
            break;
        }
        if (key.empty() || key == "comment" || key == "obj_info") continue;
        // Each line exactly the words it has (OpenMesh's header reader crashed on stray ones).
        std::vector<std::string> words{key};
        for (std::string w; ls >> w;) words.push_back(w);
        ls.clear();
        ls.str(line);
        ls >> key;
        const size_t want = key == "format" || key == "element" ? 3 : key == "property" ? (words.size() > 1 && words[1] == "list" ? 5 : 3) : words.size();
        if (words.size() != want) corrupt(path, "PLY header line '" + line.substr(0, 40) + "' has " + std::to_string(words.size()) + " words, not " + std::to_string(want));
        if (key == "format") {
            std::string kind, version;
            ls >> kind >> version;
            if (version != "1.0") corrupt(path, "PLY format version '" + version.substr(0, 20) + "' (1.0 is read)");
            ascii = kind == "ascii";
            kind_read = kind;
            format = ascii || kind == "binary_little_endian" || kind == "binary_big_endian";
            if (!format) corrupt(path, "unknown PLY format '" + kind.substr(0, 30) + "'");
        } else if (key == "element") {
            std::string name, c;
            ls >> name >> c;
            elements.push_back({name, headerCount(c, path, "element " + name.substr(0, 30) + " count"), {}});
        } else if (key == "property") {
            if (elements.empty()) corrupt(path, "a property before any element in the PLY header");
            std::string type, item, name;
            ls >> type;
            PlyProperty p;
            if (type == "list") {
                ls >> type >> item;
                p.list = true;
                if (!plyTypeBytes(type) || !plyTypeBytes(item))
                    corrupt(path, "a PLY list property of unknown types '" + type.substr(0, 20) + "', '" + item.substr(0, 20) + "'");
                p.bytes = plyTypeBytes(item);
                p.count_type = type;
                type = item;
            } else {
                p.bytes = plyTypeBytes(type);
                if (!p.bytes) corrupt(path, "a PLY property of unknown type '" + type.substr(0, 30) + "'");
            }
            if (!(ls >> name)) corrupt(path, "a PLY property without a name");
            p.name = name;
            p.type = type;
            elements.back().properties.push_back(p);
        } else {
            corrupt(path, "unexpected PLY header line '" + line.substr(0, 40) + "'");
        }
    }
    if (!end || !format) corrupt(path, "PLY header without a format or end_header");
    if (elements.empty() || elements.front().name != "vertex" || elements.front().properties.size() < 3)
        corrupt(path, "PLY header without a first element vertex of x, y, z");
    uint64_t count = 0, min_bytes = 0;
    for (const PlyElement& e : elements) {
        count += uint64_t(e.count);
        uint64_t per = 0;
        for (const PlyProperty& p : e.properties) per += p.list ? 1 : uint64_t(p.bytes);
        min_bytes += uint64_t(e.count) * std::max<uint64_t>(per, 1);
    }
    const std::streampos body = f.tellg();
    std::error_code ec;
    const uint64_t bytes = std::filesystem::file_size(path, ec);
    const uint64_t left = body >= 0 && uint64_t(body) <= bytes ? bytes - uint64_t(body) : 0;
    if ((ascii ? count * 2 : min_bytes) > left)
        corrupt(path, "truncated ply: the header's " + std::to_string(count) + " elements cannot fit in " +
                          std::to_string(left) + " bytes");
    if (ascii) checkPlyAscii(f, elements, path);
    return {kind_read, elements, uint64_t(body)};
}

// ---- the readers ----

// The words of a line (whitespace between them, as the checks' stream reads split them; a '#' starts a
// comment when `hash`).
std::vector<std::string_view> words(std::string_view line, bool hash) {
    if (hash) line = line.substr(0, line.find('#'));
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        size_t j = i;
        while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
        if (j > i) out.push_back(line.substr(i, j - i));
        i = j;
    }
    return out;
}

// A decimal number in full double precision, whatever the locale; beyond a double's range: +-inf (the
// geometry check refuses it by name), a word that is not a number: NaN (the checks refuse those first).
double number(std::string_view w) {
    if (!w.empty() && w[0] == '+') w.remove_prefix(1);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec == std::errc::result_out_of_range) {
        const bool negative = !w.empty() && w[0] == '-';
        const std::string text(w);
        const double approx = std::strtod(text.c_str(), nullptr);  // inf or a denormal's 0
        return std::isinf(approx) || std::abs(approx) > 1.0 ? (negative ? -INFINITY : INFINITY) : 0.0;
    }
    if (ec != std::errc() || end != w.data() + w.size()) return std::numeric_limits<double>::quiet_NaN();
    return v;
}

// A whole number from lo to hi read from a word; a reader never casts a value it has not bounded (the checks
// and the readers tokenise alike, but a disagreement must be an error, not undefined behaviour).
long wholeNumber(std::string_view w, long lo, long hi, const std::string& path, const std::string& what) {
    const double v = number(w);
    if (!(v >= double(lo) && v <= double(hi)) || v != std::floor(v))
        corrupt(path, what + " '" + std::string(w.substr(0, 20)) + "' is not a whole number from " +
                          std::to_string(lo) + " to " + std::to_string(hi));
    return long(v);
}

float srgbToLinear01(double c) {
    const double f = std::clamp(c, 0.0, 1.0);
    return float(f <= 0.04045 ? f / 12.92 : std::pow((f + 0.055) / 1.055, 2.4));
}

// Fan triangles of a face of vertex indices (already checked to exist).
void addFan(libtrace::Mesh& m, const std::vector<uint32_t>& face) {
    for (size_t k = 2; k < face.size(); ++k) m.triangles.push_back({face[0], face[k - 1], face[k]});
}

// Per-vertex normals where the file had none: the normalised sum of the unit normals of the faces around
// each vertex (degenerate faces add nothing; a vertex of none gets 0, which the tracer treats as absent).
void computeNormals(libtrace::Mesh& m) {
    std::vector<glm::dvec3> sum(m.positions.size(), glm::dvec3(0.0));
    for (const glm::uvec3& t : m.triangles) {
        const glm::dvec3 n = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
        const double len = glm::length(n);
        if (!(len > 0.0) || !std::isfinite(len)) continue;
        for (int k = 0; k < 3; ++k) sum[t[k]] += n / len;
    }
    m.normals.resize(m.positions.size());
    for (size_t i = 0; i < sum.size(); ++i) {
        const double len = glm::length(sum[i]);
        m.normals[i] = len > 0.0 ? glm::vec3(sum[i] / len) : glm::vec3(0.0f);
    }
}

void normaliseNormals(std::vector<glm::vec3>& normals) {
    for (glm::vec3& n : normals) {
        const float len = glm::length(n);
        n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f);
    }
}

std::string fileBytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// OBJ: "v x y z [w]" or "v x y z r g b" (colour 0-1, or 0-255 when any exceeds 1), "vn", faces
// "f i i/j i//k i/j/k" (negative: from the end); normals are taken where every face vertex names one
// (the last one a vertex is given wins), else computed. Texture coordinates, materials, groups, lines and
// points are not used.
void readObj(const std::string& path, LoadedMesh& out) {
    libtrace::Mesh& m = out.mesh;
    std::ifstream f(path, std::ios::binary);
    std::vector<glm::vec3> file_normals, colors;
    std::vector<int64_t> normal_of;  // per vertex: its vn, -1 none yet
    bool every_normal = true, any_color = false, color_255 = false;
    std::vector<uint32_t> face;
    for (std::string line; std::getline(f, line);) {
        const std::vector<std::string_view> w = words(line, true);
        if (w.empty()) continue;
        if ((w[0] == "v" || w[0] == "vn") && w.size() < 4) corrupt(path, "corrupt obj: '" + std::string(w[0]) + "' with fewer than 3 values");
        if (w[0] == "v") {
            m.positions.push_back({number(w[1]), number(w[2]), number(w[3])});
            glm::vec3 c(1.0f);
            if (w.size() >= 7) {  // "v x y z r g b" (and a fourth colour or w after it)
                c = glm::vec3(float(number(w[4])), float(number(w[5])), float(number(w[6])));
                any_color = true;
            }
            if (c.x > 1.0f || c.y > 1.0f || c.z > 1.0f) color_255 = true;
            colors.push_back(c);
            normal_of.push_back(-1);
        } else if (w[0] == "vn") {
            file_normals.push_back(glm::vec3(float(number(w[1])), float(number(w[2])), float(number(w[3]))));
        } else if (w[0] == "f") {
            face.clear();
            for (size_t k = 1; k < w.size(); ++k) {
                const std::string_view ref = w[k];
                const size_t slash = ref.find('/');
                const long count = long(m.positions.size());
                const long i = wholeNumber(ref.substr(0, slash), -count, count, path, "a face vertex");
                if (i == 0) corrupt(path, "a face vertex of index 0 (OBJ counts from 1)");
                const size_t v = size_t(i > 0 ? i - 1 : count + i);
                face.push_back(uint32_t(v));
                long n = 0;
                const size_t second = slash == std::string_view::npos ? slash : ref.find('/', slash + 1);
                if (second != std::string_view::npos && second + 1 < ref.size()) {
                    const double nv = number(ref.substr(second + 1));
                    n = std::abs(nv) < 1e15 ? long(nv) : 0;  // NaN and huge: no normal (never a cast overflow)
                }
                const long ni = n > 0 ? n - 1 : long(file_normals.size()) + n;
                if (n != 0 && ni >= 0 && size_t(ni) < file_normals.size())
                    normal_of[v] = ni;
                else
                    every_normal = false;
            }
            addFan(m, face);
        }
    }
    if (every_normal && !file_normals.empty()) {
        m.normals.resize(m.positions.size(), glm::vec3(0.0f));
        for (size_t v = 0; v < m.positions.size(); ++v)
            if (normal_of[v] >= 0) m.normals[v] = file_normals[size_t(normal_of[v])];
        normaliseNormals(m.normals);
    } else {
        computeNormals(m);
    }
    if (any_color) {
        m.colors.resize(m.positions.size());
        for (size_t v = 0; v < colors.size(); ++v) {
            const glm::vec3 c = color_255 ? colors[v] / 255.0f : colors[v];
            m.colors[v] = glm::vec4(srgbToLinear01(c.x), srgbToLinear01(c.y), srgbToLinear01(c.z), 1.0f);
        }
    }
}

// The flags an OFF keyword carries: [ST][C][N]OFF.
struct OffFlags {
    bool texture = false, color = false, normal = false;
};
OffFlags offFlags(std::string_view keyword) {
    OffFlags f;
    f.texture = keyword.substr(0, 2) == "ST";
    if (f.texture) keyword.remove_prefix(2);
    f.color = !keyword.empty() && keyword[0] == 'C';
    if (f.color) keyword.remove_prefix(1);
    f.normal = !keyword.empty() && keyword[0] == 'N';
    return f;
}

uint32_t bigEndian32(const std::string& bytes, size_t at) {
    return uint32_t(uint8_t(bytes[at])) << 24 | uint32_t(uint8_t(bytes[at + 1])) << 16 |
           uint32_t(uint8_t(bytes[at + 2])) << 8 | uint32_t(uint8_t(bytes[at + 3]));
}

// Binary OFF (after "OFF BINARY"): big-endian int32 counts, float32 vertices, faces of an int32 count, its
// int32 indices and an int32 count of float32 colour components; every count and index checked here.
void readOffBinary(const std::string& path, const std::string& bytes, size_t at, const OffFlags& flags, LoadedMesh& out) {
    if (flags.color || flags.normal || flags.texture)
        corrupt(path, "binary OFF with colours, normals or texture coordinates is not read (plain OFF BINARY is)");
    if (at > bytes.size()) at = bytes.size();  // the keyword's line ran to the end of the file
    auto need = [&](uint64_t n, const char* what) {  // never at + n: it must not wrap
        if (n > bytes.size() - at) corrupt(path, std::string("truncated binary off: ") + what);
    };
    need(12, "the counts");
    const uint32_t nv = bigEndian32(bytes, at), nf = bigEndian32(bytes, at + 4);
    at += 12;
    if (nv > 0x7fffffffu || nf > 0x7fffffffu || uint64_t(nv) * 12 + uint64_t(nf) * 16 > bytes.size() - at)
        corrupt(path, "truncated binary off: " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                          " faces cannot fit in the file");
    libtrace::Mesh& m = out.mesh;
    m.positions.resize(nv);
    for (uint32_t i = 0; i < nv; ++i, at += 12)
        for (int c = 0; c < 3; ++c) {
            const uint32_t u = bigEndian32(bytes, at + size_t(c) * 4);
            float x;
            std::memcpy(&x, &u, 4);
            m.positions[i][c] = x;
        }
    std::vector<uint32_t> face;
    for (uint32_t i = 0; i < nf; ++i) {
        need(4, "a face's count");
        const uint32_t k = bigEndian32(bytes, at);
        at += 4;
        if (k < 3 || k > 65536) corrupt(path, "face " + std::to_string(i) + " has " + std::to_string(k) + " vertices (3 to 65536)");
        need(uint64_t(k) * 4 + 4, "a face's indices");
        face.clear();
        for (uint32_t j = 0; j < k; ++j, at += 4) {
            const uint32_t v = bigEndian32(bytes, at);
            if (v >= nv) corrupt(path, "face " + std::to_string(i) + " has an index out of range (" + std::to_string(nv) + " vertices)");
            face.push_back(v);
        }
        const uint32_t colors = bigEndian32(bytes, at);
        at += 4;
        if (colors > 4) corrupt(path, "face " + std::to_string(i) + " has " + std::to_string(colors) + " colour components (0 to 4)");
        need(uint64_t(colors) * 4, "a face's colour");
        at += size_t(colors) * 4;
        addFan(m, face);
    }
    out.float32_positions = true;
    computeNormals(m);
}

// OFF (checked by checkOff): vertices "x y z [nx ny nz] [r g b [a]] [s t]" as the keyword's N, C and ST
// say (colours 0-1, or 0-255 when any exceeds 1), faces "k i1 .. ik [colour]".
void readOff(const std::string& path, LoadedMesh& out) {
    const std::string bytes = fileBytes(path);
    std::istringstream f(bytes);
    OffFlags flags;
    bool keyword = false;
    std::vector<long> counts;
    std::string line;
    while (counts.size() < 3 && std::getline(f, line)) {
        for (std::string_view w : words(line, true)) {
            if (!keyword) {
                flags = offFlags(w);  // checkOff: the first word is a keyword
                keyword = true;
            } else if (w == "BINARY") {
                const std::streamoff body = f.tellg();  // -1 when the line ran to the end of the file
                readOffBinary(path, bytes, body < 0 ? bytes.size() : size_t(body), flags, out);
                return;
            } else {
                counts.push_back(wholeNumber(w, 0, 0x7fffffffL, path, "an OFF count"));
            }
        }
    }
    if (counts.size() < 3) corrupt(path, "not an OFF file: no vertex, face and edge counts");
    const long nv = counts[0], nf = counts[1];
    libtrace::Mesh& m = out.mesh;
    m.positions.reserve(size_t(nv));
    std::vector<glm::vec3> normals, colors;
    bool color_255 = false;
    std::vector<uint32_t> face;
    long read = 0;
    while (read < nv + nf && std::getline(f, line)) {
        const std::vector<std::string_view> w = words(line, true);
        if (w.empty()) continue;
        if (read < nv) {
            if (w.size() < 3) corrupt(path, "vertex " + std::to_string(read) + " is not three numbers");
            m.positions.push_back({number(w[0]), number(w[1]), number(w[2])});
            size_t at = 3;
            if (flags.normal) {
                glm::vec3 n(0.0f);
                for (int c = 0; c < 3; ++c, ++at) n[c] = at < w.size() ? float(number(w[at])) : 0.0f;
                normals.push_back(n);
            }
            if (flags.color) {
                glm::vec3 c(1.0f);
                for (int k = 0; k < 3; ++k, ++at) c[k] = at < w.size() ? float(number(w[at])) : 1.0f;
                if (c.x > 1.0f || c.y > 1.0f || c.z > 1.0f) color_255 = true;
                colors.push_back(c);
            }
        } else {
            const long k = wholeNumber(w[0], 3, std::min<long>(65536, long(w.size()) - 1), path, "a face's vertex count");
            face.clear();
            for (long j = 1; j <= k; ++j) face.push_back(uint32_t(wholeNumber(w[size_t(j)], 0, nv - 1, path, "a face's vertex")));
            addFan(m, face);
        }
        ++read;
    }
    if (flags.normal && normals.size() == m.positions.size()) {
        m.normals = normals;
        normaliseNormals(m.normals);
    } else {
        computeNormals(m);
    }
    if (flags.color && colors.size() == m.positions.size()) {
        m.colors.resize(colors.size());
        for (size_t v = 0; v < colors.size(); ++v) {
            const glm::vec3 c = color_255 ? colors[v] / 255.0f : colors[v];
            m.colors[v] = glm::vec4(srgbToLinear01(c.x), srgbToLinear01(c.y), srgbToLinear01(c.z), 1.0f);
        }
    }
}

// A vertex welded with any earlier one at exactly the same position (STL repeats every corner per facet).
struct Welder {
    struct Hash {
        size_t operator()(const glm::dvec3& p) const {
            uint64_t h = 1469598103934665603ull;
            for (int c = 0; c < 3; ++c) {
                uint64_t bits;
                const double x = p[c] == 0.0 ? 0.0 : p[c];  // -0 and 0 weld
                std::memcpy(&bits, &x, 8);
                h = (h ^ bits) * 1099511628211ull;
            }
            return size_t(h);
        }
    };
    std::unordered_map<glm::dvec3, uint32_t, Hash> index;
    uint32_t add(libtrace::Mesh& m, const glm::dvec3& p) {
        const glm::dvec3 key(p.x == 0.0 ? 0.0 : p.x, p.y == 0.0 ? 0.0 : p.y, p.z == 0.0 ? 0.0 : p.z);
        const auto [it, fresh] = index.emplace(key, uint32_t(m.positions.size()));
        if (fresh) m.positions.push_back(p);
        return it->second;
    }
};

// STL (checked by checkStl), binary (float32) or ASCII (read in double); corners welded where they coincide
// exactly, no normals (its facets are flat; the tracer uses the face normals).
void readStl(const std::string& path, LoadedMesh& out) {
    const std::string bytes = fileBytes(path);
    libtrace::Mesh& m = out.mesh;
    Welder weld;
    uint32_t n = 0;
    if (bytes.size() >= 84) std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() >= 84 && bytes.size() == 84 + 50 * uint64_t(n)) {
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
        return;
    }
    std::istringstream f(bytes);
    std::vector<uint32_t> corners;
    for (std::string line; std::getline(f, line);) {
        const std::vector<std::string_view> w = words(line, false);
        if (w.size() >= 4 && w[0] == "vertex") {
            corners.push_back(weld.add(m, {number(w[1]), number(w[2]), number(w[3])}));
        } else if (!w.empty() && w[0] == "endfacet") {
            addFan(m, corners);
            corners.clear();
        }
    }
    if (m.triangles.empty()) corrupt(path, "an STL file without facets");
}

// One PLY scalar of `type` from a binary body at `at` (little- or big-endian) as a double.
double plyBinaryValue(const std::string& bytes, size_t at, const std::string& type, bool big) {
    const int n = plyTypeBytes(type);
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

// PLY (checked by checkPly), ASCII or binary: the vertex element's x, y, z, nx, ny, nz and red, green, blue
// (uchar 0-255, or float 0-1), the face element's vertex_indices (or vertex_index) list; other elements and
// properties are skipped.
void readPly(const std::string& path, const PlyHeader& h, LoadedMesh& out) {
    const std::string bytes = fileBytes(path);
    const bool ascii = h.format == "ascii", big = h.format == "binary_big_endian";
    libtrace::Mesh& m = out.mesh;
    size_t at = size_t(h.body);
    std::istringstream text(ascii ? bytes.substr(at) : std::string());
    std::vector<std::string_view> line_words;
    std::string line;
    size_t word = 0;
    // The next value of the body (a number in ASCII, `type` in binary); false at a binary body's end.
    auto next = [&](const std::string& type, double& v) {
        if (ascii) {
            while (word >= line_words.size()) {
                if (!std::getline(text, line)) return false;
                line_words = words(line, false);
                word = 0;
            }
            v = number(line_words[word++]);
            return true;
        }
        const size_t n = size_t(plyTypeBytes(type));
        if (at + n > bytes.size()) return false;
        v = plyBinaryValue(bytes, at, type, big);
        at += n;
        return true;
    };
    bool has_normal = false, has_color = false, color_float = false;
    std::vector<glm::vec3> normals, colors;
    std::vector<uint32_t> face;
    for (const PlyElement& e : h.elements) {
        const bool vertex = e.name == "vertex", faces = e.name == "face";
        if (vertex) {
            for (const PlyProperty& p : e.properties) {
                if (p.name == "nx") has_normal = true;
                if (p.name == "red") has_color = true, color_float = p.type == "float" || p.type == "float32" ||
                                                                      p.type == "double" || p.type == "float64";
            }
            m.positions.reserve(size_t(e.count));
        }
        for (long i = 0; i < e.count; ++i) {
            if (ascii) word = line_words.size();  // every element on a line of its own
            glm::dvec3 p(0.0);
            glm::vec3 n(0.0f), c(1.0f);
            for (const PlyProperty& prop : e.properties) {
                double v = 0.0;
                if (!next(prop.list ? prop.count_type : prop.type, v))
                    corrupt(path, "truncated ply: " + e.name + " " + std::to_string(i) + " is cut short");
                if (prop.list) {
                    if (!(v >= 0.0 && v <= 65536.0))
                        corrupt(path, e.name + " " + std::to_string(i) + ": a list of " + std::to_string(v) + " items");
                    const long items = long(v);
                    const bool indices = faces && (prop.name == "vertex_indices" || prop.name == "vertex_index");
                    if (indices) face.clear();
                    for (long k = 0; k < items; ++k) {
                        if (!next(prop.type, v))
                            corrupt(path, "truncated ply: " + e.name + " " + std::to_string(i) + " is cut short");
                        if (indices) {
                            if (!(v >= 0.0 && v < double(m.positions.size())))
                                corrupt(path, "face " + std::to_string(i) + " has an index out of range (" +
                                                  std::to_string(m.positions.size()) + " vertices)");
                            face.push_back(uint32_t(v));
                        }
                    }
                    if (indices) {
                        if (face.size() < 3)
                            corrupt(path, "face " + std::to_string(i) + " has " + std::to_string(face.size()) + " vertices");
                        addFan(m, face);
                    }
                    continue;
                }
                if (!vertex) continue;
                const std::string& name = prop.name;
                if (name == "x") p.x = v;
                else if (name == "y") p.y = v;
                else if (name == "z") p.z = v;
                else if (name == "nx") n.x = float(v);
                else if (name == "ny") n.y = float(v);
                else if (name == "nz") n.z = float(v);
                else if (name == "red") c.x = float(v);
                else if (name == "green") c.y = float(v);
                else if (name == "blue") c.z = float(v);
                if ((name == "x" || name == "y" || name == "z") && !ascii && plyTypeBytes(prop.type) == 4 &&
                    (prop.type == "float" || prop.type == "float32"))
                    out.float32_positions = true;
            }
            if (!vertex) continue;
            m.positions.push_back(p);
            if (has_normal) normals.push_back(n);
            if (has_color) colors.push_back(color_float ? c : c / 255.0f);
        }
    }
    if (has_normal) {
        m.normals = normals;
        normaliseNormals(m.normals);
    } else {
        computeNormals(m);
    }
    if (has_color) {
        m.colors.resize(colors.size());
        for (size_t v = 0; v < colors.size(); ++v)
            m.colors[v] = glm::vec4(srgbToLinear01(colors[v].x), srgbToLinear01(colors[v].y), srgbToLinear01(colors[v].z), 1.0f);
    }
}

}  // namespace

LoadedMesh loadSimpleFormat(const std::string& path, const std::string& format) {
    LoadedMesh out;
    out.format = format;
    out.source_primitives = 1;
    if (format == "off") {
        checkOff(path);
        readOff(path, out);
    } else if (format == "ply") {
        readPly(path, checkPly(path), out);
    } else if (format == "stl") {
        checkStl(path);
        readStl(path, out);
    } else {
        checkObj(path);
        readObj(path, out);
    }
    out.mesh.materials.push_back(libtrace::Material{});
    return out;
}

}  // namespace libbake
