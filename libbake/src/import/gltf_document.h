// Internal: a glTF file checked before tinygltf parses it. tinygltf trusts what it reads in ways a hostile
// file exploits: its JSON parser recurses once per bracket (100 000 nested ones in `extras` overflowed the
// stack), it reads a GLB of any version, and it turns a negative byteStride or byteOffset into the default
// instead of refusing it. Everything here runs on the file's bytes first, with errors naming the key.
#pragma once

#include <string>

namespace libbake::detail {

// The JSON text of a .gltf (the file itself) or a .glb (its first chunk, after the 12-byte header of magic
// "glTF", version 2 and the file's length); Error InputCorrupt naming `path` otherwise.
std::string gltfJson(const std::string& bytes, bool glb, const std::string& path);

// The JSON's depth bounded (checkJsonDepth), then the numbers tinygltf would take on trust: every
// bufferView's byteOffset (0 or more), byteLength (1 or more) and byteStride (4 to 252, a multiple of 4),
// lying inside its buffer's declared byteLength; every accessor's byteOffset and count (1 or more) and its
// componentType (one of glTF's six). Error InputCorrupt naming the key ("bufferViews[2].byteStride").
void checkGltfDocument(const std::string& json, const std::string& path);

}  // namespace libbake::detail
