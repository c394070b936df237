// Writing an atlas: layer images through OpenImageIO, then manifest.json, all into a temporary folder
// beside the target that is renamed into place only when everything was written.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/hash.h>
#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "libbake/atlas.h"
#include "libbake/atomic_write.h"
#include "libbake/error.h"

namespace fs = std::filesystem;

namespace libbake {

nlohmann::json makeManifest(const BakeResult& r, const BakeSettings& s, const SourceInfo& src,
                            const nlohmann::json& files, const AtlasLayout& layout);

namespace {

[[noreturn]] void outputFailed(const std::string& path, const std::string& why) {
    throw Error(ErrorCode::OutputFailed, path, why);
}

template <typename T>
void writeImage(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type,
                const std::vector<T>& pixels, OIIO::TypeDesc file_type, int png_level) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) outputFailed(path, "OpenImageIO cannot write this format: " + OIIO::geterror());
    OIIO::ImageSpec spec(w, h, channels, file_type);
    static const char* names[] = {"R", "G", "B", "A"};
    spec.channelnames.assign(names, names + channels);
    // Data, not colour: keep every channel's values as they are (no premultiplication by "alpha").
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (file_type == OIIO::TypeDesc::HALF || file_type == OIIO::TypeDesc::FLOAT)
        spec.attribute("compression", "zip");
    else
        spec.attribute("png:compressionLevel", png_level);
    if (!out->open(path, spec)) outputFailed(path, out->geterror());
    if (!out->write_image(type, pixels.data())) outputFailed(path, out->geterror());
    if (!out->close()) outputFailed(path, out->geterror());
}

}  // namespace

MeshOptics opticsOf(const libtrace::Mesh& mesh) {
    MeshOptics o;
    for (const libtrace::Material& m : mesh.materials) {
        if (!m.has_ior && !m.has_transmission && !m.has_volume) continue;
        o.material = m.name;
        if (m.has_ior) {
            o.ior = m.ior;
            o.from.push_back("KHR_materials_ior");
        }
        if (m.has_transmission) {
            o.transmission = m.transmission;
            o.from.push_back("KHR_materials_transmission");
        }
        if (m.has_volume) {
            o.from.push_back("KHR_materials_volume");
            if (m.attenuation_distance > 0.0f)
                for (int c = 0; c < 3; ++c)
                    o.absorption[c] = -std::log(std::max(double(m.attenuation_color[c]), 1e-6)) / m.attenuation_distance;
        }
        break;
    }
    return o;
}

SourceInfo describeSource(const std::string& path) {
    SourceInfo info;
    info.path = path;
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(ErrorCode::InputMissing, path, "cannot be opened for reading");
    OIIO::SHA1 sha;
    std::vector<char> buf(1 << 20);
    while (f) {
        f.read(buf.data(), std::streamsize(buf.size()));
        std::streamsize n = f.gcount();
        if (n > 0) {
            sha.append(buf.data(), size_t(n));
            info.bytes += uint64_t(n);
        }
    }
    info.sha1 = sha.digest();
    return info;
}

void checkOutputDir(const std::string& out_dir) {
    checkOutputFolder(out_dir, "manifest.json");
}

void checkOutputFolder(const std::string& out_dir, const std::string& marker) {
    if (out_dir.empty()) outputFailed(out_dir, "no output folder given");
    std::error_code ec;
    fs::path out(out_dir);
    // Missing parent folders are created when the atlas is written; the nearest existing one must be a
    // writable folder.
    fs::path parent = fs::absolute(out, ec).lexically_normal().parent_path();
    while (!parent.empty() && !fs::exists(parent, ec) && parent != parent.root_path())
        parent = parent.parent_path();
    if (!fs::is_directory(parent, ec)) outputFailed(out_dir, parent.string() + " is not a folder");
    if (access(parent.c_str(), W_OK) != 0)
        outputFailed(out_dir, "folder " + parent.string() + " is not writable");
    if (fs::exists(out, ec)) {
        if (!fs::is_directory(out, ec)) outputFailed(out_dir, "exists and is not a folder");
        if (!fs::is_empty(out, ec) && !fs::is_regular_file(out / marker, ec))
            outputFailed(out_dir, "exists, is not empty and holds no " +
                                      std::string(marker == "manifest.json" ? "atlas (manifest.json)" : marker) +
                                      "; refusing to replace it");
    }
}

