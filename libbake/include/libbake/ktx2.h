// KTX 2.0 texture containers (Khronos, "KTX File Format Specification" 2.0): what the atlas stores for a
// renderer to upload as it is, read by three.js's KTX2Loader, Godot, Unreal and libktx. Written and read
// here for the uncompressed formats the impostor shader samples, one level after another, each level's
// images in the specification's order (layer, then z slice, then rows, x fastest), optionally
// supercompressed with Zstandard (scheme 2, one frame per level), with a basic data format descriptor and a
// KTXwriter key.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace libbake {

// The Vulkan formats we write (VkFormat values, as KTX2's vkFormat holds them).
enum class VkFormat : uint32_t {
    R8_UNORM = 9,
    R8G8B8A8_UNORM = 37,
    R8G8B8A8_SRGB = 43,
    A2B10G10R10_UNORM_PACK32 = 64,  // R in bits 0-9, G 10-19, B 20-29, A 30-31 of a 32-bit word (GL's RGB10_A2)
    R16_UNORM = 70,
    R16_UINT = 74,
    R16G16B16A16_UNORM = 91,
    R16G16B16A16_SFLOAT = 97,
    R32G32B32A32_SFLOAT = 109,
    // Block-compressed (4 x 4 texels a block; Khronos Data Format 1.3, chapter 20 "S3TC" and 21 "RGTC").
    BC1_RGBA_SRGB_BLOCK = 134,  // 8 B a block: two RGB565 endpoints, 2-bit indices, punch-through alpha
    BC3_SRGB_BLOCK = 138,       // 16 B: a BC4 alpha block, then a BC1 colour block
    BC4_UNORM_BLOCK = 139,      // 8 B: two 8-bit endpoints, 3-bit indices
    BC5_UNORM_BLOCK = 141,      // 16 B: two BC4 blocks, red then green
    // ASTC (Khronos Data Format 1.3, chapter 23), 4 x 4 texels in 16 B: what mobile GPUs sample.
    ASTC_4x4_UNORM_BLOCK = 157,
    ASTC_4x4_SRGB_BLOCK = 158,
};

// The format's name as Vulkan spells it without the prefix ("R16G16B16A16_UNORM"), and its texel size in
// bytes (of a block for a block-compressed format); 0 for a format not in the list above.
const char* vkFormatName(uint32_t format);
uint32_t vkFormatTexelBytes(uint32_t format);
// Texels per side of the format's block: 4 for the BC and ASTC formats, else 1.
int vkFormatBlockSide(uint32_t format);

// One texture: level 0 is width x height (x depth for a 3D texture, with `layers` array layers); level k
// halves each dimension (at least 1). levels[k] holds its bytes uncompressed, little-endian.
struct Ktx2Image {
    uint32_t vk_format = 0;
    int width = 0, height = 0;
    int depth = 0;   // 0: a 2D texture, else a 3D one of that many slices
    int layers = 0;  // 0: not an array, else its layer count
    std::vector<std::vector<uint8_t>> levels;

    int levelWidth(int k) const;
    int levelHeight(int k) const;
    int levelDepth(int k) const;  // 1 for a 2D texture
    // Bytes level k holds: texel size x its width x height x max(1, depth_k) x max(1, layers); for a block
    // format, block size x its blocks (width and height rounded up to whole blocks).
    uint64_t levelBytes(int k) const;
    uint64_t bytes() const;  // every level
};

// Writes `image` to `path` (replacing it), Zstandard-compressed at `zstd_level` (1-19) or uncompressed with 0.
// Error OutputFailed naming the file when it cannot; Error Internal when a level's size disagrees with
// the image's dimensions.
void writeKtx2(const std::string& path, const Ktx2Image& image, int zstd_level = 9);

// Reads a KTX2 file we write (the formats above; supercompression none or Zstandard), checking the
// identifier, the header's dimensions (each at most `max_side`, levels no more than the full chain), the
// index and every level against the file's size, the data format descriptor against vkFormat, and the
// decompressed sizes, before any level is allocated (the memory guard included, and at most `max_bytes`
// uncompressed in all: what the caller expects). Error BadAtlas naming the file and what is wrong
// otherwise, and where it is absent, not a regular file or (with `inside` set) not inside that folder.
Ktx2Image readKtx2(const std::string& path, int max_side = 16384, const std::string& inside = "",
                   uint64_t max_bytes = UINT64_MAX);

// The same from bytes already read (`name` for messages).
Ktx2Image parseKtx2(const std::string& bytes, const std::string& name, int max_side = 16384,
                    uint64_t max_bytes = UINT64_MAX);

// The bytes writeKtx2 writes.
std::string serializeKtx2(const Ktx2Image& image, int zstd_level = 9);

}  // namespace libbake
