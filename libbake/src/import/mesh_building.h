// Internal: what every simple-format reader does with what it read: faces as fans of triangles, normals
// computed where the file has none,
// colours (sRGB in every file format) stored linear, corners welded where they coincide (STL).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "libbake/load_mesh.h"

namespace libbake::detail {

// The most vertices one face may have (65 536): a 10 MB OBJ line is not one face of 5 million triangles.
constexpr size_t kMaxFaceVertices = 65536;

// Fan triangles of a face of vertex indices (already checked to exist).
void addFan(libtrace::Mesh& m, const std::vector<uint32_t>& face);

// Per-vertex normals where the file had none: the normalised sum of the unit normals of the faces around
// each vertex (degenerate faces add nothing; a vertex of none gets 0, which the tracer treats as absent).
void computeNormals(libtrace::Mesh& m);

// Every normal unit length, or 0 where it has none (zero, NaN).
void normaliseNormals(std::vector<glm::vec3>& normals);

// sRGB colours in [0, 1] (already finite) as the mesh's linear RGBA; `scale` divides first (255 for files
// whose colours are 0-255).
void setColours(libtrace::Mesh& m, const std::vector<glm::vec3>& srgb, float scale);

// A vertex welded with any earlier one at exactly the same position (STL repeats every corner per facet).
class Welder {
  public:
    uint32_t add(libtrace::Mesh& m, const glm::dvec3& p);

  private:
    struct Hash {
        size_t operator()(const glm::dvec3& p) const;
    };
    std::unordered_map<glm::dvec3, uint32_t, Hash> index_;
};

// The readers, each one pass over the file's bytes with every bound checked as it reads.
void readObj(const std::string& path, const std::string& bytes, LoadedMesh& out);
void readOff(const std::string& path, const std::string& bytes, LoadedMesh& out);
void readPly(const std::string& path, const std::string& bytes, LoadedMesh& out);
void readStl(const std::string& path, const std::string& bytes, LoadedMesh& out);

}  // namespace libbake::detail
