// Reading a manifest into a typed Atlas: the one place that parses and checks manifest.json for the
// preview, the verifier, `impostor info` and engine tools.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "libbake/atlas.h"
#include "libbake/block_compression.h"
#include "libbake/ktx2.h"
#include "libbake/error.h"
#include "libbake/input_file.h"

namespace libbake {

namespace {

using nlohmann::json;

// Walks the manifest with the key path in every error ("frames.grid[0] must be ...").
class Reader {
  public:
    explicit Reader(std::string manifest_path) : path_(std::move(manifest_path)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& why) const {
        throw Error(ErrorCode::BadAtlas, path_, key + " " + why);
    }
    const json& at(const json& obj, const std::string& key, const std::string& name) const {
        if (!obj.is_object() || !obj.contains(key)) fail(name, "is missing");
        return obj[key];
    }
    const json& object(const json& obj, const std::string& key, const std::string& name) const {
        const json& v = at(obj, key, name);
        if (!v.is_object()) fail(name, "must be an object");
        return v;
    }
    const json& array(const json& obj, const std::string& key, const std::string& name) const {
        const json& v = at(obj, key, name);
        if (!v.is_array()) fail(name, "must be a list");
        return v;
    }
    double number(const json& v, const std::string& name) const {
        if (!v.is_number() || !std::isfinite(v.get<double>())) fail(name, "must be a finite number");
        return v.get<double>();
    }
    double number(const json& obj, const std::string& key, const std::string& name) const {
        return number(at(obj, key, name), name);
    }
    int integer(const json& v, const std::string& name, int lo, int hi) const {
        if (!v.is_number_integer()) fail(name, "must be a whole number");
        const int64_t i = v.get<int64_t>();
        if (i < lo || i > hi) fail(name, "is " + std::to_string(i) + ", not " + range(lo, hi));
        return int(i);
    }
    int integer(const json& obj, const std::string& key, const std::string& name, int lo, int hi) const {
        return integer(at(obj, key, name), name, lo, hi);
    }
    std::string string(const json& obj, const std::string& key, const std::string& name) const {
        const json& v = at(obj, key, name);
        if (!v.is_string()) fail(name, "must be a string");
        return v.get<std::string>();
    }
    const std::string& path() const { return path_; }

