// What an atlas takes in GPU memory as the reference preview uploads it at load (the manifest's bytes.gpu):
// every texture the shaders read, the default filter's occupancy pyramid and union grid included.
#pragma once

#include <cstdint>
#include <vector>

#include "libbake/bake.h"
#include "libbake/layer_filters.h"

namespace libbake {

struct GpuBytes {
    uint64_t depth = 0;        // RGBA slices: 8 B a texel (u8/u16 as RGBA16), 16 B (f16/f32 as RGBA32F); each axis's
                               // first whole, the others as pages and their table (libbake/sparse_depth.h)
    uint64_t normal = 0;       // J slices of RGB10_A2 (n / 2 + 1 / 2) with 6 mip levels (--normal-lod); BC5 with them;
                               // paged (sparse maps): the map pool's pages only
    uint64_t albedo = 0;       // J slices of SRGB8_ALPHA8; BC1 or BC3 (--textures bc); paged: the map pool's
    uint64_t smooth_mask = 0;  // R16UI, one texel per atlas texel; several axes only (their default filter is smooth)
    uint64_t pyramid = 0;      // RGBA16, per frame and axis: libbake::pyramidShape's level 0 and its mips
    uint64_t union_grid = 0;   // multi-axis: R8, up to 128^3 per frame, and its mips
    uint64_t bounds = 0;       // per frame: its box and occluder ball, 3 RGBA32F texels
    uint64_t total() const { return depth + normal + albedo + smooth_mask + pyramid + union_grid + bounds; }
};

// J: every axis's layers in one stack, each axis from a multiple of 4 (the preview's texture arrays). The
// union grid as a GL with 3D textures of 2048 a side sizes it (GL 4.5's least; the preview halves it
// further where its GL allows less).
// normal_blocks, albedo_blocks: the block maps' vkFormats (--textures bc), 0 for PNG maps.
// depth_pages: the sparse depth's pages (libbake::sparseDepth(...).pages, the manifest's
// bytes.gpu_maps.depth_pages); -1: every slice whole (the preview's --layer-storage dense). sparse_maps: the
// normals and albedo paged, every slice's (libbake::sparseMaps, or blockMapPools for block maps;
// bytes.gpu_maps.sparse_maps), in map_pages pages (sparseDepth(...).map_pages, with map_page kBlockPage for
// block maps; bytes.gpu_maps.map_pages); -1: counted whole. whole_layers: with sparse depth (depth_pages >= 0),
// the layers each axis's first slice keeps whole (bytes.gpu_maps.whole_depth_layers): 4; 2, its pair, two
// channels (sparseDepth(...).pairs); 0, none: read from the occupancy pyramid (firstSliceInPyramid). pyramid:
// the occupancy pyramid's shape, pyramidShape(resolution) where left empty (an atlas written before may store
// another: storedPyramidShape).
GpuBytes gpuBytes(int width, int height, int resolution, int frames, const std::vector<int>& axis_layers,
                  DepthFormat depth_format, bool normals, bool albedo, uint32_t normal_blocks = 0,
                  uint32_t albedo_blocks = 0, int64_t depth_pages = -1, bool sparse_maps = false,
                  int64_t map_pages = -1, PyramidShape pyramid = {}, int whole_layers = 4);

// Whether the preview keeps no texture of the first depth slice and reads it from the occupancy pyramid's
// level 0 instead (bytes.gpu_maps.whole_depth_layers 0): one bake axis, whose default draw reads nearest texels
// through the pyramid of the columns' own ranges (PyramidReach::Own: level 0 holds a column's layers 0 and 1,
// its layer 2 and its last, or 1 after an odd count), unorm depth (u8, u16: 16 bits hold it exactly), and
// either at most four layers (the slice is those ranges) or the slice kept as its pair (`pairs`,
// SparseDepth::pairs: layers 0-1, and the texel has more where the second range is not empty). Other filters
// upload the slice on first use.
bool firstSliceInPyramid(int axes, int layers, DepthFormat depth_format, bool pairs);
// The layers each axis's first slice keeps whole in a texture (bytes.gpu_maps.whole_depth_layers): 0 where
// firstSliceInPyramid, 2 with pairs, else 4.
int wholeDepthLayers(int axes, int layers, DepthFormat depth_format, bool pairs);
// Whether a manifest's whole_depth_layers is one wholeDepthLayers gives (else its depth is counted whole).
constexpr bool knownWholeDepthLayers(int64_t n) { return n == 0 || n == 2 || n == 4; }

// What an atlas takes on the GPU as the preview uploads it at load, from its manifest (impostor info's figure,
// for atlases written before bytes.gpu too): gpuBytes with the page counts the bake recorded
// (bytes.gpu_maps; -1 where the atlas predates them or records a count it cannot have, then counted whole)
// and the occupancy pyramid's stored shape (storedPyramidShape).
struct AtlasGpuBytes {
    GpuBytes bytes;
    int64_t depth_pages = -1, map_pages = -1;
    bool sparse_maps = false;
};
struct Atlas;
AtlasGpuBytes atlasGpuBytes(const Atlas& atlas);

// Whether paging the normals and albedo (map_pages pages) takes less GPU memory than keeping them whole, as
// gpuBytes counts both (the arguments are its). A page holds more texels than its 8 x 8 tile (9 x 9; 12 x 12
// of block maps) and the pool rounds up to a power-of-two side, so the maps of an atlas whose layers cover
// most tiles are kept whole (tests/gl's stacked discs at 64^2 with bc along y: 233 856 bytes paged against 197 088).
bool pagedMapsSave(int width, int height, int resolution, int frames, const std::vector<int>& axis_layers,
                   DepthFormat depth_format, bool normals, bool albedo, uint32_t normal_blocks, uint32_t albedo_blocks,
                   int64_t depth_pages, int64_t map_pages);

}  // namespace libbake
