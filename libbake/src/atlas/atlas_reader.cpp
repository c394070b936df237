// Reading an atlas's images back: the inverse of atlas_writer.cpp, used by the preview, the verifier and
// tests. Every image's header is checked against the manifest before any pixel buffer is allocated.
#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <mutex>

#include "libbake/atlas.h"
#include "libbake/block_compression.h"
#include "libbake/ktx2.h"
#include "libbake/layer_filters.h"
#include "libbake/error.h"
#include "libbake/input_file.h"
#include "libbake/system.h"
#include "atlas/file_pixels.h"
#include "system/library_chatter.h"

namespace libbake {

namespace {

namespace fs = std::filesystem;

// An opened image whose size and channels match what the manifest says.
std::unique_ptr<OIIO::ImageInput> openChecked(const std::string& path, int w, int h,
                                              const std::vector<std::string>& names, OIIO::TypeDesc type) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    std::string why;
    auto in = detail::withoutLibraryChatter([&] {
        auto opened = OIIO::ImageInput::open(path, &config);
        if (!opened) why = OIIO::geterror();
        return opened;
    });
    if (!in) throw Error(ErrorCode::BadAtlas, path, "cannot be read as an image: " + why);
    // Decoded on the calling thread, so that every error it meets is the one in.geterror() returns (errors
    // met on OpenImageIO's worker threads were printed to standard error when the reader was destroyed).
    in->threads(1);
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != w || spec.height != h)
        throw Error(ErrorCode::BadAtlas, path,
                    "is " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                        ", the manifest says " + std::to_string(w) + " x " + std::to_string(h));
    if (spec.nchannels < int(names.size()) || spec.nchannels > 4 || spec.depth != 1)
        throw Error(ErrorCode::BadAtlas, path,
                    "has " + std::to_string(spec.nchannels) + " channels; the manifest's encoding needs " +
                        std::to_string(names.size()));
    if (spec.format.basetype != type.basetype)
        throw Error(ErrorCode::BadAtlas, path,
                    std::string("stores ") + spec.format.c_str() + " values; the manifest's encoding is " +
                        type.c_str());
    for (const std::string& n : names)
        if (spec.channelindex(n) < 0) throw Error(ErrorCode::BadAtlas, path, "has no channel " + n);
    return in;
}

// The named channels of an opened image as floats in [0, 1] (or the stored floats), looked up by name:
// OpenEXR stores channels alphabetically, so "R" need not be channel 0. Into `out` (pixels x names, row by
// row), which the caller keeps from one image to the next: an atlas's images are all one size, so after the
// first nothing is allocated (a 16-frame 2048^2 atlas had spent most of its load zero-filling fresh buffers).
// Where the names are the image's first channels in order (PNG's RGB/RGBA), they are decoded straight into
// `out`; else through `scratch`, all channels, then picked.
void readChannels(OIIO::ImageInput& in, const std::string& path, const std::vector<std::string>& names,
                  std::vector<float>& out, std::vector<float>& scratch) {
    const OIIO::ImageSpec& spec = in.spec();
    const size_t pixels = size_t(spec.width) * size_t(spec.height);
    bool in_order = true;
    for (size_t c = 0; c < names.size(); ++c) in_order = in_order && spec.channelindex(names[c]) == int(c);
    std::vector<float>& target = in_order ? out : scratch;
    const int channels = in_order ? int(names.size()) : spec.nchannels;
    target.resize(pixels * size_t(channels));
    std::string why;
    const bool ok = detail::withoutLibraryChatter([&] {
        const bool read = in.read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, target.data());
        if (!read) {
            why = in.geterror();
            // Closed here, its errors retrieved: else OpenImageIO prints them when the reader is destroyed.
            in.close();
            in.geterror();
            OIIO::geterror();
        }
        return read;
    });
    if (!ok) throw Error(ErrorCode::BadAtlas, path, "cannot be decoded: " + why);
    if (in_order) return;
    out.resize(pixels * names.size());
    for (size_t c = 0; c < names.size(); ++c) {
        const size_t from = size_t(spec.channelindex(names[c]));
        for (size_t i = 0; i < pixels; ++i) out[i * names.size() + c] = scratch[i * size_t(spec.nchannels) + from];
    }
}

