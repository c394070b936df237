// The sRGB transfer function, written once: libtrace's textures, libbake's readers, encodings and pictures
// all convert through these (the GLSL side has its own copy in impostor.frag, held to this one by the
// preview's tests).
#pragma once

#include <cmath>

namespace libtrace {

// c clamped to [0, 1] (NaN to 0), then the sRGB curve (IEC 61966-2-1).
inline float srgbToLinear(float c) {
    c = c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

inline float linearToSrgb(float c) {
    c = c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

}  // namespace libtrace
