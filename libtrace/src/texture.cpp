// Texture lookups the way a glTF viewer does them: wrap modes per axis, nearest or bilinear, sRGB colour
// decoded to linear before filtering.
#include <array>
#include <cmath>

#include "libtrace/colour.h"
#include "libtrace/mesh.h"

namespace libtrace {

namespace {

const std::array<float, 256>& srgbToLinearTable() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) {
            t[size_t(i)] = srgbToLinear(float(i) / 255.0f);
        }
        return t;
    }();
    return table;
}

int wrapIndex(int i, int n, Wrap mode) {
    switch (mode) {
        case Wrap::ClampToEdge:
            return i < 0 ? 0 : (i >= n ? n - 1 : i);
        case Wrap::MirroredRepeat: {
            int period = 2 * n;
            int m = ((i % period) + period) % period;
            return m < n ? m : period - 1 - m;
        }
        case Wrap::Repeat:
        default:
            return ((i % n) + n) % n;
    }
}

}  // namespace

glm::vec4 Texture::sample(glm::vec2 uv) const {
    if (width <= 0 || height <= 0 || rgba.size() < size_t(width) * size_t(height) * 4) return glm::vec4(1.0f);
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = glm::vec2(0.0f);
    const auto& lut = srgbToLinearTable();
    auto texel = [&](int x, int y) {
        x = wrapIndex(x, width, wrap_s);
        y = wrapIndex(y, height, wrap_t);
        const uint8_t* p = &rgba[(size_t(y) * size_t(width) + size_t(x)) * 4];
        if (srgb) return glm::vec4(lut[p[0]], lut[p[1]], lut[p[2]], float(p[3]) / 255.0f);
        return glm::vec4(p[0], p[1], p[2], p[3]) / 255.0f;
    };
    // Keep the coordinate in a range where float keeps sub-texel precision, before indexing.
    float fx = uv.x * float(width) - 0.5f, fy = uv.y * float(height) - 0.5f;
    if (std::fabs(fx) > 1e7f || std::fabs(fy) > 1e7f) return texel(0, 0);
    if (nearest) return texel(int(std::floor(fx + 0.5f)), int(std::floor(fy + 0.5f)));
    int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    float ax = fx - float(x0), ay = fy - float(y0);
    glm::vec4 top = glm::mix(texel(x0, y0), texel(x0 + 1, y0), ax);
    glm::vec4 bottom = glm::mix(texel(x0, y0 + 1), texel(x0 + 1, y0 + 1), ax);
    return glm::mix(top, bottom, ay);
}

glm::vec2 TextureTransform::apply(glm::vec2 uv) const {
    float c = std::cos(rotation), s = std::sin(rotation);
    glm::vec2 scaled = uv * scale;
    // KHR_texture_transform: rotation matrix [c s; -s c] in column order (x' = c*x + s*y, y' = -s*x + c*y).
    glm::vec2 rotated(c * scaled.x + s * scaled.y, -s * scaled.x + c * scaled.y);
    return rotated + offset;
}

}  // namespace libtrace
