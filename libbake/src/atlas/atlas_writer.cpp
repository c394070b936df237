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
#include <functional>

#include "libbake/atlas.h"
#include "libbake/atomic_write.h"
#include "libbake/block_compression.h"
#include "libbake/ktx2.h"
#include "libbake/error.h"
#include "libbake/shader_data.h"
#include "atlas/file_pixels.h"

namespace fs = std::filesystem;

namespace libbake {

nlohmann::json makeManifest(const BakeResult& r, const BakeSettings& s, const SourceInfo& src,
                            const nlohmann::json& files, const AtlasLayout& layout);

namespace {

[[noreturn]] void outputFailed(const std::string& path, const std::string& why) {
    throw Error(ErrorCode::OutputFailed, path, why);
}

// Pixels already in the file's type (file_pixels.h), written unconverted.
void writeImage(const std::string& path, int w, int h, const detail::FilePixels& px, int png_level) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) outputFailed(path, "OpenImageIO cannot write this format: " + OIIO::geterror());
    OIIO::ImageSpec spec(w, h, px.channels, px.type);
    static const char* names[] = {"R", "G", "B", "A"};
    spec.channelnames.assign(names, names + px.channels);
    // Alpha holds data (a depth layer), not coverage: no premultiplication on write.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (px.type == OIIO::TypeDesc::HALF || px.type == OIIO::TypeDesc::FLOAT)
        spec.attribute("compression", "zip");
    else
        spec.attribute("png:compressionLevel", png_level);
    if (!out->open(path, spec)) outputFailed(path, out->geterror());
    if (!out->write_image(px.type, px.data.data())) outputFailed(path, out->geterror());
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

void checkOutputDir(const std::string& out_dir, const std::string& input) {
    checkOutputFolder(out_dir, "manifest.json", input);
}

void checkOutputFolder(const std::string& out_dir, const std::string& marker, const std::string& input) {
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
        if (!input.empty()) {
            const fs::path in = fs::weakly_canonical(fs::absolute(input, ec), ec);
            const fs::path folder = fs::weakly_canonical(fs::absolute(out, ec), ec);
            const fs::path rel = folder.empty() ? fs::path() : in.lexically_relative(folder);
            if (!rel.empty() && *rel.begin() != ".." && rel != ".")
                outputFailed(out_dir, "holds " + input + ", which it reads, and is replaced when it is written: "
                                      "give the output a folder of its own");
        }
    }
}

namespace {

// One map's images (file_pixels.h), written in parallel: name_<tag><k>.<ext> for k < count; their manifest
// entries in order.
nlohmann::json writeMapFiles(const fs::path& tmp, const std::string& map, const std::string& tag, int count, int W,
                             int H, int level, const std::function<detail::FilePixels(int)>& pixels) {
    std::vector<nlohmann::json> list(static_cast<size_t>(count));
    tbb::parallel_for(0, count, [&](int k) {
        const detail::FilePixels px = pixels(k);
        const bool exr = px.type == OIIO::TypeDesc::HALF || px.type == OIIO::TypeDesc::FLOAT;
        const std::string name = map + "_" + tag + std::to_string(k) + (exr ? ".exr" : ".png");
        writeImage((tmp / name).string(), W, H, px, level);
        nlohmann::json layers = nlohmann::json::array();
        for (int l : px.layers) layers.push_back(l < 0 ? nlohmann::json(nullptr) : nlohmann::json(l));
        list[size_t(k)] = {{"file", name}, {"layers", layers}};
    });
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : list) files.push_back(f);
    return files;
}

// Whether every axis's boundaries have albedo alpha 1 (--textures bc stores such albedo as BC1, else BC3).
bool opaqueAlbedo(const BakeResult& r) {
    for (const AxisBake& ab : r.axes)
        if (!opaqueAlbedo(ab.frames)) return false;
    return true;
}

uint64_t axisTextureBytes(int width, int height, int layer_count, const BakeResult& r, const BakeSettings& s,
                          bool opaque_albedo) {
    const uint64_t texels = uint64_t(width) * uint64_t(height), layers = uint64_t(layer_count);
    const uint64_t depth_channel = s.depth_format == DepthFormat::U8 ? 1 : s.depth_format == DepthFormat::F32 ? 4 : 2;
    uint64_t texture = texels * (layers + 3) / 4 * 4 * depth_channel;
    if (blockMaps(s.textures)) {  // the block maps: their blocks, level 0
        if (r.has_normals) texture += layers * blockBytes(width, height, normalBlockFormat(s.textures));
        if (r.has_albedo) texture += layers * blockBytes(width, height, albedoBlockFormat(s.textures, opaque_albedo));
        return texture;
    }
    if (r.has_normals) texture += texels * layers * (s.normal_format == NormalFormat::Oct16 ? 4 : 3);
    if (r.has_albedo) texture += texels * layers * 4;
    return texture;
}

