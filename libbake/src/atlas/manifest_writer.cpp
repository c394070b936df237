// manifest.json: everything an engine needs to draw the atlas, and what the bake measured.
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "libbake/gpu_bytes.h"
#include "libbake/shader_data.h"
#include "libbake/sparse_depth.h"
#include "libbake/ktx2.h"
#include "libbake/atlas.h"
#include "libbake/bake_options.h"
#include "libbake/error.h"

namespace libbake {

namespace {

nlohmann::json vec3(const glm::dvec3& v) {
    return {v.x, v.y, v.z};
}

std::string isoNow() {
    std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::ostringstream o;
    o << std::put_time(&tm, "%Y-%m-%dT%H:%M:%SZ");
    return o.str();
}

}  // namespace

namespace {

using nlohmann::json;

json framesJson(const BakeResult& r, const SourceInfo& src, const AtlasLayout& layout) {
    json frames = {{"count", int(r.frameCount())},
                   {"grid", {layout.cols, layout.rows}},
                   {"tile_size", layout.tile},
                   {"gutter", layout.gutter},
                   {"layout",
                    "frame k's tile starts at texel ((k % grid[0]) * (tile_size + 2 gutter) + gutter, "
                    "(k / grid[0]) * (tile_size + 2 gutter) + gutter) of each image; sample it at "
                    "(origin + clamp((u, v) * tile_size, 0.5, tile_size - 0.5)) / (atlas width, height)"},
                   {"bounds",
                    "list[k].bounds: an object-space box (min, max corners) holding every surface frame k's layers "
                    "show (its triangles' vertices, widened by the open-surface shell and one texel, within the "
                    "volume's cube): a renderer draws its proxy over the box's projection, not the sphere's"}};
    if (src.clip) {
        const Clip& c = *src.clip;
        json clip = {{"source", c.source}, {"start", c.start}, {"end", c.end}, {"loop", c.loop}, {"period", c.period}};
        if (c.source == "sequence") {
            clip["files"] = c.files;
        } else {
            clip["name"] = c.name;
            clip["index"] = c.index;
        }
        frames["clip"] = clip;
    }
    json list = json::array();
    for (size_t k = 0; k < r.frameCount(); ++k) {
        const glm::ivec2 o = layout.origin(int(k));
        json f = {{"index", k},
                  {"time", k < r.frame_times.size() ? r.frame_times[k] : 0.0},
                  {"tile", {o.x, o.y, layout.tile, layout.tile}}};
        if (k < r.frame_bounds.size())
            f["bounds"] = {{"min", vec3(r.frame_bounds[k].min)}, {"max", vec3(r.frame_bounds[k].max)}};
        if (k < r.primary().frame_stats.size()) {
            const BakeStats& fs = r.primary().frame_stats[k];
            f["statistics"] = {{"covered_texels", fs.covered_texels},
                               {"truncated_texels", fs.truncated_texels},
                               {"max_depth_complexity", fs.max_depth_complexity},
                               {"hits", fs.hits},
                               {"open_surface_hits", fs.open_surface_hits},
                               {"trace_seconds", fs.trace_seconds}};
        }
        list.push_back(f);
    }
    frames["list"] = list;
    return frames;
}

std::string depthEncoding(DepthFormat f) {
    switch (f) {
        case DepthFormat::U8:
            return "8-bit unsigned normalised PNG: w = value / 255";
        case DepthFormat::U16:
            return "16-bit unsigned normalised PNG: w = value / 65535";
        case DepthFormat::F16:
            return "half-float OpenEXR, channels R, G, B, A (look channels up by name): w = value";
        case DepthFormat::F32:
            return "float OpenEXR, channels R, G, B, A (look channels up by name): w = value";
    }
    return "";
}

// `maps`, `maps_dropped`, and the depth, normal and albedo blocks with their files.
void addMaps(json& m, const BakeResult& r, const BakeSettings& s, const json& files) {
    const std::string denc = depthEncoding(s.depth_format);
    m["maps"] = json::array({"depth"});
    m["maps_dropped"] = json::object();
    m["depth"] = {{"format", depthFormatName(s.depth_format)},
                  {"encoding", denc},
                  {"channels", "R, G, B, A hold the layers listed in `layers` (null: sentinel only)"},
                  {"files", files.value("depth", json::array())}};
    if (r.has_normals) {
        m["maps"].push_back("normal");
        json n = {{"format", normalFormatName(blockMaps(s.textures) ? NormalFormat::Oct16 : s.normal_format)},
                  {"space",
                   "world axes of the source asset (x, y, z), unit length; entry normals face -w's "
                   "origin side, exit normals face +w"},
                  {"files", files.value("normal", json::array())}};
        if (s.textures == TextureEncoding::Bc) {
            n["encoding"] =
                "KTX2 BC5_UNORM_BLOCK 2D array, array layer l = layer l, Zstandard-supercompressed; e = (R, G) * 2 "
                "- 1, octahedral map as oct16; levels 1 on: the mip levels (each the renormalised mean of the 2 x 2 "
                "texels below); texels without a boundary in their layer hold anything";
            n["channels"] = "R, G of array layer l: layer l";
            n["compression"] = "bc";
        } else if (s.textures == TextureEncoding::Astc) {
            n["encoding"] =
                "KTX2 ASTC_4x4_UNORM_BLOCK 2D array, array layer l = layer l, Zstandard-supercompressed; the two "
                "coordinates coded as (R, R, R, G) (luminance-alpha endpoints): e = (R, A) * 2 - 1 as decoded, "
                "octahedral map as oct16; levels 1 on: the mip levels (each the renormalised mean of the 2 x 2 "
                "texels below); texels without a boundary in their layer hold anything";
            n["channels"] = "R, A of array layer l: layer l";
            n["compression"] = "astc";
        } else if (s.normal_format == NormalFormat::Oct16) {
            n["encoding"] =
                "16-bit PNG; per layer two channels e = value / 65535 * 2 - 1, octahedral map "
                "(n = (e.x, e.y, 1 - |e.x| - |e.y|); where n.z < 0: n.xy = (1 - |n.yx|) * sign(n.xy); "
                "normalise)";
            n["channels"] = "R, G: the first layer listed in `layers`; B, A: the second";
        } else {
            n["encoding"] = "8-bit PNG; n = value / 255 * 2 - 1 per channel, then normalise";
            n["channels"] = "R, G, B: x, y, z of the one layer listed in `layers`";
        }
        m["normal"] = n;
    } else {
        m["maps_dropped"]["normal"] = "not asked for (the maps setting)";
    }
    if (r.has_albedo) {
        m["maps"].push_back("albedo");
        m["albedo"] = {{"format", "srgb8"},
                       {"encoding",
                        "8-bit PNG, RGB sRGB-encoded base colour (texture x factor x vertex colour), "
                        "A linear base-colour alpha"},
                       {"channels", "R, G, B, A of the one layer listed in `layers`"},
                       {"files", files.value("albedo", json::array())}};
        if (s.textures == TextureEncoding::Bc) {
            m["albedo"]["encoding"] =
                "KTX2 2D array (the file's `format`: BC1_RGBA_SRGB_BLOCK where every boundary's alpha is 1, else "
                "BC3_SRGB_BLOCK), array layer l = layer l, Zstandard-supercompressed; RGB sRGB-encoded base "
                "colour, A linear alpha; texels without a boundary in their layer hold anything";
            m["albedo"]["channels"] = "R, G, B, A of array layer l: layer l";
            m["albedo"]["compression"] = "bc";
        } else if (s.textures == TextureEncoding::Astc) {
            m["albedo"]["encoding"] =
                "KTX2 ASTC_4x4_SRGB_BLOCK 2D array, array layer l = layer l, Zstandard-supercompressed; RGB "
                "sRGB-encoded base colour, A linear alpha; texels without a boundary in their layer hold anything";
            m["albedo"]["channels"] = "R, G, B, A of array layer l: layer l";
            m["albedo"]["compression"] = "astc";
        }
    } else {
        m["maps_dropped"]["albedo"] = s.albedo
                                          ? "the asset has no colour (no texture, vertex colour or factor)"
                                          : "not asked for (the maps setting)";
    }
}

// An axis's statistics; with `times`, the bake's shared stage times beside its trace time.
json statisticsJson(const BakeStats& st, const BakeTimes& t) {
    return {{"texels", st.texels},
                       {"covered_texels", st.covered_texels},
                       {"hits", st.hits},
                       {"max_depth_complexity", st.max_depth_complexity},
                       {"depth_complexity_histogram", st.depth_complexity_histogram},
                       {"truncated_texels", st.truncated_texels},
                       {"truncation_rule", "smallest gaps between intervals closed first"},
                       {"open_surface_hits", st.open_surface_hits},
                       {"open_surface_texels", st.open_surface_texels},
                       {"widened_intervals", st.widened_intervals},
                       {"back_face_first_texels", st.back_face_first_texels},
                       {"seconds",
                        {{"volume", t.volume_seconds},
                         {"bvh", t.bvh_seconds},
                         {"axis_probe", t.probe_seconds},
                         {"trace", st.trace_seconds},
                         {"bvh_update", t.bvh_update_seconds},
                         {"pose", t.pose_seconds},
                         {"fill", t.fill_seconds}}}};
}

json probesJson(const std::vector<AxisProbe>& list) {
    json probes = json::array();
    for (const AxisProbe& p : list)
        probes.push_back({{"axis", axisName(p.axis)},
                          {"resolution", p.resolution},
                          {"covered_texels", p.covered_texels},
                          {"truncated_texels", p.truncated_texels},
                          {"max_depth_complexity", p.max_depth_complexity},
                          {"mean_depth_complexity", p.mean_depth_complexity}});
    return probes;
}

json axesJson(Axis bake_axis) {
    const glm::ivec3 uvw = uvwAxes(bake_axis);
    return {{"bake", axisName(uvw.z)}, {"u", axisName(uvw.x)}, {"v", axisName(uvw.y)}, {"w", axisName(uvw.z)}};
}

// `axis_bakes`: every bake axis's block, the primary (the top-level keys) first.
json axisBakesJson(const BakeResult& r, const json& files) {
    json list = json::array();
    for (size_t k = 0; k < r.axes.size(); ++k) {
        const AxisBake& ab = r.axes[k];
        json b = {{"axis", axisName(int(ab.axis))}, {"axes", axesJson(ab.axis)}, {"layers", {{"count", ab.stack().layers}}}};
        const json& f = files["axes"][k];
        for (const char* map : {"depth", "normal", "albedo"})
            if (f.contains(map)) b[map] = {{"files", f[map]}};
        b["bytes"] = f["bytes"];
        json stats = statisticsJson(ab.stats, r.times);
        stats.erase("seconds");
        stats["trace_seconds"] = ab.stats.trace_seconds;
        b["statistics"] = stats;
        list.push_back(b);
    }
    return list;
}

json axesSelectionJson(const AxesChoice& c) {
    json share = json::object();
    for (int set = 1; set < 8; ++set) {
        std::string name;
        for (int a = 0; a < 3; ++a)
            if (set & (1 << a)) name += (name.empty() ? "" : ",") + std::string(axisName(a));
        share[name] = c.low_share[set];
    }
    json chosen = json::array();
    for (int a : c.axes) chosen.push_back(axisName(a));
    return {{"rule",
             "the primary axis (axis_selection), then while the chosen axes sample more than `limit` of what a "
             "view along x, y or z sees below half density (projected area, |n . axis| < 0.5 for every chosen "
             "axis), the axis that leaves the least"},
            {"automatic", c.automatic},
            {"limit", c.limit},
            {"frames_surveyed", c.frames_surveyed},
            {"surface_area", c.area},
            {"projected_area", {c.projected[0], c.projected[1], c.projected[2]}},
            {"low_density_share", share},
            {"chosen", chosen},
            {"reason", c.reason}};
}

}  // namespace



nlohmann::json makeManifest(const BakeResult& r, const BakeSettings& s, const SourceInfo& src,
                            const nlohmann::json& files, const AtlasLayout& layout) {
    using nlohmann::json;
    const int res = r.stack().resolution;
    json m;
    m["format"] = kManifestFormat;
    // Version 4 only where it is needed (block maps): a PNG atlas stays readable by version-3 readers.
    m["version"] = blockMaps(s.textures) ? kManifestVersion : 3;
    m["generator"] = std::string("impostor ") + version();
    if (!s.reproducible) m["created"] = isoNow();
    m["source"] = {{"file", std::filesystem::path(src.path).filename().string()},
                   {"path", src.path},
                   {"format", src.format},
                   {"sha1", src.sha1},
                   {"bytes", src.bytes},
                   {"triangles", src.triangles},
                   {"vertices", src.vertices},
                   {"degenerate_triangles", r.times.degenerate_triangles},
                   {"warnings", src.warnings}};
    if (src.optics) {
        const MeshOptics& o = *src.optics;
        m["optics"] = {{"ior", o.ior},
                       {"absorption", {o.absorption.x, o.absorption.y, o.absorption.z}},
                       {"transmission", o.transmission},
                       {"material", o.material ? json(*o.material) : json()},
                       {"from", o.from}};
    }
    m["volume"] = {{"center", vec3(r.volume.sphere.center)},
                   {"radius", r.volume.sphere.radius},
                   {"half_size", r.volume.half_size},
                   {"padding", r.volume.padding},
                   {"to_texture",
                    "t = (p - center) / (2 * half_size) + 0.5, per world axis; then u = t[axes.u], "
                    "v = t[axes.v], w = t[axes.w]"}};
    m["axes"] = axesJson(r.volume.axis);
    m["resolution"] = res;
    m["texel"] =
        "texel (x, y) holds the ray at u = (x + 0.5) / resolution, v = (y + 0.5) / resolution, "
        "travelling towards +w; row y = 0 is the first row stored in each file";
    m["atlas"] = {{"width", layout.width()}, {"height", layout.height()}};
    m["layers"] = {
        {"count", r.stack().layers},
        {"sentinel", 1.0},
        {"order", "increasing w; layers 2k and 2k+1 are the entry and exit of the k-th solid interval"},
        {"inside", "a point at depth w is inside the solid iff an odd number of layers are less than w"}};
    addMaps(m, r, s, files);
    m["open_surfaces"] = {
        {"rule", "thin-shell"},
        {"thickness", r.shell_thickness},
        {"thickness_texels", s.shell_thickness},
        {"decided_by", s.open_surfaces == OpenSurfaces::Rays ? "rays" : "topology"},
        {"open_triangles", r.open_triangles},
        {"inside_out_triangles", r.inside_out_triangles},
        {"description",
         "a crossing the winding counter cannot pair (a back face met from outside, or the crossing that "
         "opens an interval still open where the ray leaves) becomes a solid shell of `thickness` behind the "
         "surface; with `decided_by` topology, so does every crossing of the `open_triangles` (triangles of a "
         "piece with a boundary edge), which are not counted, so only closed pieces enclose volume, and the "
         "crossings of the `inside_out_triangles` (closed pieces wound the wrong way round: a negative volume "
         "inside no other piece) count with their facing reversed, so those pieces bake solid; "
         "intervals thinner than `thickness` are widened to it about their middle"}};
    m["frames"] = framesJson(r, src, layout);
    m["statistics"] = statisticsJson(r.primary().stats, r.times);
    m["axis_selection"] = probesJson(r.probes);
    m["axis_bakes"] = axisBakesJson(r, files);
    uint64_t texture = 0, on_disk = 0;
    for (const auto& b : m["axis_bakes"]) {
        texture += b["bytes"]["texture"].get<uint64_t>();
        on_disk += b["bytes"]["files"].get<uint64_t>();
    }
    std::vector<int> axis_layers;
    for (const AxisBake& ab : r.axes) axis_layers.push_back(ab.frames.empty() ? 0 : ab.frames.front().layers);
    // Block maps: the formats the files name (every axis's albedo BC3 where any is).
    uint32_t normal_blocks = 0, albedo_blocks = 0;
    for (const auto& b : m["axis_bakes"]) {
        auto format = [&](const char* map) {
            if (!b.contains(map) || !b[map].contains("files") || b[map]["files"].empty()) return std::string();
            return b[map]["files"][0].value("format", std::string());
        };
        if (format("normal") == "BC5_UNORM_BLOCK") normal_blocks = uint32_t(VkFormat::BC5_UNORM_BLOCK);
        if (format("normal") == "ASTC_4x4_UNORM_BLOCK") normal_blocks = uint32_t(VkFormat::ASTC_4x4_UNORM_BLOCK);
        if (format("albedo") == "BC3_SRGB_BLOCK") albedo_blocks = uint32_t(VkFormat::BC3_SRGB_BLOCK);
        else if (format("albedo") == "ASTC_4x4_SRGB_BLOCK") albedo_blocks = uint32_t(VkFormat::ASTC_4x4_SRGB_BLOCK);
        else if (format("albedo") == "BC1_RGBA_SRGB_BLOCK" && !albedo_blocks) albedo_blocks = uint32_t(VkFormat::BC1_RGBA_SRGB_BLOCK);
    }
    const GpuBytes gpu = gpuBytes(layout.width(), layout.height(), res, int(r.frameCount()), axis_layers,
                                  s.depth_format, r.has_normals, r.has_albedo, normal_blocks, albedo_blocks);
    m["bytes"] = {{"texture", texture},
                  {"files", on_disk},
                  {"gpu", gpu.total()},
                  {"gpu_maps",
                   {{"depth", gpu.depth},
                    {"normal", gpu.normal},
                    {"albedo", gpu.albedo},
                    {"smooth_mask", gpu.smooth_mask},
                    {"pyramid", gpu.pyramid},
                    {"union_grid", gpu.union_grid},
                    {"bounds", gpu.bounds}}},
                  {"description",
                   "texture: every map of every axis uncompressed as stored (depth channels at their format's "
                   "width, oct16 normals 4 B and xyz8 3 B per layer, albedo 4 B per layer, per texel); files: "
                   "the image files and the shader data's KTX2 files on disk; gpu: what the reference preview uploads at load, everything its "
                   "shaders read (gpu_maps: depth as RGBA16 or RGBA32F slices of 4 layers, each axis's first whole "
                   "(whole_depth_layers 4; 2: its pair, RG; 0: none, read from the occupancy pyramid's level 0, one axis) "
                   "and the others as 9 x 9 pages of 8 x 8 tiles where some texel holds a layer of the slice, "
                   "depth_pages of them and an empty one, with a table entry per tile and slice (4 bytes; where "
                   "sparse_maps 8 bytes per tile and pair of layers); where sparse_maps, the normals and albedo of every slice as pages of "
                   "map_page_layers layers each (map_pages of them and an empty one, no mips: PNG maps 9 x 9 texels, block maps 12 x 12, whole blocks); else normals RGB10_A2 with 6 "
                   "mip levels (block maps: BC5 or ASTC with them), albedo SRGB8_ALPHA8 (block maps: BC1, BC3 or ASTC), every "
                   "axis's layers from a multiple of 4; the smooth "
                   "filter's mask (several axes: one axis draws nearest texels by default and uploads it on first "
                   "use); the occupancy pyramids and the multi-axis union grid with their mips; each "
                   "frame's box, occluder ball and 26-DOP)"}};
    m["axes_selection"] = axesSelectionJson(r.axes_choice);
    m["settings"] = settingsJson(s);
    if (!src.request.is_null()) m["request"] = src.request;
    if (!src.budget.is_null()) m["budget"] = src.budget;
    if (src.topology) m["topology"] = src.topology->toJson();
    if (s.reproducible) {
        // Times vary from run to run: a reproducible manifest leaves them out (a batch reports them).
        m["statistics"].erase("seconds");
        for (auto& f : m["frames"]["list"])
            if (f.contains("statistics")) f["statistics"].erase("trace_seconds");
        for (auto& b : m["axis_bakes"]) b["statistics"].erase("trace_seconds");
    } else {
        m["bake_seconds"] = r.seconds;
    }
    return m;
}

namespace {

// Reads what people are shown from the manifest's free-form parts without trusting their types.
template <typename T>
T get(const nlohmann::json& obj, const char* key, T fallback) {
    if (!obj.is_object() || !obj.contains(key)) return fallback;
    const nlohmann::json& v = obj[key];
    if constexpr (std::is_same_v<T, std::string>) {
        return v.is_string() ? v.get<std::string>() : fallback;
    } else if constexpr (std::is_same_v<T, bool>) {
        return v.is_boolean() ? v.get<bool>() : fallback;
    } else {
        return v.is_number() ? v.get<T>() : fallback;
    }
}

const nlohmann::json& sub(const nlohmann::json& obj, const char* key) {
    static const nlohmann::json empty = nlohmann::json::object();
    return obj.is_object() && obj.contains(key) && obj[key].is_object() ? obj[key] : empty;
}

void describeFrames(const Atlas& a, std::ostream& o) {
    const AtlasLayout& l = a.layout;
    o << "  " << l.frames << " frames in a " << l.cols << " x " << l.rows << " grid of " << l.tile
      << "^2 tiles, gutter " << l.gutter << "; atlas " << a.width << " x " << a.height;
    if (a.clip)
        o << "; clip " << quotedWord(a.clip->name, 80) << " (" << a.clip->source << ", index " << a.clip->index << ", "
          << a.clip->start << " to " << a.clip->end << " s, " << (a.clip->loop ? "loop" : "no loop") << ")";
    o << "\n  frame times:";
    for (double t : a.times) o << " " << t;
    o << "\n";
}

}  // namespace

AtlasGpuBytes atlasGpuBytes(const Atlas& a) {
    AtlasGpuBytes out;
    std::vector<int> layers;
    for (const AtlasAxis& ax : a.bakes) layers.push_back(ax.layers);
    const nlohmann::json& maps = sub(sub(a.document, "bytes"), "gpu_maps");
    // The depth's pages as the bake counted them; an atlas written before them is sized as if every slice
    // were whole (the preview counts them at load).
    out.depth_pages = get<int64_t>(maps, "depth_pages", -1);
    int joined = 0;
    for (size_t k = 0; k < layers.size(); ++k) joined = (k ? (joined + 3) / 4 * 4 : 0) + layers[k];
    const int64_t tiles = int64_t((a.width + kSparseTile - 1) / kSparseTile) * int64_t((a.height + kSparseTile - 1) / kSparseTile);
    if (out.depth_pages > tiles * int64_t((joined + 3) / 4)) out.depth_pages = -1;  // more than the tiles: not a count this atlas can have
    // Pages of an atlas written before whole_depth_layers may lack the first slices' (the preview now keeps
    // only their pairs whole where few texels have more): counted whole, never less.
    const int64_t whole_layers = get<int64_t>(maps, "whole_depth_layers", -1);
    if (!knownWholeDepthLayers(whole_layers)) out.depth_pages = -1;
    // Paged maps as the bake counted them; an atlas whose maps were paged before the first slices' were
    // (no map_pages), or in pages of 4 layers (no map_page_layers: its count is not of the pages the preview
    // now stores, pairs), has them counted whole, which is never less.
    out.sparse_maps = get<bool>(maps, "sparse_maps", false);
    out.map_pages = get<int64_t>(maps, "map_pages", -1);
    if (get<int64_t>(maps, "map_page_layers", 4) != kMapPageLayers) out.map_pages = -1;
    if (out.map_pages > tiles * int64_t(mapSlices(joined))) out.map_pages = -1;
    out.bytes = gpuBytes(a.width, a.height, a.resolution, a.frameCount(), layers, a.depth_format, a.has_normal,
                         a.has_albedo, a.normal_blocks, a.albedo_blocks, out.depth_pages, out.sparse_maps, out.map_pages,
                         storedPyramidShape(a), int(whole_layers));
    return out;
}

namespace {

void describeMaps(const Atlas& a, std::ostream& o) {
    o << "  maps: depth (" << depthFormatName(a.depth_format) << ")";
    if (a.has_normal)
        o << " normal (" << normalFormatName(a.normal_format) << (a.normal_blocks ? std::string(", ") + vkFormatName(a.normal_blocks) : "") << ")";
    if (a.has_albedo) o << " albedo (" << (a.albedo_blocks ? vkFormatName(a.albedo_blocks) : "srgb8") << ")";
    o << "\n";
    const nlohmann::json& dropped = sub(a.document, "maps_dropped");
    for (const auto& [name, why] : dropped.items())
        o << "  not written: " << name << ", " << (why.is_string() ? why.get<std::string>() : why.dump()) << "\n";
    o << "  files:";
    for (const AtlasAxis& ax : a.bakes)
        for (const auto* files : {&ax.depth_files, &ax.normal_files, &ax.albedo_files})
            for (const MapFile& f : *files) o << " " << f.file;
    o << "\n";
    // Bytes: the manifest's, and on the GPU as the preview uploads it (computed for atlases written before
    // bytes.gpu).
    const nlohmann::json& by = sub(a.document, "bytes");
    const AtlasGpuBytes ag = atlasGpuBytes(a);
    const GpuBytes& g = ag.bytes;
    const int64_t pages = ag.depth_pages, map_pages = ag.map_pages;
    const bool sparse_maps = ag.sparse_maps;
    auto mib = [](uint64_t b) {
        char t[32];
        std::snprintf(t, sizeof t, "%.1f MiB", double(b) / 1048576.0);
        return std::string(t);
    };
    o << "  bytes: maps " << mib(get<uint64_t>(by, "texture", 0)) << " as stored, files "
      << mib(get<uint64_t>(by, "files", 0)) << "; on the GPU " << mib(g.total()) << " (depth " << mib(g.depth)
      << (sparse_maps && map_pages >= 0 ? ", normals (pages) " : ", normals with mips ") << mib(g.normal) << ", albedo " << mib(g.albedo) << ", pyramids " << mib(g.pyramid)
      << ", union grid " << mib(g.union_grid) << ", smooth mask " << mib(g.smooth_mask) << ")"
      << (pages < 0 ? "; depth counted whole (the atlas predates bytes.gpu_maps.depth_pages, or whole_depth_layers: first slices as pairs)" : "")
      << (pages >= 0 && sparse_maps && map_pages < 0 ? "; normals and albedo counted whole (the atlas predates bytes.gpu_maps.map_pages, or map_page_layers: pages of two layers)" : "")
      << "\n";
    const nlohmann::json& sd = sub(a.document, "shader_data");
    if (sd.empty()) {
        o << "  shader data: not stored (manifest version " << a.version << "); renderers compute it at load\n";
        return;
    }
    o << "  shader data (KTX2 files a renderer uploads as they are):";
    const char* sep = " ";
    for (const auto& [key, e] : sd.items())
        if (e.is_object()) {
            const uint64_t n = get<uint64_t>(e, "file_bytes", 0);
            char size[32];
            std::snprintf(size, sizeof size, "%.1f KiB", double(n) / 1024.0);
            o << sep << key << " (" << get<std::string>(e, "format", "?") << ", " << (n >= 1048576 ? mib(n) : size) << ")";
            sep = ", ";
        }
    o << "\n";
}

void describeStatistics(const Atlas& a, std::ostream& o) {
    const nlohmann::json& st = sub(a.document, "statistics");
    const double texels = std::max(1.0, get(st, "texels", 1.0));
    o << "  covered texels: " << get<uint64_t>(st, "covered_texels", 0) << " ("
      << 100.0 * get(st, "covered_texels", 0.0) / texels << "%), crossings " << get<uint64_t>(st, "hits", 0)
      << "\n";
    o << "  depth complexity: max " << get(st, "max_depth_complexity", 0) << ", histogram (boundaries: texels)";
    if (st.contains("depth_complexity_histogram") && st["depth_complexity_histogram"].is_array()) {
        const auto& hist = st["depth_complexity_histogram"];
        for (size_t k = 0; k < hist.size(); ++k)
            if (hist[k].is_number_unsigned() && hist[k].get<uint64_t>()) o << " " << k << ": " << hist[k].get<uint64_t>();
    }
    o << "\n";
    o << "  truncated texels: " << get<uint64_t>(st, "truncated_texels", 0) << " ("
      << get<std::string>(st, "truncation_rule", "") << ")\n";
    const nlohmann::json& os = sub(a.document, "open_surfaces");
    o << "  open surfaces: rule " << get<std::string>(os, "rule", "?") << " (" << get(os, "thickness_texels", 0.0)
      << " texel shells): " << get<uint64_t>(st, "open_surface_hits", 0) << " crossings in "
      << get<uint64_t>(st, "open_surface_texels", 0) << " texels; " << get<uint64_t>(st, "widened_intervals", 0)
      << " thin intervals widened";
    if (os.contains("decided_by"))  // manifests before 2026-12-20 have no such key (rays decided)
        o << "; decided by " << get<std::string>(os, "decided_by", "?") << " ("
          << get<uint64_t>(os, "open_triangles", 0) << " triangles in open pieces, "
          << get<uint64_t>(os, "inside_out_triangles", 0) << " in inside-out pieces turned right)";
    o << "\n";
}

void describeOptics(const Atlas& a, std::ostream& o) {
    const nlohmann::json& op = sub(a.document, "optics");
    if (op.empty()) return;
    o << "  optics (translucent defaults): IOR " << a.optics.ior << ", absorption " << a.optics.absorption.x
      << ", " << a.optics.absorption.y << ", " << a.optics.absorption.z << " per unit";
    const std::string material = get<std::string>(op, "material", "");
    if (!material.empty())
        o << " (material '" << material << "')";
    else
        o << " (no glTF optics: defaults)";
    o << "\n";
}

std::string trialLine(const nlohmann::json& t) {
    std::ostringstream o;
    o << get(t, "resolution", 0) << "^2 along " << get<std::string>(t, "axes", "?") << ", " << get(t, "layers", 0)
      << " layers, " << get<std::string>(t, "depth_format", "?") << "/" << get<std::string>(t, "normal_format", "?")
      << ", " << get<uint64_t>(sub(t, "bytes"), "texture", 0) << " texture bytes";
    auto flag = [&t](const char* key) { return t.contains(key) && t[key].is_boolean() && t[key].get<bool>(); };
    if (flag("verified"))
        o << ": IoU " << get(t, "iou_min", 0.0) << ", depth p95 " << get(t, "depth_error_p95_max", 0.0) << ", normal "
          << get(t, "normal_error_median_deg_max", 0.0) << " deg, albedo " << get(t, "albedo_psnr_min", 0.0) << " dB"
          << (flag("meets") ? " (meets)" : "");
    else
        o << " (not verified: " << get<std::string>(t, "skipped", "?") << ")";
    return o.str();
}

void describeBudget(const Atlas& a, std::ostream& o) {
    const nlohmann::json& b = sub(a.document, "budget");
    if (b.empty()) return;
    const nlohmann::json& t = sub(b, "target");
    o << "  budget: the smallest atlas found that meets, at " << get(b, "screen_size", 0) << " px from "
      << get(sub(b, "verified_with"), "views", 0) << " views: IoU >= " << get(t, "iou", 0.0) << ", depth p95 <= "
      << get(t, "depth_p95", 0.0) << " R, normal <= " << get(t, "normal", 0.0) << " deg";
    if (t.contains("albedo") && t["albedo"].is_number()) o << ", albedo >= " << t["albedo"].get<double>() << " dB";
    if (b.contains("max_bytes") && b["max_bytes"].is_number()) o << ", within " << b["max_bytes"].get<uint64_t>() << " bytes";
    const nlohmann::json& trials = b.contains("trials") && b["trials"].is_array() ? b["trials"] : nlohmann::json::array();
    o << "; " << trials.size() << " trials";
    if (b.contains("seconds") && b["seconds"].is_number()) o << " in " << b["seconds"].get<double>() << " s";
    o << "\n    chosen: " << trialLine(sub(b, "chosen")) << "\n";
    for (size_t k = 0; k < trials.size(); ++k) o << "    trial " << k + 1 << ": " << trialLine(trials[k]) << "\n";
}

// The source mesh's topology (manifest `topology`), where the bake recorded it.
void describeTopology(const nlohmann::json& m, std::ostringstream& o) {
    const nlohmann::json& t = sub(m, "topology");
    if (t.empty()) return;
    auto n = [&](const char* key) { return get<uint64_t>(t, key, 0); };
    o << "  topology: " << n("components") << " component" << (n("components") == 1 ? "" : "s") << " ("
      << n("open_components") << " open), " << n("boundary_edges") << " boundary edges in " << n("boundary_loops")
      << " loops, " << n("non_manifold_edges") << " non-manifold edges, " << n("non_manifold_vertices")
      << " non-manifold vertices, " << n("inconsistent_edges") << " edges where the orientation flips, "
      << n("degenerate_triangles") << " degenerate and " << n("duplicate_triangles") << " duplicate triangles\n";
}

}  // namespace

std::string describeAtlas(const Atlas& a) {
    std::ostringstream o;
    o << std::setprecision(6);
    const nlohmann::json& m = a.document;
    const nlohmann::json& src = sub(m, "source");
    o << "Atlas of " << get<std::string>(src, "file", "?") << " (" << get<std::string>(src, "format", "?")
      << ", " << get<uint64_t>(src, "triangles", 0) << " triangles, sha1 " << get<std::string>(src, "sha1", "?")
      << ")\n";
    o << "  volume: bounding sphere centre (" << a.center.x << ", " << a.center.y << ", " << a.center.z
      << "), radius " << a.radius << "; cube half-size " << a.half_size << "\n";
    const nlohmann::json& blocks = m.contains("axis_bakes") && m["axis_bakes"].is_array() ? m["axis_bakes"] : nlohmann::json();
    for (size_t k = 0; k < a.bakes.size(); ++k) {
        const AtlasAxis& ax = a.bakes[k];
        o << "  " << (k == 0 ? (a.bakes.size() > 1 ? "primary axis " : "baked along ") : "then along ")
          << axisName(ax.axes.z) << ": u = " << axisName(ax.axes.x) << ", v = " << axisName(ax.axes.y)
          << ", w = " << axisName(ax.axes.z) << "; " << ax.layers << " depth layers";
        if (k < blocks.size()) {
            const nlohmann::json& st = sub(blocks[k], "statistics");
            o << ", covered " << get<uint64_t>(st, "covered_texels", 0) << " texels, max complexity "
              << get(st, "max_depth_complexity", 0) << ", truncated " << get<uint64_t>(st, "truncated_texels", 0);
        }
        o << "\n";
    }
    const nlohmann::json& sel = sub(m, "axes_selection");
    if (!sel.empty()) o << "  axes: " << get<std::string>(sel, "reason", "?") << "\n";
    o << "  " << a.resolution << " x " << a.resolution << " texels per axis, " << a.primary().layers
      << " depth layers on the primary axis (sentinel " << a.sentinel << ")\n";
    if (a.frameCount() > 1) describeFrames(a, o);
    describeMaps(a, o);
    describeStatistics(a, o);
    describeOptics(a, o);
    describeBudget(a, o);
    describeTopology(m, o);
    if (m.contains("axis_selection") && m["axis_selection"].is_array() && !m["axis_selection"].empty()) {
        o << "  axis chosen from trial bakes:";
        for (const auto& p : m["axis_selection"])
            o << " " << get<std::string>(p, "axis", "?") << " (truncated " << get<uint64_t>(p, "truncated_texels", 0)
              << ", max complexity " << get(p, "max_depth_complexity", 0) << ")";
        o << "\n";
    }
    o << "  baked in " << get(m, "bake_seconds", 0.0) << " s on " << get<std::string>(m, "created", "?") << " by "
      << get<std::string>(m, "generator", "?") << "\n";
    if (src.contains("warnings") && src["warnings"].is_array())
        for (const auto& w : src["warnings"])
            if (w.is_string()) o << "  source warning: " << w.get<std::string>() << "\n";
    return o.str();
}

}  // namespace libbake
