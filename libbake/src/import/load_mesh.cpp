#include "libbake/load_mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <fstream>

#include "libbake/error.h"
#include "libbake/input_file.h"
#include "mesh_building.h"

namespace libbake {

std::string fileExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

namespace {

std::string number(double v) {
    std::ostringstream o;
    o.precision(3);
    o << v;
    return o.str();
}

void checkGeometry(const std::string& path, LoadedMesh& loaded) {
    const libtrace::Mesh& m = loaded.mesh;
    if (m.triangles.empty()) throw Error(ErrorCode::BadGeometry, path, "the file has no triangles");
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::uvec3& t : m.triangles) {
        for (int k = 0; k < 3; ++k) {
            if (t[k] >= m.positions.size())
                throw Error(ErrorCode::InputCorrupt, path,
                            "a triangle refers to vertex " + std::to_string(t[k]) + " of " +
                                std::to_string(m.positions.size()));
            const glm::dvec3& p = m.positions[t[k]];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                throw Error(ErrorCode::BadGeometry, path,
                            "vertex " + std::to_string(t[k]) + " has a non-finite coordinate (NaN or Inf)");
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    }
    glm::dvec3 size = hi - lo;
    double extent = std::max(size.x, std::max(size.y, size.z));
    double magnitude = std::max(glm::length(lo), glm::length(hi));
    // Where the file itself holds float32 positions, far from the origin their steps are coarse (glTF's
    // are warned about per primitive by its reader; binary STL and OFF, and PLY's float properties, here).
    // OBJ, OFF and ASCII PLY and STL are read in double: as precise as the file's digits.
    const bool gltf = loaded.format == "gltf" || loaded.format == "glb";
    const bool float_read = loaded.float32_positions && !gltf;
    double far = 0.0;
    for (int c = 0; c < 3; ++c) far = std::max(far, std::max(std::abs(lo[c]), std::abs(hi[c])));
    const double step = far * std::ldexp(1.0, -23);
    std::ostringstream why;
    why.precision(3);
    why << "coordinates up to " << far << " from the origin are "
        << (gltf ? "float32 in glTF" : "float32 in the file") << ", about " << step << " apart";
    // The bake squares distances (the bounding sphere, the volume's normalisation): beyond 1e150 they
    // overflow, below 1e-150 they underflow; a tetrahedron of edge 1e300 is not a zero-size one.
    if (far > 1e150)
        throw Error(ErrorCode::BadGeometry, path,
                    "coordinates reach " + number(far) + " from the origin, beyond the 1e150 the bake can square "
                    "without overflow (scale the asset down)");
    if (!(extent > 0.0))
        throw Error(ErrorCode::BadGeometry, path,
                    "the triangles have zero-size bounds" +
                        (far > 0.0 && step > 0.0 && (gltf || float_read) ? " (" + why.str() + ": the vertices fall on one point)" : std::string()));
    if (extent < 1e-150)
        throw Error(ErrorCode::BadGeometry, path,
                    "the triangles' extent " + number(extent) + " is below the 1e-150 the bake can square without "
                    "underflow (scale the asset up)");
    if (extent <= magnitude * 1e-12)
        throw Error(ErrorCode::BadGeometry, path,
                    "the triangles' extent " + number(extent) + " is less than 1e-12 of their distance " + number(magnitude) +
                        " from the origin: too few double-precision steps across it to bake its shape" +
                        (gltf || float_read ? " (" + why.str() + ")" : std::string()) + "; move it nearer the origin");
    if (float_read && extent < 1000.0 * step) {
        why << "; the shape's extent " << extent << " spans only " << extent / step
            << " such steps, so it is quantised (move it near the origin, or use glTF with a node transform)";
        loaded.warnings.push_back(why.str());
    }
}

}  // namespace

LoadedMesh loadSimpleFormat(const std::string& path, const std::string& format) {
    InputRules rules;
    rules.what = "mesh";
    const std::string bytes = readInputFile(path, rules);
    LoadedMesh out;
    out.format = format;
    out.source_primitives = 1;
    if (format == "off") detail::readOff(path, bytes, out);
    else if (format == "ply") detail::readPly(path, bytes, out);
    else if (format == "stl") detail::readStl(path, bytes, out);
    else if (format == "obj") detail::readObj(path, bytes, out);
    else throw Error(ErrorCode::UnsupportedFormat, path, "unsupported file type " + quotedWord(format));
    out.mesh.materials.push_back(libtrace::Material{});
    return out;
}

LoadedMesh loadMesh(const std::string& path) {
    const std::string ext = fileExtension(path);
    const bool known = ext == "gltf" || ext == "glb" || ext == "obj" || ext == "ply" || ext == "off" || ext == "stl";
    // Checked first: a FIFO, a device or a folder named like a mesh is refused before anything opens it.
    InputRules rules;
    rules.what = "mesh";
    checkInputFile(path, rules);
    if (!known)
        throw Error(ErrorCode::UnsupportedFormat, path,
                    "unsupported file type " + quotedWord(ext) + " (supported: gltf, glb, obj, ply, off, stl)");
    try {
        LoadedMesh loaded = ext == "gltf" || ext == "glb" ? loadGltf(path) : loadSimpleFormat(path, ext);
        checkGeometry(path, loaded);
        return loaded;
    } catch (const std::bad_alloc&) {
        throw Error(ErrorCode::TooLarge, path, "ran out of memory reading it");
    }
}

}  // namespace libbake
