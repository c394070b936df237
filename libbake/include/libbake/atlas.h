// The atlas on disk: image files written with OpenImageIO and manifest.json, the public contract an
// engine reads (documented in README.md, "Atlas format"). Written under a temporary name and renamed
// when complete, so a failed bake leaves nothing behind.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "libbake/bake.h"
#include "libbake/ktx2.h"
#include "libbake/frames.h"
#include "libbake/topology.h"

namespace libbake {

// Version 2 adds `axis_bakes` (one block per bake axis, the primary first, its top-level keys as in
// version 1); version 3 adds `shader_data` (libbake/shader_data.h: what the shader reads beyond the layer
// maps, as KTX2 files). Versions 1 and 2 are read as before, a renderer computing what they lack.
constexpr int kManifestVersion = 4;  // 4: normal and albedo may be block-compressed KTX2 arrays (--textures bc)
constexpr int kOldestManifestVersion = 1;
constexpr const char* kManifestFormat = "true-impostor-atlas";

// This library's version (the CMake project's), as manifests record it in `generator`.
const char* version();

// What opticsOf finds in a mesh's materials (the manifest's `optics`).
struct MeshOptics {
    float ior = 1.5f;
    glm::dvec3 absorption{0.0};  // per world unit
    float transmission = 0.0f;
    std::optional<std::string> material;
    std::vector<std::string> from;  // the extensions read
};

struct SourceInfo {
    std::string path;
    std::string format;
    std::string sha1;
    uint64_t bytes = 0;
    size_t triangles = 0;
    size_t vertices = 0;
    std::vector<std::string> warnings;
    std::optional<Clip> clip;            // the clip an animated atlas samples
    std::optional<MeshOptics> optics;    // opticsOf(mesh): the translucent mode's defaults
    nlohmann::json request;    // what was asked for (bake_job.h requestJson), or null; `request` in the manifest
    nlohmann::json budget;     // bake --screen-size: the search and its measured figures, or null; `budget`
    std::optional<Topology> topology;  // of the (first frame's) mesh; `topology`
};


// The translucent mode's defaults from the mesh's materials: the first material that carries glTF
// KHR_materials_ior, _transmission or _volume gives `ior` (else 1.5), `absorption` per world unit
// (-ln(attenuationColor) / attenuationDistance, else 0) and `transmission`; `material` names it (unset when
// none does) and `from` lists the extensions read. One optical material per impostor.
MeshOptics opticsOf(const libtrace::Mesh& mesh);

// Size and SHA-1 of a file (OpenImageIO's SHA1).
SourceInfo describeSource(const std::string& path);

// Fails early (Error OutputFailed) when `out_dir` cannot become an atlas directory: its parent is missing
// or not writable, or it exists and is something other than an empty folder or an earlier atlas.
// `input`, the mesh the bake reads (or its sequence's pattern or list): refused where it lies inside the
// folder, which the bake replaces (an atlas folder that also held its mesh lost the mesh).
void checkOutputDir(const std::string& out_dir, const std::string& input = "");
// The same for any tool's output folder that replaces an earlier one of its kind: an earlier one is a
// folder holding `marker` (an atlas: manifest.json; impostor lod's: lod.json), anything else is refused.
void checkOutputFolder(const std::string& out_dir, const std::string& marker, const std::string& input = "");

// Bytes a bake's maps take uncompressed as stored, every axis (what a GPU holds; the manifest's
// bytes.texture): depth channels at their format's width in RGBA slices of 4 layers, oct16 normals 4 B and
// xyz8 3 B per layer, albedo 4 B per layer, per texel of the atlas (frames tiled with their gutters).
uint64_t textureBytes(const BakeResult& result, const BakeSettings& settings);

// Writes images and manifest.json into `out_dir` (replacing an earlier atlas there); returns the manifest.
nlohmann::json writeAtlas(const std::string& out_dir, const BakeResult& result, const BakeSettings& settings,
                          const SourceInfo& source);

// The manifest of a baked atlas as JSON, checked for format and version only (Error BadAtlas otherwise).
// Tools that draw or verify an atlas read it through readAtlas, which checks everything.
nlohmann::json readManifest(const std::string& atlas_dir);

// The translucent mode's defaults an atlas records (`optics`, see opticsOf): 1.5 and no absorption when it
// records none.
struct Optics {
    float ior = 1.5f;
    glm::vec3 absorption{0.0f};  // per world unit
};

// One image of a map and the layers its channels hold (-1: a channel that holds none).
struct MapFile {
    std::string file;         // a plain file name inside the atlas folder
    std::vector<int> layers;  // depth: R, G, B, A; oct16 normals: (R, G), (B, A); xyz8 and albedo: one
};


// One bake axis of an atlas: its texture axes, layer count and files (version 1: the only one).
struct AtlasAxis {
    glm::ivec3 axes{0, 1, 2};  // u, v, w as world-axis indices
    int layers = 2;
    std::vector<MapFile> depth_files, normal_files, albedo_files;
    Axis axis() const { return Axis(axes.z); }
};

// A baked atlas as its manifest describes it, read and validated in one place (readAtlas): everything an
// engine tool needs to draw it, typed. `document` keeps the whole manifest for what people read
// (statistics, settings, the source's warnings).
struct Atlas {
    std::string dir;
    int version = kManifestVersion;
    // Volume: p -> t = (p - center) / (2 half_size) + 0.5 per world axis; then along a bake axis
    // u = t[axes.x], v = t[axes.y], w = t[axes.z] (right-handed).
    glm::dvec3 center{0.0};
    double radius = 1.0, half_size = 1.0, padding = 0.0;
    int resolution = 1;  // texels per side of one frame's tile
    float sentinel = 1.0f;
    int width = 1, height = 1;  // every image of the atlas
    AtlasLayout layout;         // the frame grid (a static bake: one tile, no gutter)
    std::vector<double> times;  // seconds, one per frame
    std::vector<Box> frame_bounds;  // per frame (manifest frames.list[].bounds), or none in atlases before them
    std::optional<Clip> clip;   // the clip its frames sample (manifest `frames.clip`), if any
    DepthFormat depth_format = DepthFormat::U16;
    bool has_normal = false;
    NormalFormat normal_format = NormalFormat::Oct16;
    bool has_albedo = false;
    // Block-compressed maps (version 4, --textures bc): the vkFormat of every axis's one normal / albedo file,
    // a KTX2 2D array of its layers; 0 where the map is PNG images.
    uint32_t normal_blocks = 0, albedo_blocks = 0;
    std::vector<AtlasAxis> bakes;  // every bake axis (its axes, layers and files), the primary first
    Optics optics;
    // Triangles of open pieces baked as 1-texel shells by topology (manifest open_surfaces.open_triangles;
    // 0 in older manifests): a renderer's level-of-detail shortcuts step over such shells.
    uint64_t open_shell_triangles = 0;
    std::string source_file, source_sha1;
    nlohmann::json document;