// One decode buffer per reader, reused from image to image (see readChannels).
struct DecodeBuffers {
    std::vector<float> px, scratch;
};

struct OpenFile {
    std::string path;
    const MapFile* map;
    std::unique_ptr<OIIO::ImageInput> in;
};

std::vector<OpenFile> openMap(const Atlas& a, const std::vector<MapFile>& files,
                              const std::vector<std::string>& names, OIIO::TypeDesc type) {
    std::vector<OpenFile> out;
    for (const MapFile& f : files) {
        const std::string path = (fs::path(a.dir) / f.file).string();
        // The input rules (input_file.h): a regular file inside the atlas folder; a layer image linked to
        // /etc/shadow or ../../.. is refused before anything opens it.
        InputRules rules;
        rules.what = "layer image";
        rules.inside = a.dir;
        rules.inside_name = "the atlas folder";
        rules.code = ErrorCode::BadAtlas;
        checkInputFile(path, rules);
        out.push_back({path, &f, openChecked(path, a.width, a.height, names, type)});
    }
    return out;
}

uint32_t packRgba8(const float* px) {
    return uint32_t(toUnorm8(px[0])) | uint32_t(toUnorm8(px[1])) << 8 | uint32_t(toUnorm8(px[2])) << 16 |
           uint32_t(toUnorm8(px[3])) << 24;
}

// One image's pixels (floats, as OpenImageIO decodes the file) into the stack's layers: the reader's and
// decodedLayers' one decode.
void decodeDepthPixels(const std::vector<float>& px, const std::vector<int>& layers, LayerStack& st,
                       const std::string& path) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    for (size_t c = 0; c < layers.size(); ++c) {
        const int l = layers[c];
        if (l < 0) continue;
        for (size_t i = 0; i < plane; ++i) {
            const float d = px[i * 4 + c];
            if (!(d >= 0.0f && d <= 1.0f))
                throw Error(ErrorCode::BadAtlas, path, "holds a depth outside [0, 1] (or not a number)");
            st.depth[size_t(l) * plane + i] = d;
        }
    }
}

void decodeNormalPixels(const std::vector<float>& px, const std::vector<int>& layers, bool oct, LayerStack& st) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    for (size_t j = 0; j < layers.size(); ++j) {
        const int l = layers[j];
        if (l < 0) continue;
        for (size_t i = 0; i < plane; ++i) {
            glm::vec3 n;
            if (oct) {
                const glm::vec2 e(px[i * 4 + 2 * j], px[i * 4 + 2 * j + 1]);
                if (e == glm::vec2(0.0f)) continue;  // no surface
                n = octDecode(e * 2.0f - 1.0f);
            } else {
                n = glm::vec3(px[i * 3], px[i * 3 + 1], px[i * 3 + 2]);
                if (n == glm::vec3(0.0f)) continue;
                n = n * 2.0f - 1.0f;
                if (glm::dot(n, n) < 1e-8f) continue;
                n = glm::normalize(n);
            }
            st.normal[size_t(l) * plane + i] = packNormalOct16(n);
        }
    }
}

void decodeAlbedoPixels(const std::vector<float>& px, int l, LayerStack& st) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    if (l < 0) return;
    for (size_t i = 0; i < plane; ++i) st.albedo[size_t(l) * plane + i] = packRgba8(&px[i * 4]);
}

const std::vector<std::string> kRGBA = {"R", "G", "B", "A"}, kRGB = {"R", "G", "B"};

void decodeDepth(std::vector<OpenFile>& files, LayerStack& st, DecodeBuffers& b) {
    st.depth.assign(size_t(st.width) * size_t(st.height) * size_t(st.layers), 1.0f);
    for (OpenFile& f : files) {
        readChannels(*f.in, f.path, kRGBA, b.px, b.scratch);
        decodeDepthPixels(b.px, f.map->layers, st, f.path);
    }
}

