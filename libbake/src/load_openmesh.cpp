// OBJ, PLY, OFF and STL import through OpenMesh, in double precision. OpenMesh reports a failed read only
// through its return value and prints repairs (duplicated vertices at non-manifold edges) to its own
// streams; those messages are captured and returned as warnings.
#include <unistd.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <cstdio>
#include <filesystem>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "libbake/error.h"
#include "libbake/load_mesh.h"

namespace libbake {

namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

std::mutex g_openmesh_streams;  // OpenMesh's message streams are process-wide

// The face count a PLY or OFF header declares (-1 when it cannot be told): OpenMesh reads as many faces
// as it finds and reports no error for a file cut short.
long declaredFaces(const std::string& path, const std::string& format) {
    std::ifstream f(path, std::ios::binary);
    std::string line;
    if (format == "ply") {
        for (int n = 0; n < 200 && std::getline(f, line); ++n) {
            std::istringstream ls(line);
            std::string a, b;
            long count = -1;
            ls >> a >> b >> count;
            if (a == "element" && b == "face") return count;
            if (a == "end_header") break;
        }
    } else if (format == "off") {
        // "[ST][C][N][4][n]OFF" then, on the same or a later non-comment line, "vertices faces edges", then
        // one line per vertex and per face. OpenMesh's reader repeats the last face when the file is cut
        // inside the face list, so count the lines here.
        std::vector<long> numbers;
        bool header = false, binary = false;
        long data_lines = 0;
        for (std::string raw; std::getline(f, raw);) {
            std::string text = raw.substr(0, raw.find('#'));
            if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
            if (numbers.size() >= 2) {
                ++data_lines;
                continue;
            }
            std::istringstream ls(text);
            std::string word;
            while (ls >> word && numbers.size() < 2) {
                if (!header && word.find("OFF") != std::string::npos) {
                    header = true;
                    continue;
                }
                if (header && word == "BINARY") {
                    binary = true;
                    break;
                }
                try {
                    numbers.push_back(std::stol(word));
                } catch (const std::exception&) {
                    return -1;
                }
            }
            if (binary) return -1;
        }
        if (numbers.size() == 2)
            return data_lines >= numbers[0] + numbers[1] ? numbers[1] : std::numeric_limits<long>::max();
    }
    return -1;
}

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

// OFF checked before OpenMesh reads it (its reader hangs on a face of -1 or 1e11 vertices and allocates
// from counts it has not checked): the counts, every vertex finite, every face 3 to 65536 indices in range.
void checkOff(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::vector<std::string> words;
    std::string text;
    bool header = false;
    while (words.size() < 3 && std::getline(f, text)) {
        std::istringstream ls(text.substr(0, text.find('#')));
        // OpenMesh reads the keyword's line whole and the counts from the lines after it.
        const bool keyword_line = !header;
        for (std::string w; ls >> w;) {
            if (!header) {
                // The keyword exactly, as OpenMesh reads it: [ST][C][N]OFF (4D and nOFF are not read).
                static const std::set<std::string> keywords = {"OFF",   "COFF",   "NOFF",   "CNOFF",
                                                               "STOFF", "STCOFF", "STNOFF", "STCNOFF"};
                if (!keywords.count(w)) corrupt(path, "not an OFF file: the first word is '" + w.substr(0, 20) + "'");
                header = true;
                std::string more;
                if (keyword_line && ls >> more && more != "BINARY")
                    corrupt(path, "the OFF keyword's line holds more than the keyword (the counts go on the next line)");
                if (more == "BINARY") return;
            } else if (w == "BINARY") {
                return;  // binary OFF: OpenMesh's own checks (rare in practice)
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

// OBJ checked before OpenMesh reads it (a word among a vertex's numbers overflowed a heap buffer in its
// colour handling): "v" lines are 3, 4, 6 or 7 numbers, "vn" 3, "vt" 1 to 3, faces at least 3 references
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

// STL checked before OpenMesh reads it (it bakes what it read of a truncated file, and drops a facet with
// -inf without a word): a binary file must be 84 + 50 n bytes for its n triangles; an ASCII one must close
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
};
struct PlyElement {
    std::string name;
    long count = 0;
    std::vector<PlyProperty> properties;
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
// (OpenMesh's reader loops forever on a word where it expects a number).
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

// A PLY file checked before OpenMesh reads it (a property before any element was a SIGSEGV, a word among
// an ASCII body's numbers a hang): "ply", a format, elements with counts in range, properties of known types
// only after an element, "end_header"; the counts must fit the bytes that follow, and an ASCII body must
// hold every element's numbers.
void checkPly(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string line;
    if (!std::getline(f, line) || line.substr(0, 3) != "ply") corrupt(path, "not a PLY file (no \"ply\" line)");
    bool ascii = false, format = false, end = false;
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
        // Each line exactly the words it has (OpenMesh's own header reader crashes on stray ones).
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
            } else {
                p.bytes = plyTypeBytes(type);
                if (!p.bytes) corrupt(path, "a PLY property of unknown type '" + type.substr(0, 30) + "'");
            }
            if (!(ls >> name)) corrupt(path, "a PLY property without a name");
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
}

}  // namespace

namespace {

// OpenMesh's reader with the process's standard error captured into `captured` (OpenMesh prints repairs
// and errors there, not always through the omerr() stream one can redirect).
bool readCapturingMessages(OMesh& om, const std::string& path, OpenMesh::IO::Options& opt, std::string& captured) {
    std::lock_guard<std::mutex> lock(g_openmesh_streams);
    bool ok = false;
    std::cerr.flush();
    std::fflush(stderr);
    FILE* capture = std::tmpfile();
    const int saved = capture ? dup(STDERR_FILENO) : -1;
    if (saved >= 0) dup2(fileno(capture), STDERR_FILENO);
    try {
        ok = OpenMesh::IO::read_mesh(om, path, opt);
    } catch (const std::exception& e) {
        captured += std::string(e.what()) + "\n";
        ok = false;
    }
    omerr().flush();
    omlog().flush();
    std::cerr.flush();
    std::fflush(stderr);
    if (saved >= 0) {
        dup2(saved, STDERR_FILENO);
        close(saved);
    }
    if (capture) {
        std::rewind(capture);
        char buf[4096];
        size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, capture)) > 0 && captured.size() < (1u << 20))
            captured.append(buf, n);
        std::fclose(capture);
    }
    return ok;
}

// OpenMesh's messages condensed (one per distinct line, with a count) into warnings, or errors: a file it
// could not read, or one it read only in part (faces past the vertices, an early end) is corrupt.
void judgeMessages(bool ok, const std::string& captured, const std::string& path, const std::string& format,
                   LoadedMesh& out) {
    std::istringstream lines(captured);
    std::map<std::string, int> distinct;
    for (std::string line; std::getline(lines, line);)
        if (!line.empty()) ++distinct[line];
    const std::string first_message = distinct.empty() ? "" : distinct.begin()->first;
    if (!ok)
        throw Error(ErrorCode::InputCorrupt, path,
                    "cannot read as " + format + (first_message.empty() ? "" : " (" + first_message + ")"));
    for (const auto& [line, count] : distinct)
        if (line.find("invalid vertex index") != std::string::npos ||
            line.find("nexpected end of file") != std::string::npos)
            throw Error(ErrorCode::InputCorrupt, path,
                        "truncated or corrupt " + format + ": " + line + " (" + std::to_string(count) + " times)");
    for (const auto& [line, count] : distinct)
        out.warnings.push_back("OpenMesh: " + line + (count > 1 ? " (x" + std::to_string(count) + ")" : ""));
}

float srgbByteToLinear(unsigned char x) {
    const float f = float(x) / 255.0f;
    return f <= 0.04045f ? f / 12.92f : std::pow((f + 0.055f) / 1.055f, 2.4f);
}

// OpenMesh's mesh as ours: positions, unit normals, linear colours, the triangles.
void convert(OMesh& om, bool colors, libtrace::Mesh& m) {
    m.positions.resize(om.n_vertices());
    m.normals.resize(om.n_vertices());
    if (colors) m.colors.resize(om.n_vertices());
    for (auto v : om.vertices()) {
        const auto& p = om.point(v);
        m.positions[size_t(v.idx())] = glm::dvec3(p[0], p[1], p[2]);
        const auto n = om.normal(v);
        const double len = n.norm();
        m.normals[size_t(v.idx())] =
            len > 0.0 ? glm::vec3(float(n[0] / len), float(n[1] / len), float(n[2] / len)) : glm::vec3(0.0f);
        if (colors) {
            const auto c = om.color(v);
            m.colors[size_t(v.idx())] = glm::vec4(srgbByteToLinear(c[0]), srgbByteToLinear(c[1]), srgbByteToLinear(c[2]), 1.0f);
        }
    }
    m.triangles.reserve(om.n_faces());
    for (auto f : om.faces()) {
        glm::uvec3 t;
        int k = 0;
        for (auto v : om.fv_range(f)) {
            if (k < 3) t[k] = uint32_t(v.idx());
            ++k;
        }
        if (k == 3) m.triangles.push_back(t);
    }
    m.materials.push_back(libtrace::Material{});
}

}  // namespace

