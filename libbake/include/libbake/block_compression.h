// Block compression of layer maps (issue 23): BC1, BC3, BC4 and BC5 through libsquish and ASTC 4 x 4 through
// astcenc, the packaged encoders (Debian's libsquish-dev, libastcenc-dev), in parallel over rows of blocks,
// and the decoder every CPU reader of a compressed atlas uses.
#pragma once

#include <cstdint>
#include <vector>

#include "libbake/bake.h"
#include "libbake/ktx2.h"

namespace libbake {

// Compresses a w x h image of 4-byte RGBA texels (rows packed, x fastest) into `vk_format`'s 4 x 4 blocks
// (BC1_RGBA_SRGB_BLOCK, BC3_SRGB_BLOCK, ASTC_4x4_SRGB_BLOCK: RGBA; BC4_UNORM_BLOCK: R; BC5_UNORM_BLOCK and
// ASTC_4x4_UNORM_BLOCK: R and G, the latter coded as R, R, R, G so that a GPU reads them as R and A), rows of
// blocks in order, partial blocks at the right and bottom edges. `valid` (w x h bytes, optional): only texels
// where it is non-zero are fitted; the others may decode to anything (a layer's texels without a boundary,
// which the shader never reads). A block without a valid texel is written as zeros (BC) or a constant block
// (ASTC). Colour fits use libsquish's cluster fit, ASTC astcenc's medium preset. Error Internal for a format
// that is not a block format.
std::vector<uint8_t> compressBlocks(const uint8_t* rgba, int w, int h, uint32_t vk_format,
                                    const uint8_t* valid = nullptr);

// Decodes blocks written as above back to w x h RGBA texels (BC4: R, 0, 0, 255; BC5 and ASTC_4x4_UNORM_BLOCK:
// R, G, 0, 255).
std::vector<uint8_t> decompressBlocks(const uint8_t* blocks, int w, int h, uint32_t vk_format);

// The block maps' formats: normals BC5 (bc) or ASTC_4x4_UNORM (astc); albedo BC1 where every boundary's alpha
// is 1, else BC3 (bc), or ASTC_4x4_SRGB (astc, alpha or not). Whether a vkFormat is one of a map's.
uint32_t normalBlockFormat(TextureEncoding t);
uint32_t albedoBlockFormat(TextureEncoding t, bool opaque);
bool isNormalBlockFormat(uint32_t vk_format);
bool isAstcFormat(uint32_t vk_format);  // ASTC_4x4_UNORM_BLOCK or ASTC_4x4_SRGB_BLOCK (--textures astc's)
bool isAlbedoBlockFormat(uint32_t vk_format);

// Bytes of a w x h image in `vk_format`'s blocks.
uint64_t blockBytes(int w, int h, uint32_t vk_format);

// `--textures bc` and `astc`: a layer stack's maps as KTX2 2D arrays of its layers (array layer l = stack
// layer l), each texel fitted only where layer l holds a boundary (depth below the sentinel):
// - normals: BC5 or ASTC, R and G the octahedral coordinates (e + 1) / 2 of the unit normal (with z negated on
//   even layers, the entries: they face -w, and -z is the map's singular direction), levels 0 and the mip
//   levels normalMipLevels gives (each the renormalised mean of the 2 x 2 texels below, within its layer);
// - albedo: BC1 with punch-through alpha where every boundary's alpha is 1 (opaque assets), else BC3 (the
//   caller decides over every axis: a renderer holds all axes' layers in one texture of one format), or
//   ASTC; sRGB.
Ktx2Image normalBlocks(const LayerStack& st, TextureEncoding t = TextureEncoding::Bc);
Ktx2Image albedoBlocks(const LayerStack& st, bool opaque, TextureEncoding t = TextureEncoding::Bc);
// Whether every boundary of the stacks has albedo alpha 1.
bool opaqueAlbedo(const std::vector<LayerStack>& stacks);

// Level 0 of such a texture decoded into the stack's normals (packNormalOct16) or albedo (packed RGBA8),
// where its depth (already decoded) holds a boundary; elsewhere 0 (no surface). `st.normal` / `st.albedo`
// are sized here. Error BadAtlas naming `name` where the texture's format, size or layer count is not the
// stack's.
void decodeNormalBlocks(const Ktx2Image& img, LayerStack& st, const std::string& name);
void decodeAlbedoBlocks(const Ktx2Image& img, LayerStack& st, const std::string& name);

}  // namespace libbake
