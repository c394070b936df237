#include "libbake/load_mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <fstream>

#include "libbake/error.h"

namespace libbake {

std::string fileExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

namespace {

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
    if (!(extent > 0.0) || extent <= magnitude * 1e-12)
        throw Error(ErrorCode::BadGeometry, path,
                    "the triangles have zero-size bounds" +
                        (far > 0.0 && step > 0.0 && (gltf || float_read) ? " (" + why.str() + ": the vertices fall on one point)" : std::string()));
    if (float_read && extent < 1000.0 * step) {
        why << "; the shape's extent " << extent << " spans only " << extent / step
            << " such steps, so it is quantised (move it near the origin, or use glTF with a node transform)";
        loaded.warnings.push_back(why.str());
    }
}

}  // namespace

LoadedMesh loadMesh(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(ErrorCode::InputMissing, path, "no such file");
    if (std::filesystem::is_directory(path, ec)) throw Error(ErrorCode::InputMissing, path, "is a directory");
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw Error(ErrorCode::InputMissing, path, "cannot be opened for reading");
    }
    const std::string ext = fileExtension(path);
    LoadedMesh loaded;
    if (ext == "gltf" || ext == "glb")
        loaded = loadGltf(path);
    else if (ext == "obj" || ext == "ply" || ext == "off" || ext == "stl")
        loaded = loadSimpleFormat(path, ext);
    else
        throw Error(ErrorCode::UnsupportedFormat, path,
                    "unsupported file type '" + ext + "' (supported: gltf, glb, obj, ply, off, stl)");
    checkGeometry(path, loaded);
    return loaded;
}

}  // namespace libbake
