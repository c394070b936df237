// OBJ, PLY, OFF and STL import through OpenMesh, in double precision. OpenMesh reports a failed read only
// through its return value and prints repairs (duplicated vertices at non-manifold edges) to its own
// streams; those messages are captured and returned as warnings.
#include <unistd.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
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
