// The atlas on disk: image files written with OpenImageIO and manifest.json, the public contract an
// engine reads (documented in README.md, "Atlas format"). Written under a temporary name and renamed
// when complete, so a failed bake leaves nothing behind.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "libbake/bake.h"

namespace libbake {

constexpr int kManifestVersion = 1;
constexpr const char* kManifestFormat = "true-impostor-atlas";

struct SourceInfo {
    std::string path;
    std::string format;
    std::string sha1;
    uint64_t bytes = 0;
    size_t triangles = 0;
    size_t vertices = 0;
    std::vector<std::string> warnings;
    nlohmann::json animation;  // the clip an animated atlas samples (name, index, start, end, loop), or null
    nlohmann::json optics;     // opticsOf(mesh): the translucent mode's defaults, or null
};

// The translucent mode's defaults from the mesh's materials: the first material that carries glTF
// KHR_materials_ior, _transmission or _volume gives `ior` (else 1.5), `absorption` per world unit
// (-ln(attenuationColor) / attenuationDistance, else 0) and `transmission`; `material` names it (null when
// none does) and `from` lists the extensions read. One optical material per impostor.
nlohmann::json opticsOf(const libtrace::Mesh& mesh);

// Size and SHA-1 of a file (OpenImageIO's SHA1).
SourceInfo describeSource(const std::string& path);

// Fails early (Error OutputFailed) when `out_dir` cannot become an atlas directory: its parent is missing
// or not writable, or it exists and is something other than an empty folder or an earlier atlas.
void checkOutputDir(const std::string& out_dir);

// Writes images and manifest.json into `out_dir` (replacing an earlier atlas there); returns the manifest.
nlohmann::json writeAtlas(const std::string& out_dir, const BakeResult& result, const BakeSettings& settings,
                          const SourceInfo& source);

// The manifest of a baked atlas, checked for format and version (Error BadAtlas otherwise).
nlohmann::json readManifest(const std::string& atlas_dir);

// Reads the layer images of an atlas back into a LayerStack (decoded: depths in [0, 1], unit normals,
// linear albedo), checking that every file exists, has the resolution and channels the manifest says.
LayerStack readAtlasLayers(const std::string& atlas_dir, const nlohmann::json& manifest);

// The translucent mode's defaults an atlas records (`optics`, see opticsOf): 1.5 and no absorption when it
// records none; Error BadAtlas naming `atlas_dir` when the key is there but not a positive finite `ior`
// and three finite non-negative `absorption` numbers.
struct Optics {
    float ior = 1.5f;
    glm::vec3 absorption{0.0f};  // per world unit
};
Optics readOptics(const std::string& atlas_dir, const nlohmann::json& manifest);

// A few paragraphs describing an atlas for people (`impostor info`).
std::string describeManifest(const nlohmann::json& manifest);

}  // namespace libbake
