// The layer images' pixels as stored (atlas/file_pixels.h).
#include "atlas/file_pixels.h"

#include <OpenImageIO/imageio.h>

#include "libbake/error.h"

namespace libbake::detail {

OIIO::TypeDesc depthFileType(DepthFormat format) {
    return format == DepthFormat::U8    ? OIIO::TypeDesc::UINT8
           : format == DepthFormat::U16 ? OIIO::TypeDesc::UINT16
           : format == DepthFormat::F16 ? OIIO::TypeDesc::HALF
                                        : OIIO::TypeDesc::FLOAT;
}

FilePixels depthFilePixels(const LayerStack& st, int k, DepthFormat format) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    FilePixels out;
    out.type = depthFileType(format);
    std::vector<float> px(plane * 4, 1.0f);
    for (int c = 0; c < 4; ++c) {
        const int layer = 4 * k + c;
        out.layers.push_back(layer < st.layers ? layer : -1);
        if (layer < st.layers)
            for (size_t i = 0; i < plane; ++i) px[i * 4 + size_t(c)] = st.depth[size_t(layer) * plane + i];
    }
    out.data.resize(px.size() * out.type.size());
    if (!OIIO::convert_pixel_values(OIIO::TypeDesc::FLOAT, px.data(), out.type, out.data.data(), int(px.size())))
        throw Error(ErrorCode::Internal, "", "OpenImageIO cannot convert depths to " + std::string(out.type.c_str()));
    return out;
}

FilePixels normalFilePixels(const LayerStack& st, int k, NormalFormat format) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    FilePixels out;
    if (format == NormalFormat::Oct16) {
        out.type = OIIO::TypeDesc::UINT16;
        std::vector<uint16_t> px(plane * 4, 0);
        for (int j = 0; j < 2; ++j) {
            const int layer = 2 * k + j;
            out.layers.push_back(layer < st.layers ? layer : -1);
            if (layer >= st.layers) continue;
            for (size_t i = 0; i < plane; ++i) {
                const uint32_t n = st.normal[size_t(layer) * plane + i];
                px[i * 4 + size_t(2 * j)] = uint16_t(n & 0xFFFFu);
                px[i * 4 + size_t(2 * j + 1)] = uint16_t(n >> 16);
            }
        }
        out.data.assign(reinterpret_cast<const uint8_t*>(px.data()), reinterpret_cast<const uint8_t*>(px.data() + px.size()));
        return out;
    }
    out.type = OIIO::TypeDesc::UINT8;
    out.channels = 3;
    out.layers = {k};
    out.data.assign(plane * 3, 0);
    for (size_t i = 0; i < plane; ++i) {
        if (st.normal[size_t(k) * plane + i] == 0) continue;
        const glm::vec3 n = st.normalAt(size_t(k) * plane + i);
        for (int c = 0; c < 3; ++c) out.data[i * 3 + size_t(c)] = toUnorm8(n[c] * 0.5f + 0.5f);
    }
    return out;
}

FilePixels albedoFilePixels(const LayerStack& st, int k) {
    const size_t plane = size_t(st.width) * size_t(st.height);
    FilePixels out;
    out.type = OIIO::TypeDesc::UINT8;
    out.layers = {k};
    out.data.resize(plane * 4);
    for (size_t i = 0; i < plane; ++i) {
        const uint32_t a = st.albedo[size_t(k) * plane + i];
        for (int c = 0; c < 4; ++c) out.data[i * 4 + size_t(c)] = uint8_t(a >> (8 * c));
    }
    return out;
}

}  // namespace libbake::detail
