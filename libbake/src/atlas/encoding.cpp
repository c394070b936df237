#include "libbake/encoding.h"

#include <cmath>

#include "libtrace/colour.h"
#include <glm/gtc/packing.hpp>
#include <vector>

namespace libbake {

// The one place the formats' names are written (by enum order).
const std::vector<std::string>& depthFormatNames() {
    static const std::vector<std::string> names = {"u8", "u16", "f16", "f32"};
    return names;
}

const std::vector<std::string>& normalFormatNames() {
    static const std::vector<std::string> names = {"xyz8", "oct16"};
    return names;
}

const char* depthFormatName(DepthFormat f) {
    return depthFormatNames()[size_t(f)].c_str();
}

const char* normalFormatName(NormalFormat f) {
    return normalFormatNames()[size_t(f)].c_str();
}

bool parseDepthFormat(const std::string& s, DepthFormat& f) {
    for (DepthFormat c : {DepthFormat::U8, DepthFormat::U16, DepthFormat::F16, DepthFormat::F32})
        if (s == depthFormatName(c)) {
            f = c;
            return true;
        }
    return false;
}

const std::vector<std::string>& textureEncodingNames() {
    static const std::vector<std::string> names = {"png", "bc", "astc"};
    return names;
}

bool parseTextureEncoding(const std::string& s, TextureEncoding& t) {
    for (TextureEncoding c : {TextureEncoding::Png, TextureEncoding::Bc, TextureEncoding::Astc})
        if (s == textureEncodingNames()[size_t(c)]) {
            t = c;
            return true;
        }
    return false;
}

bool parseNormalFormat(const std::string& s, NormalFormat& f) {
    for (NormalFormat c : {NormalFormat::Xyz8, NormalFormat::Oct16})
        if (s == normalFormatName(c)) {
            f = c;
            return true;
        }
    return false;
}

double depthQuantum(DepthFormat f) {
    switch (f) {
        case DepthFormat::U8:
            return 1.0 / 255.0;
        case DepthFormat::U16:
            return 1.0 / 65535.0;
        case DepthFormat::F16:
            return 1.0 / 2048.0;  // half's spacing just below 1.0
        case DepthFormat::F32:
            return 1.0 / 16777216.0;
    }
    return 0.0;
}

float quantizeDepth(float d, DepthFormat f) {
    switch (f) {
        case DepthFormat::U8:
            return float(toUnorm8(d)) / 255.0f;
        case DepthFormat::U16:
            return float(toUnorm16(d)) / 65535.0f;
        case DepthFormat::F16:
            return glm::unpackHalf1x16(glm::packHalf1x16(d));
        case DepthFormat::F32:
            return d;
    }
    return d;
}

glm::vec2 octEncode(glm::vec3 n) {
    n /= (std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z));
    glm::vec2 e(n.x, n.y);
    if (n.z < 0.0f) {
        e = (1.0f - glm::abs(glm::vec2(n.y, n.x))) *
            glm::vec2(n.x >= 0.0f ? 1.0f : -1.0f, n.y >= 0.0f ? 1.0f : -1.0f);
    }
    return e;
}

glm::vec3 octDecode(glm::vec2 e) {
    glm::vec3 n(e.x, e.y, 1.0f - std::fabs(e.x) - std::fabs(e.y));
    if (n.z < 0.0f) {
        glm::vec2 xy = (1.0f - glm::abs(glm::vec2(n.y, n.x))) *
                       glm::vec2(n.x >= 0.0f ? 1.0f : -1.0f, n.y >= 0.0f ? 1.0f : -1.0f);
        n.x = xy.x;
        n.y = xy.y;
    }
    return glm::normalize(n);
}

float linearToSrgb(float c) {
    return libtrace::linearToSrgb(c);
}

float srgbToLinear(float c) {
    return libtrace::srgbToLinear(c);
}

uint32_t packNormalOct16(glm::vec3 n) {
    const float len = glm::length(n);
    if (!(len > 0.0f)) return 0;
    glm::vec2 e = octEncode(n / len) * 0.5f + 0.5f;
    return uint32_t(toUnorm16(e.x)) | uint32_t(toUnorm16(e.y)) << 16;
}

glm::vec3 unpackNormalOct16(uint32_t p) {
    if (p == 0) return glm::vec3(0.0f);
    glm::vec2 e(float(p & 0xFFFFu) / 65535.0f, float(p >> 16) / 65535.0f);
    return octDecode(e * 2.0f - 1.0f);
}

namespace {
// linear [0, 1] -> 8-bit sRGB by table: 16384 steps keep the error under a quarter of an 8-bit level
// where the curve is steepest (near black), and spare the baker three pow() calls per boundary.
uint8_t srgb8(float linear) {
    static const std::vector<uint8_t> table = [] {
        std::vector<uint8_t> t(16384);
        for (size_t i = 0; i < t.size(); ++i) t[i] = toUnorm8(linearToSrgb(float(i) / float(t.size() - 1)));
        return t;
    }();
    return table[size_t(unitClamp(linear) * 16383.0f + 0.5f)];
}
}  // namespace

uint32_t packAlbedo(glm::vec4 c) {
    return uint32_t(srgb8(c.r)) | uint32_t(srgb8(c.g)) << 8 | uint32_t(srgb8(c.b)) << 16 |
           uint32_t(toUnorm8(c.a)) << 24;
}

glm::vec4 unpackAlbedo(uint32_t p) {
    return glm::vec4(srgbToLinear(float(p & 0xFFu) / 255.0f), srgbToLinear(float((p >> 8) & 0xFFu) / 255.0f),
                     srgbToLinear(float((p >> 16) & 0xFFu) / 255.0f), float(p >> 24) / 255.0f);
}

}  // namespace libbake
