// Internal: an atlas's layers as the textures the impostor shader reads, in the formats the files store
// (u8/u16 depth as RGBA16 unorm, f16/f32 as RGBA32F; normals RGB10_A2 (n / 2 + 1 / 2) with their mip levels; albedo sRGB8).
#pragma once

#include <functional>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gl/gl_program.h"
#include "libbake/atlas.h"
#include "libbake/shader_data.h"
#include "libbake/sparse_depth.h"

namespace libpreview {

// An RGBA (or sRGB) 2D array texture of `count` slices, clamped at the edges.
void makeArray(GLuint& tex, GLenum internal, int w, int h, int count, GLenum format, GLenum type, const void* data);
// Depth: 4 layers per RGBA slice, sentinel 1.0 in unused channels.
void uploadDepth(GLuint& tex, const libbake::LayerStack& st, libbake::DepthFormat format);
// The stack's RGBA slices `slices` (in that order) as one array, as uploadDepth stores them.
void uploadDepthSlices(GLuint& tex, const libbake::LayerStack& st, libbake::DepthFormat format, const std::vector<int>& slices);
// The slices `whole` of the stack, each axis's first (in that order): their four layers (uploadDepthSlices),
// or with `pairs` their layers 0-1, two channels, (1, 0) where the texel has more (libbake::wholePairs: RG16,
// or RG32F for f16 and f32 depth).
void uploadWholeSlices(GLuint& tex, const libbake::LayerStack& st, libbake::DepthFormat format,
                       const std::vector<int>& whole, bool pairs);
// Sparse depth (libbake::sparseDepth): `tex` (none where null: libbake::firstSliceInPyramid) holds the pairs of the slices stored whole (axis k's first at k;
// libbake::wholePairs: RG16, or RG32F for f16 and f32 depth), `pages` the pool of pages (RGBA16 or RGBA32F;
// page 0 the empty one), `table` the tiles' pages (SparseDepth::tileTexels, RG32UI with the map pages where
// `maps`, else R32UI).
void uploadSparseDepth(GLuint* tex, GLuint& pages, GLuint& table, const libbake::LayerStack& st,
                       const libbake::SparseDepth& sparse, libbake::DepthFormat format, bool maps);
// The stack's slices kept whole, in the order the textures hold them.
std::vector<int> denseSlices(const libbake::SparseDepth& sparse);
// A per-layer map (normals RGB10_A2, albedo SRGB8_ALPHA8) paged, every slice's: `pages` the map pool (slice
// 4 L + c: layer c of the map pages in map pool slice L; page 0 `empty`, what the map holds at absent layers).
void uploadSparseLayers(GLuint& pages, GLenum internal, GLenum type, const libbake::LayerStack& st,
                        const libbake::SparseDepth& sparse, const std::function<uint32_t(size_t)>& value, uint32_t empty);
// A block map's pool (libbake::blockMapPools: `blocks` as a compressed 2D array holds them) as a compressed 2D
// array of `count` slices, w x h texels each, in `internal`, clamped at the edges.
void makeCompressedArray(GLuint& tex, GLenum internal, int w, int h, int count, const std::vector<uint8_t>& blocks);
// What a shader variant defines for it: IMPOSTOR_SPARSE 1, IMPOSTOR_WHOLE1 and IMPOSTOR_WHOLE2 (axes 1 and
// 2's first slices), the pool's side IMPOSTOR_POOL_SIDE (impostor_sampling.glsl's sparseSlice),
// and with `maps` IMPOSTOR_SPARSE_MAPS, the map pool's side IMPOSTOR_MAP_POOL_SIDE and its pages' side
// IMPOSTOR_MAP_PAGE (normals and albedo paged).
std::string sparseDefines(const libbake::SparseDepth& sparse, bool maps);

// A KTX2 image's levels into the bound texture of `target` (its storage allocated here), tightly packed.
void uploadLevels(GLenum target, GLenum internal, GLenum format, GLenum type, const libbake::Ktx2Image& img,
                  int first_level = 0);
// The smooth filter's footprints (libbake::smoothMaskTexture).
void uploadSmoothMask(GLuint& mask_tex, const libbake::Ktx2Image& mask);
// The bilinear sampler the smooth filter and bilinear page reads go through.
void linearSampler(GLuint& sampler);
// Normals: level 0 as baked, then the mip levels (libbake::normalMipTexture); returns the number of levels.
int uploadNormals(GLuint& tex, const libbake::LayerStack& st, const libbake::Ktx2Image& mips);
// Block maps (--textures bc): a 2D array of `layers` slices in `internal` (a compressed format) with every
// axis's levels at its base layer (axes[k] from base[k]); the slices between axes stay undefined (never read).
// Returns the number of levels.
int uploadBlockArray(GLuint& tex, GLenum internal, int layers, const std::vector<libbake::Ktx2Image>& axes,
                     const glm::ivec3& base);

}  // namespace libpreview
