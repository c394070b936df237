// A mesh written as binary glTF 2.0 (.glb), the form engines and `impostor bake` read: one node whose
// translation is the mesh's centre (positions are stored relative to it, so a mesh far from the origin
// keeps its precision in glTF's floats), one primitive per material with its own vertices (positions,
// normals, the texture's UV set with its KHR_texture_transform applied, vertex colours), the materials'
// base colour, alpha mode and cutoff and double-sidedness, and their textures as PNG inside the file
// (encoded by OpenImageIO), with their wrap and filter modes. Written to a temporary name and renamed.
#pragma once

#include <string>

#include "libtrace/mesh.h"

namespace libbake {

// Error OutputFailed naming `path` when it cannot be written; Error BadGeometry for a mesh without triangles.
void writeGlb(const libtrace::Mesh& mesh, const std::string& path, const std::string& generator);

}  // namespace libbake
