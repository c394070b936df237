// How layer data is stored in texels: depth formats, normal formats, colour. Each has an encode and a
// decode, so round-trip error is measured (tests/test_encoding.cpp), not guessed.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace libbake {

enum class DepthFormat { U8, U16, F16, F32 };
enum class NormalFormat { Xyz8, Oct16 };
// How the normal and albedo maps are stored (BakeSettings::textures): PNG images (lossless), or KTX2 arrays
// that a GPU holds as they are (block_compression.h): bc, BC5 normals and BC1/BC3 albedo (desktop GPUs);
// astc, ASTC 4 x 4 normals and albedo (mobile GPUs). Depth stays PNG.
enum class TextureEncoding { Png, Bc, Astc };
const std::vector<std::string>& textureEncodingNames();  // png, bc, astc
bool parseTextureEncoding(const std::string& s, TextureEncoding& t);
// Whether the normal and albedo maps are block-compressed KTX2 arrays (bc, astc).
inline bool blockMaps(TextureEncoding t) { return t != TextureEncoding::Png; }

// Every format's name, in order (the option table's choices and the manifest's words come from here).
const std::vector<std::string>& depthFormatNames();   // u8, u16, f16, f32
const std::vector<std::string>& normalFormatNames();  // xyz8, oct16
const char* depthFormatName(DepthFormat f);
const char* normalFormatName(NormalFormat f);
bool parseDepthFormat(const std::string& s, DepthFormat& f);
bool parseNormalFormat(const std::string& s, NormalFormat& f);

// The smallest step a depth format can store in [0, 1] (its quantum); 0 for float formats' ideal.
double depthQuantum(DepthFormat f);
// Rounds a depth in [0, 1] the way the format stores it (for tests and for statistics).
float quantizeDepth(float d, DepthFormat f);

// Octahedral map of a unit vector to [-1, 1]^2 (Meyer et al. 2010, "On Floating-Point Normal Vectors").
glm::vec2 octEncode(glm::vec3 n);
glm::vec3 octDecode(glm::vec2 e);

// x clamped to [0, 1], NaN to 0: every conversion to an integer goes through it (glm::clamp passes NaN on,
// and a NaN vertex colour once indexed the sRGB table with size_t(NaN)).
inline float unitClamp(float x) {
    return x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f;
}
// Fixed-point helpers: [0, 1] -> unsigned normalised integers, rounding to nearest.
inline uint16_t toUnorm16(float x) {
    return uint16_t(unitClamp(x) * 65535.0f + 0.5f);
}
inline uint8_t toUnorm8(float x) {
    return uint8_t(unitClamp(x) * 255.0f + 0.5f);
}

float linearToSrgb(float c);
float srgbToLinear(float c);

// Packed forms the baker keeps in memory, equal to what the files store (so nothing is lost to them):
// a unit normal as two 16-bit octahedral coordinates (0 means "no surface", which no normal encodes to),
// and a linear RGBA colour as 8-bit sRGB RGB + linear A.
uint32_t packNormalOct16(glm::vec3 n);
glm::vec3 unpackNormalOct16(uint32_t packed);  // zero vector for 0
uint32_t packAlbedo(glm::vec4 linear_rgba);
glm::vec4 unpackAlbedo(uint32_t packed);

}  // namespace libbake
