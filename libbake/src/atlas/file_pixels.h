// Internal: the pixels of each layer image exactly as the atlas files store them, in one place for the
// writer (which hands them to OpenImageIO unconverted) and for decodedLayers (which decodes them as the
// reader decodes the files, without writing or reading a file).
#pragma once

#include <OpenImageIO/typedesc.h>

#include <cstdint>
#include <string>
#include <vector>

#include "libbake/bake.h"
#include "libbake/encoding.h"

namespace libbake::detail {

struct FilePixels {
    OIIO::TypeDesc type;        // what the file stores per channel
    int channels = 4;
    std::vector<uint8_t> data;  // width x height x channels values of `type`, rows from the top
    std::vector<int> layers;    // the layer each channel (depth), channel pair (oct16) or image holds; -1: none
};

OIIO::TypeDesc depthFileType(DepthFormat format);

// Depth image k: layers 4k..4k+3 in R, G, B, A (1.0 past the last), quantised to the format by OpenImageIO's
// own conversion (what writing floats into such a file does).
FilePixels depthFilePixels(const LayerStack& st, int k, DepthFormat format);
// Normal image k: oct16, layers 2k and 2k+1 as (R, G) and (B, A), 16 bits each; xyz8, layer k as RGB.
FilePixels normalFilePixels(const LayerStack& st, int k, NormalFormat format);
// Albedo image k: layer k as 8-bit sRGB RGB and linear A.
FilePixels albedoFilePixels(const LayerStack& st, int k);

inline int depthFileCount(int layers) { return (layers + 3) / 4; }
inline int normalFileCount(int layers, NormalFormat f) { return f == NormalFormat::Oct16 ? (layers + 1) / 2 : layers; }

}  // namespace libbake::detail