void decodeNormals(std::vector<OpenFile>& files, bool oct, LayerStack& st, DecodeBuffers& b) {
    st.normal.assign(size_t(st.width) * size_t(st.height) * size_t(st.layers), 0u);
    for (OpenFile& f : files) {
        readChannels(*f.in, f.path, oct ? kRGBA : kRGB, b.px, b.scratch);
        decodeNormalPixels(b.px, f.map->layers, oct, st);
    }
}

void decodeAlbedo(std::vector<OpenFile>& files, LayerStack& st, DecodeBuffers& b) {
    st.albedo.assign(size_t(st.width) * size_t(st.height) * size_t(st.layers), 0u);
    for (OpenFile& f : files) {
        if (f.map->layers.front() < 0) continue;
        readChannels(*f.in, f.path, kRGBA, b.px, b.scratch);
        decodeAlbedoPixels(b.px, f.map->layers.front(), st);
    }
}

LayerStack readLayers(const Atlas& a, size_t k) {
    if (k >= a.bakes.size())
        throw Error(ErrorCode::Usage, a.dir, "has " + std::to_string(a.bakes.size()) + " bake axes, not " + std::to_string(k + 1));
    const AtlasAxis& ax = a.bakes[k];
    // Every header first: a manifest that claims more than its images hold allocates nothing.
    const OIIO::TypeDesc depth_type = a.depth_format == DepthFormat::U8    ? OIIO::TypeDesc::UINT8
                                      : a.depth_format == DepthFormat::U16 ? OIIO::TypeDesc::UINT16
                                      : a.depth_format == DepthFormat::F16 ? OIIO::TypeDesc::HALF
                                                                           : OIIO::TypeDesc::FLOAT;
    std::vector<OpenFile> depth = openMap(a, ax.depth_files, {"R", "G", "B", "A"}, depth_type);
    const bool oct = a.normal_format == NormalFormat::Oct16;
    std::vector<OpenFile> normal =
        a.has_normal && !a.normal_blocks ? openMap(a, ax.normal_files,
                               oct ? std::vector<std::string>{"R", "G", "B", "A"}
                                   : std::vector<std::string>{"R", "G", "B"},
                               oct ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8)
                     : std::vector<OpenFile>{};
    std::vector<OpenFile> albedo = a.has_albedo && !a.albedo_blocks ? openMap(a, ax.albedo_files, {"R", "G", "B", "A"},
                                                          OIIO::TypeDesc::UINT8)
                                                : std::vector<OpenFile>{};
    // What the decoded stack takes (a float depth, a packed normal and albedo per layer and texel) and the
    // largest image's decode buffer (4 floats per texel), before any of it is allocated: a manifest that
    // declares 16384^2 beside one small PNG of zeros is refused naming the atlas, not "out of memory".
    const uint64_t plane = uint64_t(a.width) * uint64_t(a.height);
    checkMemory(plane * uint64_t(ax.layers) * 12 + plane * 16, a.dir,
                "decoding " + std::to_string(a.width) + " x " + std::to_string(a.height) + " x " +
                    std::to_string(ax.layers) + " layers");
    LayerStack st;
    st.resolution = a.resolution;
    st.layers = ax.layers;
    st.width = a.width;
    st.height = a.height;
    DecodeBuffers buffers;
    decodeDepth(depth, st, buffers);
    if (a.has_normal && a.normal_blocks)
        decodeNormalBlocks(readBlockMap(a, k, "normal"), st, (fs::path(a.dir) / ax.normal_files[0].file).string());
    else if (a.has_normal)
        decodeNormals(normal, oct, st, buffers);
    if (a.has_albedo && a.albedo_blocks)
        decodeAlbedoBlocks(readBlockMap(a, k, "albedo"), st, (fs::path(a.dir) / ax.albedo_files[0].file).string());
    else if (a.has_albedo)
        decodeAlbedo(albedo, st, buffers);
    return st;
}


}  // namespace

LayerStack readAtlasLayers(const Atlas& a) { return readAtlasLayers(a, 0); }

std::vector<Ktx2Image> readBlockMaps(const Atlas& a, const std::string& map) {
    std::vector<Ktx2Image> axes;
    for (size_t k = 0; k < std::max<size_t>(1, a.bakes.size()); ++k) axes.push_back(readBlockMap(a, k, map));
    return axes;
}

