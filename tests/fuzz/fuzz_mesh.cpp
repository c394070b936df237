// libFuzzer target: the mesh importers (glTF/GLB through tinygltf, OBJ/PLY/OFF/STL through our checks and
// readers). The format is sniffed from the bytes, so the shared models and tests/regressions seed it
// as they are. Any exception but libbake::Error is a finding, and so is any sanitizer report.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "libbake/error.h"
#include "libbake/load_mesh.h"

namespace {

const std::string& scratch() {
    static const std::string dir = [] {
        const auto d = std::filesystem::temp_directory_path() / ("impostor-fuzz-mesh-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        static std::string keep = d.string();
        std::atexit([] { std::error_code ec; std::filesystem::remove_all(keep, ec); });
        return d.string();
    }();
    return dir;
}

const char* sniff(const uint8_t* data, size_t size) {
    auto starts = [&](const char* s) { return size >= std::strlen(s) && std::memcmp(data, s, std::strlen(s)) == 0; };
    if (starts("glTF")) return "glb";
    if (starts("{")) return "gltf";
    if (starts("ply")) return "ply";
    size_t word = 0;  // [ST][C][N]OFF
    while (word < size && word < 8 && data[word] > ' ') ++word;
    if (word >= 3 && std::memcmp(data + word - 3, "OFF", 3) == 0) return "off";
    if (starts("solid") || size >= 84) return "stl";
    return "obj";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = scratch() + "/input." + sniff(data, size);
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        libbake::loadMesh(path);
    } catch (const libbake::Error&) {
        // a clear error is the right answer to a bad file
    }
    return 0;
}