  private:
    static std::string range(int lo, int hi) { return std::to_string(lo) + " to " + std::to_string(hi); }
    std::string path_;
};

int axisOf(const Reader& rd, const json& axes, const char* key, const std::string& prefix = "axes") {
    const std::string name = prefix + "." + key;
    const std::string a = rd.string(axes, key, name);
    if (a == "x") return 0;
    if (a == "y") return 1;
    if (a == "z") return 2;
    rd.fail(name, "must be \"x\", \"y\" or \"z\", not \"" + a + "\"");
}

// An `axes` block (u, v, w), right-handed.
glm::ivec3 readAxes(const Reader& rd, const json& m, const std::string& name) {
    const json& ax = rd.object(m, "axes", name);
    const glm::ivec3 axes(axisOf(rd, ax, "u", name), axisOf(rd, ax, "v", name), axisOf(rd, ax, "w", name));
    if (axes != uvwAxes(Axis(axes.z)))
        rd.fail(name, "must be right-handed: w = x with u = y, v = z; w = y with u = z, v = x; or w = z "
                      "with u = x, v = y");
    return axes;
}

void readVolume(const Reader& rd, const json& m, Atlas& a) {
    const json& vol = rd.object(m, "volume", "volume");
    const json& c = rd.array(vol, "center", "volume.center");
    if (c.size() != 3) rd.fail("volume.center", "must be three numbers");
    for (int k = 0; k < 3; ++k) a.center[k] = rd.number(c[size_t(k)], "volume.center");
    a.radius = rd.number(vol, "radius", "volume.radius");
    a.half_size = rd.number(vol, "half_size", "volume.half_size");
    a.padding = vol.contains("padding") ? rd.number(vol["padding"], "volume.padding") : 0.0;
    if (!(a.radius > 0.0)) rd.fail("volume.radius", "must be above 0");
    if (!(a.half_size >= a.radius)) rd.fail("volume.half_size", "must be at least volume.radius");
    if (!(a.padding >= 0.0 && a.padding < 0.5)) rd.fail("volume.padding", "must be 0 to 0.5");
    a.bakes = {AtlasAxis{}};
    a.bakes.front().axes = readAxes(rd, m, "axes");
}

// A frame's box: finite corners, min <= max, kept within the volume's cube (a box reaching beyond it
// bounds nothing more than the cube does).
Box readBounds(const Reader& rd, const json& b, Atlas& a) {
    const char* name = "frames.list[].bounds";
    Box box;
    if (!b.is_object()) rd.fail(name, "must be an object");
    for (int e = 0; e < 2; ++e) {
        const json& c = rd.array(b, e ? "max" : "min", name);
        if (c.size() != 3) rd.fail(name, "min and max must be three numbers each");
        for (int k = 0; k < 3; ++k) (e ? box.max : box.min)[k] = rd.number(c[size_t(k)], name);
    }
    for (int k = 0; k < 3; ++k)
        if (!(box.min[k] <= box.max[k])) rd.fail(name, "min must not exceed max");
    const glm::dvec3 lo = a.center - a.half_size, hi = a.center + a.half_size;
    box.min = glm::clamp(box.min, lo, hi);
    box.max = glm::clamp(box.max, lo, hi);
    return box;
}

void readFrames(const Reader& rd, const json& m, Atlas& a) {
    a.resolution = rd.integer(m, "resolution", "resolution", 1, 16384);
    const json& layers = rd.object(m, "layers", "layers");
    a.bakes.front().layers = rd.integer(layers, "count", "layers.count", 1, 64);
    if (layers.contains("sentinel") && rd.number(layers["sentinel"], "layers.sentinel") != 1.0)
        rd.fail("layers.sentinel", "must be 1");
    a.width = a.height = a.resolution;
    if (m.contains("atlas")) {
        const json& at = rd.object(m, "atlas", "atlas");
        a.width = rd.integer(at, "width", "atlas.width", 1, 16384);
        a.height = rd.integer(at, "height", "atlas.height", 1, 16384);
    }
    AtlasLayout& l = a.layout;
    l.tile = a.resolution;
    if (!m.contains("frames")) {  // written by every version-1 baker; tolerated as one frame
        l.cols = l.rows = l.frames = 1;
        a.times = {0.0};
    } else {
        const json& fr = rd.object(m, "frames", "frames");
        l.frames = rd.integer(fr, "count", "frames.count", 1, 4096);
        const json& grid = rd.array(fr, "grid", "frames.grid");
        if (grid.size() != 2) rd.fail("frames.grid", "must be [columns, rows]");
        l.cols = rd.integer(grid[0], "frames.grid[0]", 1, 4096);
        l.rows = rd.integer(grid[1], "frames.grid[1]", 1, 4096);
        l.gutter = rd.integer(fr, "gutter", "frames.gutter", 0, 64);
        if (fr.contains("tile_size") && rd.integer(fr["tile_size"], "frames.tile_size", 1, 16384) != l.tile)
            rd.fail("frames.tile_size", "must equal resolution");
        if (int64_t(l.cols) * l.rows < l.frames) rd.fail("frames.grid", "has fewer tiles than frames.count");
        const json& list = rd.array(fr, "list", "frames.list");
        if (int(list.size()) != l.frames) rd.fail("frames.list", "must have frames.count entries");
        for (size_t k = 0; k < list.size(); ++k) {
            const double t = rd.number(rd.at(list[k], "time", "frames.list[].time"), "frames.list[].time");
            if (!a.times.empty() && t < a.times.back()) rd.fail("frames.list", "times must not decrease");
            a.times.push_back(t);
            if (list[k].is_object() && list[k].contains("bounds")) a.frame_bounds.push_back(readBounds(rd, list[k]["bounds"], a));
        }
        // All or nothing: a renderer falls back to the bounding sphere's quad without them.
        if (!a.frame_bounds.empty() && a.frame_bounds.size() != list.size())
            rd.fail("frames.list[].bounds", "must be given for every frame or for none");
        if (fr.contains("clip") && !fr["clip"].is_null()) {
            const json& c = rd.object(fr, "clip", "frames.clip");
            Clip clip;
            if (c.contains("source")) clip.source = rd.string(c, "source", "frames.clip.source");
            if (c.contains("name") && c["name"].is_string()) clip.name = c["name"].get<std::string>();
            if (c.contains("index")) clip.index = rd.integer(c["index"], "frames.clip.index", 0, 1 << 30);
            if (c.contains("start")) clip.start = rd.number(c["start"], "frames.clip.start");
            if (c.contains("end")) clip.end = rd.number(c["end"], "frames.clip.end");
            if (c.contains("period")) clip.period = rd.number(c["period"], "frames.clip.period");
            if (c.contains("loop")) {
                if (!c["loop"].is_boolean()) rd.fail("frames.clip.loop", "must be true or false");
                clip.loop = c["loop"].get<bool>();
            }
            if (clip.source != "gltf" && clip.source != "sequence")
                rd.fail("frames.clip.source", "must be \"gltf\" or \"sequence\"");
            if (clip.period < 0.0) rd.fail("frames.clip.period", "must not be negative");
            a.clip = clip;
        }
    }
    if (l.width() != a.width || l.height() != a.height)
        rd.fail("atlas", "is " + std::to_string(a.width) + " x " + std::to_string(a.height) +
                             " but the frame grid needs " + std::to_string(l.width()) + " x " +
                             std::to_string(l.height()));
}

// A file name inside the atlas folder: relative, one component, no NUL.
std::string fileName(const Reader& rd, const json& f, const std::string& map) {
    const std::string name = rd.string(f, "file", map + ".files[].file");
    const std::filesystem::path p(name);
    if (name.empty() || name.find('\0') != std::string::npos || p.is_absolute() || p.has_parent_path() ||
        name == "." || name == "..")
        rd.fail(map + ".files[].file", "'" + name + "' must be a file name inside the atlas folder");
    return name;
}

// A map's files; every layer 0..layers-1 held by exactly one channel.
// Block maps (blocks: their vkFormat, version 4's --textures bc and astc, `family` which): one KTX2 array
// holding every layer in order, its `format` naming the vkFormat (bc: normals BC5_UNORM_BLOCK, albedo
// BC1_RGBA_SRGB_BLOCK or BC3_SRGB_BLOCK; astc: ASTC_4x4_UNORM_BLOCK and ASTC_4x4_SRGB_BLOCK).
std::vector<MapFile> readFiles(const Reader& rd, const json& m, const std::string& key, const std::string& map,
                               size_t per_file, int layers, uint32_t* blocks = nullptr,
                               TextureEncoding family = TextureEncoding::Bc) {
    const json& files = rd.array(rd.object(m, key, map), "files", map + ".files");
    if (blocks) {
        const std::string c = textureEncodingNames()[size_t(family)];
        if (files.size() != 1) rd.fail(map + ".files", "must be one KTX2 array (compression " + c + ")");
        const std::string f = rd.string(files[0], "format", map + ".files[].format");
        const uint32_t want = key == "normal" ? normalBlockFormat(family)
                                              : albedoBlockFormat(family, f != "BC3_SRGB_BLOCK");
        if (f != vkFormatName(want))
            rd.fail(map + ".files[].format",
                    quotedWord(f) + " is not " +
                        (key == "normal" ? vkFormatName(want)
                         : family == TextureEncoding::Astc ? "ASTC_4x4_SRGB_BLOCK"
                                                           : "BC1_RGBA_SRGB_BLOCK or BC3_SRGB_BLOCK") +
                        " (compression " + c + ")");
        if (*blocks && *blocks != want) rd.fail(map + ".files[].format", "must be the same on every axis");
        *blocks = want;
        const json& ls = rd.array(files[0], "layers", map + ".files[].layers");
        if (ls.size() != size_t(layers)) rd.fail(map + ".files[].layers", "must list every layer, 0 to " + std::to_string(layers - 1));
        MapFile mf;
        mf.file = fileName(rd, files[0], map);
        if (mf.file.size() < 5 || mf.file.substr(mf.file.size() - 5) != ".ktx2") rd.fail(map + ".files[].file", "must be a .ktx2 file (compression " + c + ")");
        for (int k = 0; k < layers; ++k) {
            if (rd.integer(ls[size_t(k)], map + ".files[].layers[]", 0, layers - 1) != k)
                rd.fail(map + ".files[].layers", "must list the layers in order");
            mf.layers.push_back(k);
        }
        return {mf};
    }
    std::vector<MapFile> out;
    std::vector<int> held(size_t(layers), 0);
    for (const json& f : files) {
        MapFile mf;
        mf.file = fileName(rd, f, map);
        const json& ls = rd.array(f, "layers", map + ".files[].layers");
        if (ls.empty() || ls.size() > per_file)
            rd.fail(map + ".files[].layers",
                    per_file == 1 ? std::string("must list one layer") : "must list 1 to " + std::to_string(per_file) + " layers");
        for (const json& l : ls) {
            const int k = l.is_null() ? -1 : rd.integer(l, map + ".files[].layers[]", 0, layers - 1);
            if (k >= 0 && held[size_t(k)]++) rd.fail(map + ".files", "hold layer " + std::to_string(k) + " twice");
            mf.layers.push_back(k);
        }
        out.push_back(mf);
    }
    for (int k = 0; k < layers; ++k)
        if (!held[size_t(k)]) rd.fail(map + ".files", "hold no layer " + std::to_string(k));
    return out;
}

// A map's `compression`: absent (PNG images: Png), "bc" or "astc" (version 4).
TextureEncoding compressed(const Reader& rd, const json& map, const std::string& name, const Atlas& a) {
    if (!map.contains("compression")) return TextureEncoding::Png;
    const std::string c = rd.string(map, "compression", name + ".compression");
    TextureEncoding t = TextureEncoding::Png;
    if (!parseTextureEncoding(c, t) || !blockMaps(t)) rd.fail(name + ".compression", quotedWord(c) + " is not bc or astc");
    if (a.version < 4) rd.fail(name + ".compression", "needs manifest version 4");
    return t;
}

// The block family a map's vkFormat belongs to (the axes after the primary read theirs from it).
TextureEncoding familyOf(uint32_t vk_format) {
    return isAstcFormat(vk_format) ? TextureEncoding::Astc : TextureEncoding::Bc;
}

void readMaps(const Reader& rd, const json& m, Atlas& a) {
    const std::string df = rd.string(rd.object(m, "depth", "depth"), "format", "depth.format");
    if (!parseDepthFormat(df, a.depth_format)) {
        std::string names;
        for (const std::string& n : depthFormatNames()) names += (names.empty() ? "" : ", ") + n;
        rd.fail("depth.format", quotedWord(df) + " is not one of " + names);
    }
    AtlasAxis& primary = a.bakes.front();
    primary.depth_files = readFiles(rd, m, "depth", "depth", 4, primary.layers);
    a.has_normal = m.contains("normal");
    if (a.has_normal) {
        const std::string nf = rd.string(rd.object(m, "normal", "normal"), "format", "normal.format");
        if (!parseNormalFormat(nf, a.normal_format)) rd.fail("normal.format", quotedWord(nf) + " is not oct16 or xyz8");
        const TextureEncoding normal_c = compressed(rd, m["normal"], "normal", a);
        if (blockMaps(normal_c) && a.normal_format != NormalFormat::Oct16)
            rd.fail("normal.format", "must be oct16 with compression " + textureEncodingNames()[size_t(normal_c)]);
        primary.normal_files = readFiles(rd, m, "normal", "normal", a.normal_format == NormalFormat::Oct16 ? 2 : 1,
                                         primary.layers, blockMaps(normal_c) ? &a.normal_blocks : nullptr, normal_c);
    }
    a.has_albedo = m.contains("albedo");
    if (a.has_albedo) {
        const TextureEncoding albedo_c = compressed(rd, rd.object(m, "albedo", "albedo"), "albedo", a);
        primary.albedo_files = readFiles(rd, m, "albedo", "albedo", 1, primary.layers,
                                         blockMaps(albedo_c) ? &a.albedo_blocks : nullptr, albedo_c);
    }
}

bool sameFiles(const std::vector<MapFile>& x, const std::vector<MapFile>& y) {
    if (x.size() != y.size()) return false;
    for (size_t k = 0; k < x.size(); ++k)
        if (x[k].file != y[k].file || x[k].layers != y[k].layers) return false;
    return true;
}

// Version 2's `axis_bakes`: one block per bake axis, distinct axes, the first the top-level (primary) one.
void readAxisBakes(const Reader& rd, const json& m, Atlas& a) {
    const json& list = rd.array(m, "axis_bakes", "axis_bakes");
    if (list.empty() || list.size() > 3) rd.fail("axis_bakes", "must list 1 to 3 bake axes");
    std::vector<AtlasAxis> bakes;
    for (size_t k = 0; k < list.size(); ++k) {
        const std::string at = "axis_bakes[" + std::to_string(k) + "]";
        const json& b = list[k];
        AtlasAxis ax;
        ax.axes = readAxes(rd, b, at + ".axes");
        for (const AtlasAxis& other : bakes)
            if (other.axes.z == ax.axes.z) rd.fail(at, std::string("bakes axis ") + axisName(ax.axes.z) + " twice");
        ax.layers = rd.integer(rd.object(b, "layers", at + ".layers"), "count", at + ".layers.count", 2, 64);
        ax.depth_files = readFiles(rd, b, "depth", at + ".depth", 4, ax.layers);
        if (a.has_normal != b.contains("normal") || a.has_albedo != b.contains("albedo"))
            rd.fail(at, "must hold the maps the atlas lists (normal and albedo as the top level)");
        if (a.has_normal)
            ax.normal_files = readFiles(rd, b, "normal", at + ".normal", a.normal_format == NormalFormat::Oct16 ? 2 : 1,
                                        ax.layers, a.normal_blocks ? &a.normal_blocks : nullptr, familyOf(a.normal_blocks));
        if (a.has_albedo)
            ax.albedo_files = readFiles(rd, b, "albedo", at + ".albedo", 1, ax.layers, a.albedo_blocks ? &a.albedo_blocks : nullptr,
                                        familyOf(a.albedo_blocks));
        bakes.push_back(ax);
    }
    const AtlasAxis& p = bakes.front();
    const AtlasAxis& top = a.bakes.front();
    if (p.axes != top.axes || p.layers != top.layers || !sameFiles(p.depth_files, top.depth_files) ||
        !sameFiles(p.normal_files, top.normal_files) || !sameFiles(p.albedo_files, top.albedo_files))
        rd.fail("axis_bakes[0]", "must be the primary axis the top level describes (axes, layers, files)");
    a.bakes = bakes;
}

void readOptics(const Reader& rd, const json& m, Atlas& a) {
    if (!m.contains("optics") || m["optics"].is_null()) return;
    const json& op = rd.object(m, "optics", "optics");
    if (op.contains("ior")) {
        const double ior = rd.number(op["ior"], "optics.ior");
        if (!(ior > 0.0)) rd.fail("optics.ior", "must be above 0");
        a.optics.ior = float(ior);
    }
    if (op.contains("absorption")) {
        const json& ab = rd.array(op, "absorption", "optics.absorption");
        if (ab.size() != 3) rd.fail("optics.absorption", "must be three numbers");
        for (int c = 0; c < 3; ++c) {
            const double v = rd.number(ab[size_t(c)], "optics.absorption");
            if (v < 0.0) rd.fail("optics.absorption", "must be three numbers of 0 or more");
            a.optics.absorption[c] = float(v);
        }
    }
}

}  // namespace

nlohmann::json readManifest(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(ErrorCode::BadAtlas, dir, "is not an atlas folder");
    const fs::path mp = fs::path(dir) / "manifest.json";
    // The input rules (input_file.h): a regular file inside the atlas folder (a link out of it is refused
    // before it is opened), at most 64 MiB (a manifest of 4096 frames is about 2 MiB; a 200 MB one of a valid
    // manifest and a huge array aborted with bad_alloc), nested at most 512 levels deep.
    InputRules rules;
    rules.what = "manifest";
    rules.inside = dir;
    rules.inside_name = "the atlas folder";
    rules.max_bytes = uint64_t(64) << 20;
    rules.code = ErrorCode::BadAtlas;
    const std::string text = readInputFile(mp.string(), rules);
    checkJsonDepth(text, mp.string(), 512, ErrorCode::BadAtlas);
    json m = json::parse(text, nullptr, false);
    if (m.is_discarded() || !m.is_object()) throw Error(ErrorCode::BadAtlas, mp.string(), "is not valid JSON");
    if (!m.contains("format") || !m["format"].is_string() || m["format"].get<std::string>() != kManifestFormat)
        throw Error(ErrorCode::BadAtlas, mp.string(), std::string("is not a ") + kManifestFormat + " manifest");
    if (!m.contains("version") || !m["version"].is_number_integer() ||
        m["version"].get<int64_t>() < kOldestManifestVersion || m["version"].get<int64_t>() > kManifestVersion)
        throw Error(ErrorCode::BadAtlas, mp.string(),
                    "has manifest version " + (m.contains("version") ? m["version"].dump() : std::string("(none)")) +
                        "; this impostor reads versions " + std::to_string(kOldestManifestVersion) + " to " +
                        std::to_string(kManifestVersion));
    return m;
}

Atlas readAtlas(const std::string& dir) {
    Atlas a;
    a.dir = dir;
    a.document = readManifest(dir);
    const Reader rd((std::filesystem::path(dir) / "manifest.json").string());
    const json& m = a.document;
    a.version = m["version"].get<int>();
    readVolume(rd, m, a);
    readFrames(rd, m, a);
    readMaps(rd, m, a);
    if (a.version >= 2) readAxisBakes(rd, m, a);
    readOptics(rd, m, a);
    // Optional (manifests before 2026-12-20 have none: their open pieces were not shells by topology).
    if (m.contains("open_surfaces") && m["open_surfaces"].is_object()) {
        const json& os = m["open_surfaces"];
        if (os.contains("open_triangles") && os["open_triangles"].is_number_unsigned())
            a.open_shell_triangles = os["open_triangles"].get<uint64_t>();
    }
    if (m.contains("source") && m["source"].is_object()) {
        const json& src = m["source"];
        if (src.contains("file") && src["file"].is_string()) a.source_file = src["file"].get<std::string>();
        if (src.contains("sha1") && src["sha1"].is_string()) a.source_sha1 = src["sha1"].get<std::string>();
    }
    return a;
}

double Atlas::period() const {
    const int n = frameCount();
    if (clip && clip->period > 0.0) return clip->period;
    if (n <= 1) return 0.0;
    return (times.back() - times.front()) * n / (n - 1);
}

int Atlas::frameAt(double t) const {
    const int n = frameCount();
    if (n <= 1 || !std::isfinite(t)) return 0;
    const double start = times.front(), p = period();
    double local = p > 0.0 ? std::fmod(t - start, p) : 0.0;
    if (local < 0.0) local += p;
    int k = 0;
    while (k + 1 < n && times[size_t(k + 1)] - start <= local + 1e-9) ++k;
    return k;
}

glm::dvec3 Atlas::toTexture(const glm::dvec3& p) const {
    const glm::dvec3 t = (p - center) / (2.0 * half_size) + 0.5;
    const glm::ivec3& axes = primary().axes;
    return {t[axes.x], t[axes.y], t[axes.z]};
}

}  // namespace libbake
