// The shader's derived textures, computed, written and read back (libbake/shader_data.h).
#include "libbake/shader_data.h"

#include "libbake/gpu_bytes.h"
#include "libbake/sparse_depth.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "libbake/error.h"

namespace fs = std::filesystem;

namespace libbake {

LayerStack joinStacks(std::vector<LayerStack> axes, glm::ivec3& layers, glm::ivec3& base) {
    layers = glm::ivec3(0);
    base = glm::ivec3(0);
    if (axes.size() == 1) {
        layers.x = axes[0].layers;
        return std::move(axes[0]);
    }
    LayerStack joined;
    const LayerStack& first = axes.at(0);
    joined.resolution = first.resolution, joined.width = first.width, joined.height = first.height;
    int total = 0;
    for (size_t k = 0; k < axes.size() && k < 3; ++k) {
        base[int(k)] = k ? (total + 3) / 4 * 4 : 0;
        layers[int(k)] = axes[k].layers;
        total = base[int(k)] + axes[k].layers;
    }
    joined.layers = total;
    // One allocation per map, each axis copied to its base (the gaps: the sentinel, no normal, no albedo).
    const size_t plane = size_t(first.width) * size_t(first.height), count = plane * size_t(total);
    joined.depth.assign(count, 1.0f);
    if (!first.normal.empty()) joined.normal.assign(count, 0u);
    if (!first.albedo.empty()) joined.albedo.assign(count, 0u);
    for (size_t k = 0; k < axes.size() && k < 3; ++k) {
        const LayerStack& st = axes[k];
        const size_t at = plane * size_t(base[int(k)]);
        std::copy(st.depth.begin(), st.depth.end(), joined.depth.begin() + std::ptrdiff_t(at));
        if (!joined.normal.empty()) std::copy(st.normal.begin(), st.normal.end(), joined.normal.begin() + std::ptrdiff_t(at));
        if (!joined.albedo.empty()) std::copy(st.albedo.begin(), st.albedo.end(), joined.albedo.begin() + std::ptrdiff_t(at));
        axes[k] = LayerStack{};  // freed as it goes: the peak is the joined stack and one axis
    }
    return joined;
}

LayerStack joinAxes(const Atlas& a, glm::ivec3& layers, glm::ivec3& base) {
    std::vector<LayerStack> axes;
    for (size_t k = 0; k < std::max<size_t>(1, a.bakes.size()); ++k) axes.push_back(readAtlasLayers(a, k));
    return joinStacks(std::move(axes), layers, base);
}

PyramidReach defaultReach(bool opaque, int axes) {
    return opaque && axes <= 1 ? PyramidReach::Own : PyramidReach::Smooth;
}

PyramidReach storedReach(int axes) {
    return defaultReach(true, axes);
}

const char* reachName(PyramidReach reach) {
    return reach == PyramidReach::Own ? "own" : reach == PyramidReach::Smooth ? "smooth" : "bilinear";
}

namespace {

constexpr int kUnionGapCap = 127;  // below 128: an unmarked texel never reads as marked (> 0.5)

template <typename T>
void append(std::vector<uint8_t>& out, const T* data, size_t count) {
    const size_t at = out.size();
    out.resize(at + count * sizeof(T));
    std::memcpy(out.data() + at, data, count * sizeof(T));
}

Ktx2Image unionTexture(const Atlas& a, const std::vector<OccupancyPyramid>& axes, int max_3d_size, int& first_level) {
    Ktx2Image img;
    const int tiles = axes[0].tiles;
    const int size = unionGridSide({axes[0].size, axes[0].levels}, tiles, max_3d_size);
    if (size == 0) return img;  // too many frames for a useful grid: the march reads every axis's pyramid
    std::vector<glm::ivec3> to_axis;
    for (const AtlasAxis& b : a.bakes) {
        glm::ivec3 t(0);
        for (int c = 0; c < 3; ++c)
            for (int p = 0; p < 3; ++p)
                if (a.primary().axes[p] == b.axes[c]) t[c] = p;
        to_axis.push_back(t);
    }
    const UnionGrid u = unionGrid(axes, to_axis, a.resolution, size);
    img.vk_format = uint32_t(VkFormat::R8_UNORM);
    img.width = img.height = size;
    img.depth = size * tiles;
    for (size_t k = 0; k < u.data.size(); ++k) {
        std::vector<uint8_t> texels =
            k == 0 ? chessboardDistance(u.data[0], size, tiles, kUnionGapCap) : std::vector<uint8_t>(u.data[k].size(), 0);
        if (texels.size() != u.data[k].size()) throw Error(ErrorCode::Internal, a.dir, "the union grid's distances do not match its size");
        for (size_t i = 0; i < texels.size(); ++i)
            if (u.data[k][i]) texels[i] = 255;
        img.levels.push_back(std::move(texels));
    }
    first_level = u.first_level;
    return img;
}

}  // namespace

PyramidTextures pyramidTextures(const Atlas& a, const LayerStack& st, const glm::ivec3& layers, const glm::ivec3& base,
                                PyramidReach reach, int max_3d_size, const std::vector<uint16_t>* smooth_mask,
                                PyramidShape shape) {
    const int axis_count = std::max(1, int(a.bakes.size()));
    const std::vector<uint16_t> computed =
        reach == PyramidReach::Smooth && !smooth_mask ? smoothFootprints(st) : std::vector<uint16_t>{};
    const std::vector<uint16_t>& mask = smooth_mask ? *smooth_mask : computed;
    std::vector<OccupancyPyramid> axes(static_cast<size_t>(axis_count));
    tbb::parallel_for(0, axis_count, [&](int k) {
        axes[size_t(k)] = occupancyPyramid(st, a.layout, base[k], layers[k], reach, reach == PyramidReach::Smooth ? &mask : nullptr, shape);
    });
    const OccupancyPyramid& p0 = axes[0];
    if (p0.levels < 1) throw Error(ErrorCode::Internal, a.dir, "no occupancy pyramid of that shape holds a " + std::to_string(a.layout.tile) + "-texel tile");
    PyramidTextures t;
    t.reach = reach;
    t.pyramid.vk_format = uint32_t(VkFormat::R16G16B16A16_UNORM);
    t.pyramid.width = t.pyramid.height = p0.size;
    t.pyramid.layers = p0.tiles * axis_count;
    for (int level = 0; level < p0.levels; ++level) {
        const size_t plane = size_t(p0.size >> level) * size_t(p0.size >> level);
        std::vector<uint8_t> texels;
        texels.reserve(plane * size_t(t.pyramid.layers) * 8);
        for (int f = 0; f < p0.tiles; ++f)
            for (int k = 0; k < axis_count; ++k) append(texels, axes[size_t(k)].data[size_t(level)][size_t(f) * plane].data(), plane * 4);
        t.pyramid.levels.push_back(std::move(texels));
    }
    if (axis_count > 1) t.union_grid = unionTexture(a, axes, max_3d_size, t.union_first_level);
    return t;
}

Ktx2Image smoothMaskTexture(const LayerStack& st, const std::vector<uint16_t>* smooth_mask) {
    Ktx2Image img;
    img.vk_format = uint32_t(VkFormat::R16_UINT);
    img.width = st.width;
    img.height = st.height;
    const std::vector<uint16_t> computed = smooth_mask ? std::vector<uint16_t>{} : smoothFootprints(st);
    const std::vector<uint16_t>& mask = smooth_mask ? *smooth_mask : computed;
    img.levels.emplace_back();
    append(img.levels.back(), mask.data(), mask.size());
    return img;
}

uint32_t packNormal10(const glm::vec3& v) {
    auto unorm10 = [](float c) { return uint32_t(std::lround(std::clamp(c * 0.5f + 0.5f, 0.0f, 1.0f) * 1023.0f)); };
    return unorm10(v.x) | (unorm10(v.y) << 10) | (unorm10(v.z) << 20) | (3u << 30);
}

Ktx2Image normalMipTexture(const LayerStack& st) {
    Ktx2Image img;
    const std::vector<std::vector<glm::vec3>> mips = normalMipLevels(st, kNormalMipLevels);
    if (mips.empty()) return img;
    img.vk_format = uint32_t(VkFormat::A2B10G10R10_UNORM_PACK32);
    img.width = std::max(1, st.width >> 1);
    img.height = std::max(1, st.height >> 1);
    img.layers = st.layers;
    for (const std::vector<glm::vec3>& level : mips) {
        std::vector<uint32_t> n(level.size());
        for (size_t i = 0; i < level.size(); ++i) n[i] = packNormal10(level[i]);
        img.levels.emplace_back();
        append(img.levels.back(), n.data(), n.size());
    }
    return img;
}

// Each bake axis's (u, v, w) and where its layers lie in the joined stack, as innerBall, layersBox and
// forEachLayerCell take them.
static void axisStacks(const Atlas& a, const glm::ivec3& layers, const glm::ivec3& base, std::vector<glm::ivec3>& axes,
                       std::vector<int>& first, std::vector<int>& count) {
    for (size_t k = 0; k < std::max<size_t>(1, a.bakes.size()); ++k) {
        axes.push_back(a.bakes[k].axes);
        first.push_back(base[int(k)]);
        count.push_back(layers[int(k)]);
    }
}

Ktx2Image boundsTexture(const Atlas& a, const LayerStack& st, const glm::ivec3& layers, const glm::ivec3& base) {
    const bool has_bounds = !a.frame_bounds.empty() && int(a.frame_bounds.size()) == a.frameCount();
    const double H = a.half_size, texel = 1.0 / a.resolution;
    std::vector<glm::ivec3> axes;
    std::vector<int> first, count;
    axisStacks(a, layers, base, axes, first, count);
    std::vector<float> texels;
    for (int f = 0; f < a.frameCount(); ++f) {
        Box b = has_bounds ? a.frame_bounds[size_t(f)] : Box{a.center - H, a.center + H};
        if (has_bounds) {
            // Never trust the manifest to cover what the layers hold: a box too small (a hand-edited or
            // hostile manifest) would cut the picture. Widened to every covered column's cell and layers,
            // and a texel (what filtering reaches); a bake's own box already holds them.
            const Box held = layersBox(st, a.layout, f, axes, first, count, a.center, a.half_size);
            b.min = glm::max(glm::min(b.min, held.min), a.center - H);
            b.max = glm::min(glm::max(b.max, held.max), a.center + H);
        }
        const InnerBall ball = innerBall(st, a.layout, f, axes, first, count, 1.5 * texel, 0.1 * a.radius / (2.0 * H));
        for (const glm::dvec3& c : {b.min, b.max}) {
            const glm::vec3 v(c - a.center);
            texels.insert(texels.end(), {v.x, v.y, v.z, c == b.min ? float(ball.inside * 2.0 * H) : 0.0f});
        }
        const glm::vec3 c((ball.center - 0.5) * (2.0 * H));
        texels.insert(texels.end(), {c.x, c.y, c.z, float(ball.radius * 2.0 * H)});
    }
    Ktx2Image img;
    img.vk_format = uint32_t(VkFormat::R32G32B32A32_SFLOAT);
    img.width = 3;
    img.height = a.frameCount();
    img.levels.emplace_back();
    append(img.levels.back(), texels.data(), texels.size());
    return img;
}

std::array<float, 20> dopSlabs(const Atlas& a, const LayerStack& st, const glm::ivec3& layers,
                                const glm::ivec3& base, int frame) {
    glm::dvec3 dirs[10];
    for (int i = 0; i < 10; ++i) dirs[i] = glm::dvec3(kDopDirections[i][0], kDopDirections[i][1], kDopDirections[i][2]);
    std::vector<glm::ivec3> axes;
    std::vector<int> first, count;
    axisStacks(a, layers, base, axes, first, count);
    const glm::ivec3 primary = a.primary().axes;
    double lo[10], hi[10];
    std::fill(lo, lo + 10, std::numeric_limits<double>::infinity());
    std::fill(hi, hi + 10, -std::numeric_limits<double>::infinity());
    forEachLayerCell(st, a.layout, frame, axes, first, count, [&](const glm::dvec3& cl, const glm::dvec3& ch) {
        const glm::dvec3 pl(cl[primary.x], cl[primary.y], cl[primary.z]), ph(ch[primary.x], ch[primary.y], ch[primary.z]);
        for (int i = 0; i < 10; ++i) {
            const glm::dvec3& n = dirs[i];
            double least = 0.0, most = 0.0;
            for (int k = 0; k < 3; ++k) {
                least += n[k] * (n[k] > 0.0 ? pl[k] : ph[k]);
                most += n[k] * (n[k] > 0.0 ? ph[k] : pl[k]);
            }
            lo[i] = std::min(lo[i], least);
            hi[i] = std::max(hi[i], most);
        }
    });
    const double texel = 1.0 / std::max(1, st.resolution);
    float flo[10], fhi[10];
    for (int i = 0; i < 10; ++i) {
        const double widen = texel * (std::abs(dirs[i].x) + std::abs(dirs[i].y) + std::abs(dirs[i].z));
        if (!(lo[i] <= hi[i])) lo[i] = 1.0, hi[i] = 0.0;
        else lo[i] -= widen, hi[i] += widen;
        flo[i] = std::nextafter(float(lo[i]), -std::numeric_limits<float>::infinity());
        fhi[i] = std::nextafter(float(hi[i]), std::numeric_limits<float>::infinity());
    }
    return {flo[0], flo[1], flo[2], flo[3], fhi[0], fhi[1], fhi[2], fhi[3], flo[4], flo[5], flo[6], flo[7],
            fhi[4], fhi[5], fhi[6], fhi[7], flo[8], flo[9], fhi[8], fhi[9]};
}

Ktx2Image withDopSlabs(const Atlas& a, const LayerStack& st, const glm::ivec3& layers, const glm::ivec3& base,
                       const Ktx2Image& bounds) {
    const int frames = a.frameCount();
    if (bounds.width != 3 || bounds.height != frames || bounds.levels.empty() ||
        bounds.levels[0].size() != size_t(frames) * 12 * sizeof(float))
        throw std::invalid_argument("withDopSlabs: not a bounds texture of this atlas");
    std::vector<std::array<float, 20>> dops(static_cast<size_t>(frames));
    tbb::parallel_for(0, frames, [&](int f) { dops[size_t(f)] = dopSlabs(a, st, layers, base, f); });
    const float* texels = reinterpret_cast<const float*>(bounds.levels[0].data());
    std::vector<float> rows;
    for (int f = 0; f < frames; ++f) {
        rows.insert(rows.end(), texels + size_t(f) * 12, texels + size_t(f) * 12 + 12);
        rows.insert(rows.end(), dops[size_t(f)].begin(), dops[size_t(f)].end());
    }
    Ktx2Image out = bounds;
    out.width = 8;
    out.levels.assign(1, {});
    append(out.levels.back(), rows.data(), rows.size());
    return out;
}

ShaderData computeShaderData(const Atlas& a, const LayerStack& joined, const glm::ivec3& layers, const glm::ivec3& base) {
    ShaderData d;
    // The smooth filter's footprints once, for its mask and the pyramids' reach (both took them before: 42 ms
    // of CPU each on the duck at 512^2, three axes).
    const std::vector<uint16_t> footprints = smoothFootprints(joined);
    const PyramidReach reach = storedReach(int(a.bakes.size()));
    tbb::parallel_invoke([&] { d.smooth_mask = smoothMaskTexture(joined, &footprints); },
                         [&] { d.bounds = boundsTexture(a, joined, layers, base); },
                         [&] { if (!a.normal_blocks) d.normal_mips = normalMipTexture(joined); },  // BC5 normals hold their own
                         [&] { d.pyramids = pyramidTextures(a, joined, layers, base, reach, 2048, &footprints); });
    return d;
}

namespace {

// The files, their manifest keys and what each is for (the manifest documents them for a port).
struct Stored {
    const char* key;
    const char* file;
    const char* what;
};
constexpr Stored kSmoothMask{"smooth_mask", "shader_smooth_mask.ktx2",
                             "the smooth filter's mask: bit s of a texel set where the 2 x 2 texels from it agree on "
                             "layers 4s..4s+3 (bilinear filtering samples one surface there); 2D, one level, atlas size"};
constexpr Stored kNormalMipsFile{"normal_mips", "shader_normal_mips.ktx2",
                                 "the normal maps' mip levels 1 to 6 (each the renormalised mean of the 2 x 2 texels below "
                                 "holding a surface), every axis's layers joined from multiples of 4; upload level k as "
                                 "the normal texture's level k + 1 (its level 0: the normal files)"};
constexpr Stored kPyramid{"pyramid", "shader_pyramid.ktx2",
                          "the hierarchical march's occupancy pyramid: per frame and axis (array layer frame * axes + "
                          "axis) a min-max mipmap over the texel columns, texel = (min, max) of w over layers 0-1, then "
                          "(min, max) over layers 2 to the last; level 0 the smallest power of two holding a tile"};
constexpr Stored kBounds{"bounds", "shader_bounds.ktx2",
                         "per frame (a row of 3 texels, object space less volume.center): the box the proxy covers "
                         "(min with w = the radius inside every axis's solid, then max), then the occluder ball "
                         "(centre, radius; 0: none)"};
constexpr Stored kUnionGrid{"union_grid", "shader_union_grid.ktx2",
                            "several axes: the blocks any axis's pyramid marks, as 3D grids in the primary axis's "
                            "voxels, frames stacked along the third dimension; 255 marked, on level 0 an unmarked "
                            "block's chessboard distance to the nearest marked one (1-127), above it 0; level 0 "
                            "matches the pyramid's level first_level"};

nlohmann::json describe(const Stored& s, const Ktx2Image& img) {
    nlohmann::json j = {{"file", s.file},
                        {"vk_format", img.vk_format},
                        {"format", vkFormatName(img.vk_format)},
                        {"width", img.width},
                        {"height", img.height},
                        {"levels", img.levels.size()},
                        {"bytes", img.bytes()},
                        {"description", s.what}};
    if (img.depth) j["depth"] = img.depth;
    if (img.layers) j["layers"] = img.layers;
    return j;
}

[[noreturn]] void badData(const Atlas& a, const std::string& why) {
    throw Error(ErrorCode::BadAtlas, (fs::path(a.dir) / "manifest.json").string(), "shader_data: " + why);
}

// The stored texture `s` if the manifest lists it, checked against `want` (format, dimensions, `levels`);
// a file claiming more bytes than that is refused before anything is decompressed.
std::optional<Ktx2Image> readStored(const Atlas& a, const nlohmann::json& block, const Stored& s, const Ktx2Image& want,
                                    int levels) {
    if (!block.contains(s.key)) return std::nullopt;
    const nlohmann::json& e = block[s.key];
    if (!e.is_object() || !e.contains("file") || !e["file"].is_string() || e["file"].get<std::string>() != s.file)
        badData(a, std::string(s.key) + ".file must be \"" + s.file + "\"");
    const std::string path = (fs::path(a.dir) / s.file).string();
    Ktx2Image expected = want;
    expected.levels.resize(size_t(levels));
    uint64_t most = 0;
    for (int k = 0; k < levels; ++k) most += expected.levelBytes(k);
    Ktx2Image img = readKtx2(path, 16384, a.dir, most);
    auto dims = [](const Ktx2Image& i) {
        return std::string(vkFormatName(i.vk_format) ? vkFormatName(i.vk_format) : "?") + " " + std::to_string(i.width) +
               " x " + std::to_string(i.height) + (i.depth ? " x " + std::to_string(i.depth) : "") +
               (i.layers ? ", " + std::to_string(i.layers) + " layers" : "");
    };
    if (img.vk_format != want.vk_format || img.width != want.width || img.height != want.height ||
        img.depth != want.depth || img.layers != want.layers || int(img.levels.size()) != levels)
        throw Error(ErrorCode::BadAtlas, path,
                    "holds " + dims(img) + ", " + std::to_string(img.levels.size()) + " levels; this atlas needs " +
                        dims(want) + ", " + std::to_string(levels) + " levels");
    return img;
}

}  // namespace

nlohmann::json writeShaderData(const fs::path& dir, const ShaderData& d) {
    nlohmann::json j;
    std::vector<std::pair<const Stored*, const Ktx2Image*>> out = {
        {&kSmoothMask, &d.smooth_mask}, {&kPyramid, &d.pyramids.pyramid}, {&kBounds, &d.bounds}};
    if (!d.normal_mips.levels.empty()) out.push_back({&kNormalMipsFile, &d.normal_mips});
    if (!d.pyramids.union_grid.levels.empty()) out.push_back({&kUnionGrid, &d.pyramids.union_grid});
    tbb::parallel_for(size_t(0), out.size(), [&](size_t k) { writeKtx2((dir / out[k].first->file).string(), *out[k].second); });
    for (const auto& [s, img] : out) {
        j[s->key] = describe(*s, *img);
        std::error_code ec;
        j[s->key]["file_bytes"] = uint64_t(fs::file_size(dir / s->file, ec));
    }
    j["pyramid"]["reach"] = reachName(d.pyramids.reach);
    if (j.contains("union_grid")) j["union_grid"]["first_level"] = d.pyramids.union_first_level;
    j["description"] =
        "what the impostor shader reads beyond the layer maps, as uploaded (KTX2, Zstandard-compressed levels): "
        "pyramid.reach names the filter it is conservative for (own: nearest texels; smooth: also what the smooth filter blends from the neighbours where the mask lets it)";
    return j;
}

PyramidShape storedPyramidShape(const Atlas& a) {
    // The older shape where the manifest names its side and levels (a power of two of the same side now has
    // fewer levels, so both count).
    const PyramidShape legacy = pyramidShape(a.resolution, true);
    if (!a.document.contains("shader_data")) return pyramidShape(a.resolution);
    const nlohmann::json& block = a.document["shader_data"];
    const bool old = block.is_object() && block.contains("pyramid") && block["pyramid"].is_object() &&
                     block["pyramid"].contains("width") && block["pyramid"]["width"] == legacy.size &&
                     block["pyramid"].contains("levels") && block["pyramid"]["levels"] == legacy.levels;
    return old ? legacy : pyramidShape(a.resolution);
}

std::optional<ShaderData> readShaderData(const Atlas& a) {
    if (!a.document.contains("shader_data")) return std::nullopt;
    const nlohmann::json& block = a.document["shader_data"];
    if (!block.is_object()) badData(a, "must be an object");
    const int axes = std::max(1, int(a.bakes.size()));
    int joined = 0;
    for (size_t k = 0; k < a.bakes.size(); ++k) joined = (k ? (joined + 3) / 4 * 4 : 0) + a.bakes[k].layers;
    const PyramidShape shape = storedPyramidShape(a);
    const int size = shape.size, pyramid_levels = shape.levels;

    ShaderData d;
    d.pyramids.reach = storedReach(axes);
    const std::string reach = block.contains("pyramid") && block["pyramid"].contains("reach") && block["pyramid"]["reach"].is_string()
                                  ? block["pyramid"]["reach"].get<std::string>() : "";
    if (reach != reachName(d.pyramids.reach))
        badData(a, std::string("pyramid.reach must be \"") + reachName(d.pyramids.reach) + "\" for " + std::to_string(axes) + " axes");

    Ktx2Image want;
    want.vk_format = uint32_t(VkFormat::R16_UINT), want.width = a.width, want.height = a.height;
    auto mask = readStored(a, block, kSmoothMask, want, 1);
    want.vk_format = uint32_t(VkFormat::R16G16B16A16_UNORM), want.width = want.height = size, want.layers = a.frameCount() * axes;
    auto pyramid = readStored(a, block, kPyramid, want, pyramid_levels);
    want = Ktx2Image{};
    want.vk_format = uint32_t(VkFormat::R32G32B32A32_SFLOAT), want.width = 3, want.height = a.frameCount();
    auto bounds = readStored(a, block, kBounds, want, 1);
    if (!mask || !pyramid || !bounds) badData(a, "lacks smooth_mask, pyramid or bounds");
    for (size_t i = 0; i < bounds->levels[0].size() / 4; ++i) {
        float v;
        std::memcpy(&v, bounds->levels[0].data() + 4 * i, 4);
        if (!std::isfinite(v)) throw Error(ErrorCode::BadAtlas, (fs::path(a.dir) / kBounds.file).string(), "holds a value that is not a finite number");
    }
    d.bounds = std::move(*bounds);
    d.smooth_mask = std::move(*mask);
    d.pyramids.pyramid = std::move(*pyramid);
    if (a.has_normal && !a.normal_blocks && (a.width > 1 || a.height > 1)) {
        want.vk_format = uint32_t(VkFormat::A2B10G10R10_UNORM_PACK32);
        want.width = std::max(1, a.width >> 1), want.height = std::max(1, a.height >> 1), want.layers = joined;
        auto n = readStored(a, block, kNormalMipsFile, want, normalMipCount(a.width, a.height));
        if (!n) badData(a, "lacks normal_mips");
        d.normal_mips = std::move(*n);
    }
    if (block.contains("union_grid")) {
        const nlohmann::json& u = block["union_grid"];
        if (axes < 2 || !u.is_object() || !u.contains("first_level") || !u["first_level"].is_number_integer() ||
            !u.contains("width") || !u["width"].is_number_integer())
            badData(a, "union_grid needs several axes, an integer first_level and width");
        const int64_t side = u["width"].get<int64_t>(), first = u["first_level"].get<int64_t>();
        // As unionTexture sizes it (unionGridSide, for any 3D limit): a level of the pyramid from 4 up to the
        // cap a side, first_level that level, up to the pyramid's top.
        if (side < 4 || side > std::min(size, kUnionGridMaxSide) || first < 0 || first >= pyramid_levels ||
            (size >> first) != side)
            badData(a, "union_grid.width " + std::to_string(side) + " with first_level " + std::to_string(first) +
                           " does not fit a " + std::to_string(size) + "-texel pyramid of " +
                           std::to_string(pyramid_levels) + " levels");
        want = Ktx2Image{};
        want.vk_format = uint32_t(VkFormat::R8_UNORM), want.width = want.height = int(side), want.depth = int(side) * a.frameCount();
        const int levels = pyramid_levels - int(first);
        d.pyramids.union_grid = std::move(*readStored(a, block, kUnionGrid, want, levels));
        d.pyramids.union_first_level = int(first);
    }
    return d;
}

nlohmann::json addShaderData(const std::string& dir, std::vector<LayerStack> decoded) {
    const Atlas a = readAtlas(dir);
    glm::ivec3 layers, base;
    const LayerStack joined = decoded.empty() ? joinAxes(a, layers, base) : joinStacks(std::move(decoded), layers, base);
    nlohmann::json m = a.document;
    m["shader_data"] = writeShaderData(fs::path(dir), computeShaderData(a, joined, layers, base));
    m["version"] = std::max(3, a.version);  // shader data is version 3's; block maps keep their 4
    // bytes.gpu as the preview stores the layers: the depth slices beyond each axis's first as pages, and the
    // normals and albedo as pages for every slice (PNG maps counted on the layers as a renderer decodes them,
    // block maps on their blocks as the files hold them).
    if (m.contains("bytes") && m["bytes"].contains("gpu_maps") && m["bytes"]["gpu_maps"].is_object()) {
        const bool block_maps = a.normal_blocks || a.albedo_blocks;
        const SparseDepth sparse =
            sparseDepth(joined, int(std::max<size_t>(1, a.bakes.size())), base, block_maps ? kBlockPage : kSparsePage);
        std::vector<int> axis_layers;
        for (const AtlasAxis& ax : a.bakes) axis_layers.push_back(ax.layers);
        const bool sparse_maps = pagedMaps(a, joined, sparse, base).has_value();
        const int whole = wholeDepthLayers(int(axis_layers.size()), joined.layers, a.depth_format, sparse.pairs);
        const GpuBytes g = gpuBytes(a.width, a.height, a.resolution, a.frameCount(), axis_layers, a.depth_format,
                                    a.has_normal, a.has_albedo, a.normal_blocks, a.albedo_blocks, int64_t(sparse.pages),
                                    sparse_maps, int64_t(sparse.map_pages), {}, whole);
        nlohmann::json& maps = m["bytes"]["gpu_maps"];
        maps["depth"] = g.depth;
        maps["normal"] = g.normal;
        maps["albedo"] = g.albedo;
        maps["depth_pages"] = sparse.pages;
        maps["sparse_maps"] = sparse_maps;
        maps["map_pages"] = sparse_maps ? sparse.map_pages : 0;
        maps["map_page_layers"] = kMapPageLayers;  // the layers a map page holds (4 before 2026-12-25)
        maps["whole_depth_layers"] = whole;  // the layers each axis's first slice keeps whole (0: in the pyramid)
        m["bytes"]["gpu"] = g.total();
    }
    if (m.contains("bytes") && m["bytes"].contains("files") && m["bytes"]["files"].is_number_unsigned())
        for (const auto& [key, e] : m["shader_data"].items())
            if (e.is_object()) m["bytes"]["files"] = m["bytes"]["files"].get<uint64_t>() + e["file_bytes"].get<uint64_t>();
    const fs::path path = fs::path(dir) / "manifest.json";
    std::ofstream mf(path);
    mf << m.dump(2) << "\n";
    mf.close();
    if (!mf) throw Error(ErrorCode::OutputFailed, path.string(), "cannot write the manifest");
    return m;
}

}  // namespace libbake