LoadedMesh loadWithOpenMesh(const std::string& path, const std::string& format) {
    LoadedMesh out;
    out.format = format;
    out.source_primitives = 1;
    OMesh om;
    om.request_vertex_normals();
    om.request_vertex_colors();
    om.request_face_normals();
    OpenMesh::IO::Options opt;
    opt += OpenMesh::IO::Options::VertexNormal;
    opt += OpenMesh::IO::Options::VertexColor;
    if (format == "off") checkOff(path);
    if (format == "ply") checkPly(path);
    if (format == "stl") checkStl(path);
    if (format == "obj") checkObj(path);
    std::string captured;
    const bool ok = readCapturingMessages(om, path, opt, captured);
    judgeMessages(ok, captured, path, format, out);
    const long declared = declaredFaces(path, format);
    if (declared == std::numeric_limits<long>::max())
        throw Error(ErrorCode::InputCorrupt, path, "truncated " + format + ": fewer lines than the header's counts");
    if (declared > 0 && long(om.n_faces()) < declared)
        throw Error(ErrorCode::InputCorrupt, path,
                    "truncated or corrupt " + format + ": the header declares " + std::to_string(declared) +
                        " faces, only " + std::to_string(om.n_faces()) + " could be read");
    if (!opt.check(OpenMesh::IO::Options::VertexNormal)) om.update_normals();
    convert(om, opt.check(OpenMesh::IO::Options::VertexColor), out.mesh);
    return out;
}

}  // namespace libbake