Ktx2Image readBlockMap(const Atlas& a, size_t k, const std::string& map) {
    if (k >= a.bakes.size()) throw Error(ErrorCode::Usage, a.dir, "has no bake axis " + std::to_string(k));
    const bool normal = map == "normal";
    const uint32_t format = normal ? a.normal_blocks : a.albedo_blocks;
    const std::vector<MapFile>& files = normal ? a.bakes[k].normal_files : a.bakes[k].albedo_files;
    if (!format || files.size() != 1) throw Error(ErrorCode::Usage, a.dir, "has no block-compressed " + map + " map");
    const std::string path = (fs::path(a.dir) / files[0].file).string();
    // What the manifest's size and layers allow: level 0 and, for normals, its mips, each in whole blocks.
    const int levels = normal ? 1 + normalMipCount(a.width, a.height) : 1;
    uint64_t expected = 0;
    for (int l = 0; l < levels; ++l)
        expected += blockBytes(std::max(1, a.width >> l), std::max(1, a.height >> l), format) * uint64_t(a.bakes[k].layers);
    Ktx2Image img = readKtx2(path, 16384, a.dir, expected);
    if (img.vk_format != format)
        throw Error(ErrorCode::BadAtlas, path, std::string("is ") + (vkFormatName(img.vk_format) ? vkFormatName(img.vk_format) : "?") +
                                               ", the manifest says " + vkFormatName(format));
    if (int(img.levels.size()) != levels)
        throw Error(ErrorCode::BadAtlas, path, "holds " + std::to_string(img.levels.size()) + " levels, not " + std::to_string(levels));
    return img;
}

LayerStack decodedLayers(const LayerStack& baked, DepthFormat depth_format, NormalFormat normal_format) {
    LayerStack st;
    st.resolution = baked.resolution;
    st.layers = baked.layers;
    st.width = baked.width;
    st.height = baked.height;
    // The floats OpenImageIO's read would give for the stored values (the conversion it decodes through).
    auto floats = [](const detail::FilePixels& fp) {
        std::vector<float> px(fp.data.size() / fp.type.size());
        if (!OIIO::convert_pixel_values(fp.type, fp.data.data(), OIIO::TypeDesc::FLOAT, px.data(), int(px.size())))
            throw Error(ErrorCode::Internal, "", "OpenImageIO cannot convert " + std::string(fp.type.c_str()) + " to floats");
        return px;
    };
    const size_t count = size_t(st.width) * size_t(st.height) * size_t(st.layers);
    st.depth.assign(count, 1.0f);
    if (!baked.normal.empty()) st.normal.assign(count, 0u);
    if (!baked.albedo.empty()) st.albedo.assign(count, 0u);
    // Image by image in parallel, as they are written; each fills its own layers.
    const int depths = detail::depthFileCount(st.layers);
    const int normals = baked.normal.empty() ? 0 : detail::normalFileCount(st.layers, normal_format);
    const int albedos = baked.albedo.empty() ? 0 : st.layers;
    tbb::parallel_for(0, depths + normals + albedos, [&](int job) {
        if (job < depths) {
            const detail::FilePixels fp = detail::depthFilePixels(baked, job, depth_format);
            decodeDepthPixels(floats(fp), fp.layers, st, "");
        } else if (job < depths + normals) {
            const detail::FilePixels fp = detail::normalFilePixels(baked, job - depths, normal_format);
            decodeNormalPixels(floats(fp), fp.layers, normal_format == NormalFormat::Oct16, st);
        } else {
            decodeAlbedoPixels(floats(detail::albedoFilePixels(baked, job - depths - normals)), job - depths - normals, st);
        }
    });
    return st;
}

LayerStack readAtlasLayers(const Atlas& a, size_t k) {
    try {
        return readLayers(a, k);
    } catch (const std::bad_alloc&) {
        throw Error(ErrorCode::TooLarge, a.dir, "ran out of memory decoding its images");
    }
}

}  // namespace libbake