// One axis's images (file names tagged with the axis after the primary's: depth_x_0.png); returns its
// `depth`, `normal` and `albedo` file lists.
nlohmann::json writeAxisFiles(const fs::path& tmp, const std::vector<LayerStack>& frames, const AtlasLayout& layout,
                              const BakeResult& r, const BakeSettings& s, const std::string& tag,
                              std::vector<LayerStack>& decoded, bool opaque_albedo) {
    LayerStack tiled;
    if (frames.size() > 1) tiled = tileFrames(frames, layout);
    const LayerStack& st = frames.size() > 1 ? tiled : frames.front();
    decoded.push_back(decodedLayers(st, s.depth_format, s.normal_format));
    // Every image is encoded in parallel (PNG compression is most of a write's time).
    nlohmann::json depth, normal, albedo;
    const int level = std::clamp(s.png_compression, 0, 9);
    const int W = st.width, H = st.height, L = st.layers;
    const bool bc = blockMaps(s.textures);
    // --textures bc and astc: one KTX2 array per map (block_compression.h), Zstandard-supercompressed like the shader
    // data; the stack's layers as a reader decodes them from the blocks.
    Ktx2Image normal_bc, albedo_bc;
    auto writeBlocks = [&](const std::string& map, const Ktx2Image& img) {
        const std::string name = map + "_" + tag + "layers.ktx2";
        writeKtx2((tmp / name).string(), img);
        nlohmann::json layers = nlohmann::json::array();
        for (int l = 0; l < L; ++l) layers.push_back(l);
        return nlohmann::json::array({{{"file", name}, {"layers", layers}, {"format", vkFormatName(img.vk_format)}}});
    };
    // Depth: four layers per RGBA image, PNG (u8, u16) or OpenEXR (f16, f32); normals: two layers per
    // image (oct16) or one (xyz8); albedo: one layer per RGBA image.
    tbb::parallel_invoke(
        [&] {
            depth = writeMapFiles(tmp, "depth", tag, detail::depthFileCount(L), W, H, level,
                                  [&](int k) { return detail::depthFilePixels(st, k, s.depth_format); });
        },
        [&] {
            if (r.has_normals && bc) {
                normal_bc = normalBlocks(st, s.textures);
                normal = writeBlocks("normal", normal_bc);
            } else if (r.has_normals) {
                normal = writeMapFiles(tmp, "normal", tag, detail::normalFileCount(L, s.normal_format), W, H, level,
                                       [&](int k) { return detail::normalFilePixels(st, k, s.normal_format); });
            }
        },
        [&] {
            if (r.has_albedo && bc) {
                albedo_bc = albedoBlocks(st, opaque_albedo, s.textures);
                albedo = writeBlocks("albedo", albedo_bc);
            } else if (r.has_albedo) {
                albedo = writeMapFiles(tmp, "albedo", tag, L, W, H, level,
                                       [&](int k) { return detail::albedoFilePixels(st, k); });
            }
        });
    if (!normal_bc.levels.empty()) decodeNormalBlocks(normal_bc, decoded.back(), "normal");
    if (!albedo_bc.levels.empty()) decodeAlbedoBlocks(albedo_bc, decoded.back(), "albedo");
    nlohmann::json files;
    files["depth"] = depth;
    if (r.has_normals) files["normal"] = normal;
    if (r.has_albedo) files["albedo"] = albedo;
    // What this axis costs: its maps uncompressed as stored (what a GPU holds; block maps as their blocks,
    // level 0) and its files on disk.
    const uint64_t texture = axisTextureBytes(st.width, st.height, st.layers, r, s, opaque_albedo);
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

// `decoded`: every axis's layers as a reader of the files will decode them.
nlohmann::json writeAtlasFiles(const fs::path& tmp, const BakeResult& r, const BakeSettings& s,
                               const SourceInfo& src, std::vector<LayerStack>& decoded) {
    // Frames tiled into one atlas (a static bake is one tile without a gutter), the same layout per axis.
    const int frame_count = int(r.frameCount());
    const AtlasLayout layout = layoutFrames(frame_count, r.stack().resolution, frame_count > 1 ? s.gutter : 0);
    // Every axis alike; the files after the primary's carry their axis in their names.
    const bool opaque = blockMaps(s.textures) && opaqueAlbedo(r);  // one albedo format for every axis
    nlohmann::json files = writeAxisFiles(tmp, r.primary().frames, layout, r, s, "", decoded, opaque);
    files["axes"] = nlohmann::json::array({files});
    for (size_t k = 1; k < r.axes.size(); ++k)
        files["axes"].push_back(
            writeAxisFiles(tmp, r.axes[k].frames, layout, r, s, std::string(axisName(int(r.axes[k].axis))) + "_",
                           decoded, opaque));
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
    const bool opaque = blockMaps(s.textures) && opaqueAlbedo(r);
    for (const AxisBake& ab : r.axes) bytes += axisTextureBytes(layout.width(), layout.height(), ab.stack().layers, r, s, opaque);
    return bytes;
}

nlohmann::json writeAtlas(const std::string& out_dir, const BakeResult& r, const BakeSettings& s,
                          const SourceInfo& src) {
    checkOutputDir(out_dir);
    nlohmann::json manifest;
    writeFolderAtomically(out_dir, [&](const fs::path& tmp) {
        std::vector<LayerStack> decoded;
        writeAtlasFiles(tmp, r, s, src, decoded);
        // What was written is read back by the reader every tool uses before it is renamed into place: a bake
        // never leaves an atlas `info` rejects (a time range of inf,inf once wrote null frame times, exit 0).
        // Last, from the layers as a renderer decodes them, the shader's derived textures.
        try {
            manifest = addShaderData(tmp.string(), std::move(decoded));
            readShaderData(readAtlas(tmp.string()));
        } catch (const Error& e) {
            throw Error(ErrorCode::Internal, out_dir,
                        std::string("the atlas written does not read back (nothing was kept): ") + e.what());
        }
    });
    return manifest;
}

}  // namespace libbake
