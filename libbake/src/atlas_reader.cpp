// Reading an atlas back: the inverse of atlas_writer.cpp, used by the preview, the verifier and tests.
#include <OpenImageIO/imageio.h>

#include <filesystem>

#include "libbake/atlas.h"
#include "libbake/error.h"

namespace libbake {

namespace {

// All channels of an image as floats in [0, 1] (or the stored floats), looked up by name: OpenEXR stores
// channels alphabetically, so "R" need not be channel 0.
std::vector<float> readChannels(const std::string& path, int w, int h,
                                const std::vector<std::string>& names) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error(ErrorCode::BadAtlas, path, "missing or unreadable: " + OIIO::geterror());
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    in->close();
    in = OIIO::ImageInput::open(path, &config);
    if (!in) throw Error(ErrorCode::BadAtlas, path, "missing or unreadable: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != w || spec.height != h)
        throw Error(ErrorCode::BadAtlas, path,
                    "is " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                        ", the manifest says " + std::to_string(w) + " x " + std::to_string(h));
    std::vector<int> index;
    for (const std::string& n : names) {
        int c = spec.channelindex(n);
        if (c < 0) throw Error(ErrorCode::BadAtlas, path, "has no channel " + n);
        index.push_back(c);
    }
    std::vector<float> all(size_t(w) * size_t(h) * size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
        throw Error(ErrorCode::BadAtlas, path, "cannot be decoded: " + in->geterror());
    std::vector<float> out(size_t(w) * size_t(h) * names.size());
    for (size_t i = 0; i < size_t(w) * size_t(h); ++i)
        for (size_t c = 0; c < names.size(); ++c)
            out[i * names.size() + c] = all[i * size_t(spec.nchannels) + size_t(index[c])];
    return out;
}

}  // namespace

LayerStack readAtlasLayers(const std::string& dir, const nlohmann::json& m) {
    namespace fs = std::filesystem;
    LayerStack st;
    try {
        st.resolution = m.at("resolution").get<int>();
        st.layers = m.at("layers").at("count").get<int>();
        if (st.resolution < 1 || st.resolution > 16384 || st.layers < 1 || st.layers > 64)
            throw Error(ErrorCode::BadAtlas, dir, "manifest has an impossible resolution or layer count");
        st.width = st.resolution;
        st.height = st.resolution;
        if (m.contains("atlas")) {
            st.width = m["atlas"].at("width").get<int>();
            st.height = m["atlas"].at("height").get<int>();
        }
        if (st.width < st.resolution || st.height < st.resolution || st.width > 16384 || st.height > 16384)
            throw Error(ErrorCode::BadAtlas, dir, "manifest has an impossible atlas size");
        const size_t plane = size_t(st.width) * size_t(st.height);
        st.depth.assign(plane * size_t(st.layers), 1.0f);
        std::vector<bool> seen(size_t(st.layers), false);
        for (const auto& f : m.at("depth").at("files")) {
            std::vector<float> px = readChannels((fs::path(dir) / f.at("file").get<std::string>()).string(),
                                                 st.width, st.height, {"R", "G", "B", "A"});
            const auto& layers = f.at("layers");
            for (size_t c = 0; c < layers.size() && c < 4; ++c) {
                if (layers[c].is_null()) continue;
                int l = layers[c].get<int>();
                if (l < 0 || l >= st.layers)
                    throw Error(ErrorCode::BadAtlas, dir, "depth file names layer " + std::to_string(l));
                seen[size_t(l)] = true;
                for (size_t i = 0; i < plane; ++i) st.depth[size_t(l) * plane + i] = px[i * 4 + c];
            }
        }
        for (int l = 0; l < st.layers; ++l)
            if (!seen[size_t(l)])
                throw Error(ErrorCode::BadAtlas, dir, "no depth file holds layer " + std::to_string(l));
        if (m.contains("normal")) {
            const bool oct = m["normal"].at("format").get<std::string>() == "oct16";
            st.normal.assign(plane * size_t(st.layers), 0u);
            for (const auto& f : m["normal"].at("files")) {
                const std::string path = (fs::path(dir) / f.at("file").get<std::string>()).string();
                const auto& layers = f.at("layers");
                std::vector<float> px = readChannels(path, st.width, st.height,
                                                     oct ? std::vector<std::string>{"R", "G", "B", "A"}
                                                         : std::vector<std::string>{"R", "G", "B"});
                for (size_t j = 0; j < layers.size(); ++j) {
                    if (layers[j].is_null()) continue;
                    int l = layers[j].get<int>();
                    if (l < 0 || l >= st.layers)
                        throw Error(ErrorCode::BadAtlas, path, "names layer " + std::to_string(l));
                    for (size_t i = 0; i < plane; ++i) {
                        glm::vec3 n;
                        if (oct) {
                            glm::vec2 e(px[i * 4 + 2 * j], px[i * 4 + 2 * j + 1]);
                            if (e == glm::vec2(0.0f)) continue;  // no surface
                            n = octDecode(e * 2.0f - 1.0f);
                        } else {
                            n = glm::vec3(px[i * 3], px[i * 3 + 1], px[i * 3 + 2]);
                            if (n == glm::vec3(0.0f)) continue;
                            n = glm::normalize(n * 2.0f - 1.0f);
                        }
                        st.normal[size_t(l) * plane + i] = packNormalOct16(n);
                    }
                }
            }
        }
        if (m.contains("albedo")) {
            st.albedo.assign(plane * size_t(st.layers), 0u);
            for (const auto& f : m["albedo"].at("files")) {
                const std::string path = (fs::path(dir) / f.at("file").get<std::string>()).string();
                int l = f.at("layers").at(0).get<int>();
                if (l < 0 || l >= st.layers)
                    throw Error(ErrorCode::BadAtlas, path, "names layer " + std::to_string(l));
                std::vector<float> px = readChannels(path, st.width, st.height, {"R", "G", "B", "A"});
                for (size_t i = 0; i < plane; ++i)
                    st.albedo[size_t(l) * plane + i] =
                        uint32_t(toUnorm8(px[i * 4])) | uint32_t(toUnorm8(px[i * 4 + 1])) << 8 |
                        uint32_t(toUnorm8(px[i * 4 + 2])) << 16 | uint32_t(toUnorm8(px[i * 4 + 3])) << 24;
            }
        }
    } catch (const nlohmann::json::exception& e) {
        throw Error(ErrorCode::BadAtlas, dir, std::string("manifest is missing a field: ") + e.what());
    }
    return st;
}

}  // namespace libbake