    const AtlasAxis& primary() const { return bakes.front(); }
    Axis axis() const { return primary().axis(); }
    int frameCount() const { return layout.frames; }
    double frameTime(int k) const { return k >= 0 && size_t(k) < times.size() ? times[size_t(k)] : 0.0; }
    // The clip's period: `clip.period` when recorded, else the frames' span plus one frame step.
    double period() const;
    // The frame shown at time t (seconds), wrapping around the period: the last frame at or before t.
    int frameAt(double t) const;
    // World (object) point -> the primary axis's texture cube coordinates in u, v, w order.
    glm::dvec3 toTexture(const glm::dvec3& p) const;
};

// Reads and checks an atlas folder's manifest: format and version, a finite volume with half_size >=
// radius > 0, right-handed axes, resolution and layer count in range, a frame grid that matches the
// atlas size, one finite non-decreasing time per frame, known encodings, every layer held by exactly one
// channel of each map, file names inside the folder, optics. Error BadAtlas naming the manifest and the
// key otherwise. Images are not opened (readAtlasLayers does).
Atlas readAtlas(const std::string& atlas_dir);

// Reads the layer images back into a LayerStack (decoded: depths in [0, 1], unit normals, linear albedo),
// checking that every file is a regular file with the size and channels the manifest says before any
// pixel buffer is allocated (Error BadAtlas naming the file).
LayerStack readAtlasLayers(const Atlas& atlas);
// The same for bake axis `k` of atlas.bakes (0: the primary, as readAtlasLayers).
LayerStack readAtlasLayers(const Atlas& atlas, size_t k);
// Axis k's block-compressed map ("normal" or "albedo", --textures bc) as its KTX2 file holds it (a renderer
// uploads these blocks as they are), checked against the manifest: its format, size, layers and levels
// (normals: level 0 and normalMipCount mips; albedo: level 0). Error BadAtlas naming the file.
Ktx2Image readBlockMap(const Atlas& atlas, size_t k, const std::string& map);
// Every bake axis's block map `map` (at least one: a version-1 atlas has no bakes list), in axis order.
std::vector<Ktx2Image> readBlockMaps(const Atlas& atlas, const std::string& map);
// What readAtlasLayers returns for `baked` once written with these formats, computed without files: the
// values each file stores, decoded as the reader decodes them (what the bake derives the shader's textures
// from, libbake/shader_data.h). PNG maps: for block maps the writer decodes its own blocks
// (decodeNormalBlocks, decodeAlbedoBlocks) over this.
LayerStack decodedLayers(const LayerStack& baked, DepthFormat depth_format, NormalFormat normal_format);

// A few paragraphs describing an atlas for people (`impostor info`).
std::string describeAtlas(const Atlas& atlas);

}  // namespace libbake
