#include "libbake/encoding.h"

#include <cmath>
#include <glm/gtc/packing.hpp>

namespace libbake {

const char* depthFormatName(DepthFormat f) {
    switch (f) {
        case DepthFormat::U8:
            return "u8";
        case DepthFormat::U16:
            return "u16";
        case DepthFormat::F16:
            return "f16";
        case DepthFormat::F32:
            return "f32";
    }
    return "?";
}

const char* normalFormatName(NormalFormat f) {
    return f == NormalFormat::Xyz8 ? "xyz8" : "oct16";
}

bool parseDepthFormat(const std::string& s, DepthFormat& f) {
    for (DepthFormat c : {DepthFormat::U8, DepthFormat::U16, DepthFormat::F16, DepthFormat::F32})
        if (s == depthFormatName(c)) {
            f = c;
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
    c = glm::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

float srgbToLinear(float c) {
    c = glm::clamp(c, 0.0f, 1.0f);
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace libbake