namespace {

// Depth: four layers per RGBA image, PNG (u8, u16) or OpenEXR (f16, f32).
nlohmann::json writeDepthFiles(const fs::path& tmp, const LayerStack& st, DepthFormat format, int level,
                               const std::string& tag) {
    const int W = st.width, H = st.height, L = st.layers;
    const size_t plane = size_t(W) * size_t(H);
    nlohmann::json files = nlohmann::json::array();
    const bool float_depth = format == DepthFormat::F16 || format == DepthFormat::F32;
    const std::string dext = float_depth ? ".exr" : ".png";
    const int count = (L + 3) / 4;
    std::vector<nlohmann::json> list(static_cast<size_t>(count));
    tbb::parallel_for(0, count, [&](int k) {
        std::string name = "depth_" + tag + std::to_string(k) + dext;
        nlohmann::json layers = nlohmann::json::array();
        std::vector<float> px(plane * 4, 1.0f);
        for (int c = 0; c < 4; ++c) {
            int layer = 4 * k + c;
            if (layer < L) {
                layers.push_back(layer);
                for (size_t i = 0; i < plane; ++i)
                    px[i * 4 + size_t(c)] = st.depth[size_t(layer) * plane + i];
            } else {
                layers.push_back(nullptr);
            }
        }
        OIIO::TypeDesc ft = format == DepthFormat::U8    ? OIIO::TypeDesc::UINT8
                            : format == DepthFormat::U16 ? OIIO::TypeDesc::UINT16
                            : format == DepthFormat::F16 ? OIIO::TypeDesc::HALF
                                                                 : OIIO::TypeDesc::FLOAT;
        // OIIO converts float [0, 1] to unorm with rounding to nearest, as toUnorm8/16 do.
        writeImage((tmp / name).string(), W, H, 4, OIIO::TypeDesc::FLOAT, px, ft, level);
        list[size_t(k)] = {{"file", name}, {"layers", layers}};
    });
    for (const auto& f : list) files.push_back(f);
    return files;
}

// Normals: oct16 (two layers per RGBA16 PNG) or xyz8 (one RGB8 PNG per layer).
nlohmann::json writeNormalFiles(const fs::path& tmp, const LayerStack& st, NormalFormat format, int level,
                                const std::string& tag) {
    const int W = st.width, H = st.height, L = st.layers;
    const size_t plane = size_t(W) * size_t(H);
    nlohmann::json files = nlohmann::json::array();
    const bool oct = format == NormalFormat::Oct16;
    const int per_file = oct ? 2 : 1;
    const int count = (L + per_file - 1) / per_file;
    std::vector<nlohmann::json> list(static_cast<size_t>(count));
    tbb::parallel_for(0, count, [&](int k) {
        std::string name = "normal_" + tag + std::to_string(k) + ".png";
        nlohmann::json layers = nlohmann::json::array();
        if (oct) {
            std::vector<uint16_t> px(plane * 4, 0);
            for (int j = 0; j < 2; ++j) {
                int layer = 2 * k + j;
                if (layer >= L) {
                    layers.push_back(nullptr);
                    continue;
                }
                layers.push_back(layer);
                for (size_t i = 0; i < plane; ++i) {
                    const uint32_t n = st.normal[size_t(layer) * plane + i];
                    px[i * 4 + size_t(2 * j)] = uint16_t(n & 0xFFFFu);
                    px[i * 4 + size_t(2 * j + 1)] = uint16_t(n >> 16);
                }
            }
            writeImage((tmp / name).string(), W, H, 4, OIIO::TypeDesc::UINT16, px, OIIO::TypeDesc::UINT16, level);
        } else {
            std::vector<uint8_t> px(plane * 3, 0);
            layers.push_back(k);
            for (size_t i = 0; i < plane; ++i) {
                if (st.normal[size_t(k) * plane + i] == 0) continue;
                glm::vec3 n = st.normalAt(size_t(k) * plane + i);
                for (int c = 0; c < 3; ++c) px[i * 3 + size_t(c)] = toUnorm8(n[c] * 0.5f + 0.5f);
            }
            writeImage((tmp / name).string(), W, H, 3, OIIO::TypeDesc::UINT8, px, OIIO::TypeDesc::UINT8, level);
        }
        list[size_t(k)] = {{"file", name}, {"layers", layers}};
    });
    for (const auto& f : list) files.push_back(f);
    return files;
}

// Albedo: one RGBA8 PNG per layer.
nlohmann::json writeAlbedoFiles(const fs::path& tmp, const LayerStack& st, int level, const std::string& tag) {
    const int W = st.width, H = st.height, L = st.layers;
    const size_t plane = size_t(W) * size_t(H);
    nlohmann::json files = nlohmann::json::array();
    std::vector<nlohmann::json> list(static_cast<size_t>(L));
    tbb::parallel_for(0, L, [&](int k) {
        std::string name = "albedo_" + tag + std::to_string(k) + ".png";
        std::vector<uint8_t> px(plane * 4, 0);
        for (size_t i = 0; i < plane; ++i) {
            const uint32_t a = st.albedo[size_t(k) * plane + i];
            for (int c = 0; c < 4; ++c) px[i * 4 + size_t(c)] = uint8_t(a >> (8 * c));
        }
        writeImage((tmp / name).string(), W, H, 4, OIIO::TypeDesc::UINT8, px, OIIO::TypeDesc::UINT8, level);
        list[size_t(k)] = {{"file", name}, {"layers", {k}}};
    });
    for (const auto& f : list) files.push_back(f);
    return files;
}

uint64_t axisTextureBytes(int width, int height, int layer_count, const BakeResult& r, const BakeSettings& s) {
    const uint64_t texels = uint64_t(width) * uint64_t(height), layers = uint64_t(layer_count);
    const uint64_t depth_channel = s.depth_format == DepthFormat::U8 ? 1 : s.depth_format == DepthFormat::F32 ? 4 : 2;
    uint64_t texture = texels * (layers + 3) / 4 * 4 * depth_channel;
    if (r.has_normals) texture += texels * layers * (s.normal_format == NormalFormat::Oct16 ? 4 : 3);
    if (r.has_albedo) texture += texels * layers * 4;
    return texture;
}

// One axis's images (file names tagged with the axis after the primary's: depth_x_0.png); returns its
// `depth`, `normal` and `albedo` file lists.
nlohmann::json writeAxisFiles(const fs::path& tmp, const std::vector<LayerStack>& frames, const AtlasLayout& layout,
                              const BakeResult& r, const BakeSettings& s, const std::string& tag) {
    LayerStack tiled;
    if (frames.size() > 1) tiled = tileFrames(frames, layout);
    const LayerStack& st = frames.size() > 1 ? tiled : frames.front();
    // Every image is encoded in parallel (PNG compression is most of a write's time).
    nlohmann::json depth, normal, albedo;
    const int level = std::clamp(s.png_compression, 0, 9);
    tbb::parallel_invoke([&] { depth = writeDepthFiles(tmp, st, s.depth_format, level, tag); },
                         [&] { if (r.has_normals) normal = writeNormalFiles(tmp, st, s.normal_format, level, tag); },
                         [&] { if (r.has_albedo) albedo = writeAlbedoFiles(tmp, st, level, tag); });
    nlohmann::json files;
    files["depth"] = depth;
    if (r.has_normals) files["normal"] = normal;
    if (r.has_albedo) files["albedo"] = albedo;
    // What this axis costs: its maps uncompressed as stored (what a GPU holds) and its files on disk.
    const uint64_t texture = axisTextureBytes(st.width, st.height, st.layers, r, s);
    uint64_t on_disk = 0;
    for (const char* map : {"depth", "normal", "albedo"})
        if (files.contains(map))
            for (const auto& f : files[map]) {
                std::error_code ec;
                const uintmax_t n = fs::file_size(tmp / f["file"].get<std::string>(), ec);
                if (ec) outputFailed((tmp / f["file"].get<std::string>()).string(), "cannot be measured: " + ec.message());
                on_disk += uint64_t(n);
            }
    files["bytes"] = {{"texture", texture}, {"files", on_disk}};
    return files;
}

nlohmann::json writeAtlasFiles(const fs::path& tmp, const BakeResult& r, const BakeSettings& s,
                               const SourceInfo& src) {
    // Frames tiled into one atlas (a static bake is one tile without a gutter), the same layout per axis.
    const int frame_count = int(r.frameCount());
    const AtlasLayout layout = layoutFrames(frame_count, r.stack().resolution, frame_count > 1 ? s.gutter : 0);
    // Every axis alike; the files after the primary's carry their axis in their names.
    nlohmann::json files = writeAxisFiles(tmp, r.primary().frames, layout, r, s, "");
    files["axes"] = nlohmann::json::array({files});
    for (size_t k = 1; k < r.axes.size(); ++k)
        files["axes"].push_back(
            writeAxisFiles(tmp, r.axes[k].frames, layout, r, s, std::string(axisName(int(r.axes[k].axis))) + "_"));
    nlohmann::json manifest = makeManifest(r, s, src, files, layout);
    std::ofstream mf(tmp / "manifest.json");
    mf << manifest.dump(2) << "\n";
    mf.close();
    if (!mf) outputFailed((tmp / "manifest.json").string(), "cannot write the manifest");
    return manifest;
}

}  // namespace

uint64_t textureBytes(const BakeResult& r, const BakeSettings& s) {
    const int frame_count = int(r.frameCount());
    const AtlasLayout layout = layoutFrames(frame_count, r.stack().resolution, frame_count > 1 ? s.gutter : 0);
    uint64_t bytes = 0;
    for (const AxisBake& ab : r.axes) bytes += axisTextureBytes(layout.width(), layout.height(), ab.stack().layers, r, s);
    return bytes;
}

nlohmann::json writeAtlas(const std::string& out_dir, const BakeResult& r, const BakeSettings& s,
                          const SourceInfo& src) {
    checkOutputDir(out_dir);
    nlohmann::json manifest;
    writeFolderAtomically(out_dir, [&](const fs::path& tmp) {
        manifest = writeAtlasFiles(tmp, r, s, src);
        // What was written is read back by the reader every tool uses before it is renamed into place: a bake
        // never leaves an atlas `info` rejects (a time range of inf,inf once wrote null frame times, exit 0).
        try {
            readAtlas(tmp.string());
        } catch (const Error& e) {
            throw Error(ErrorCode::Internal, out_dir,
                        std::string("the atlas written does not read back (nothing was kept): ") + e.what());
        }
    });
    return manifest;
}

}  // namespace libbake
