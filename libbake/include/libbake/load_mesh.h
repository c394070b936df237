// Mesh import: glTF 2.0 (.gltf, .glb) with tinygltf; OBJ, PLY, OFF, STL read here, in double precision.
// Everything is flattened into one libtrace::Mesh in world space (double precision), default scene,
// node transforms applied, skinned meshes in their rest pose, default morph weights applied.
#pragma once

#include <string>
#include <vector>

#include "libtrace/mesh.h"

namespace libbake {

struct LoadedMesh {
    libtrace::Mesh mesh;
    std::string format;                 // "gltf", "glb", "obj", "ply", "off", "stl"
    std::vector<std::string> warnings;  // things read but not used, or repaired
    size_t source_primitives = 0;       // glTF primitives (or 1 for other formats)
    size_t skipped_primitives = 0;      // points and lines: nothing to bake
    bool float32_positions = false;     // the file itself holds float32 positions (glTF, binary STL/OFF, PLY float)
};

// Reads any supported file; throws libbake::Error naming the file and the problem. The result always has
// at least one triangle and finite, non-degenerate bounds.
LoadedMesh loadMesh(const std::string& path);

// The readers behind loadMesh; they check structure, loadMesh checks geometry.
LoadedMesh loadGltf(const std::string& path);
LoadedMesh loadSimpleFormat(const std::string& path, const std::string& format);  // obj, ply, off, stl

// Lower-case extension without the dot ("glb"), or "" when there is none.
std::string fileExtension(const std::string& path);

}  // namespace libbake
