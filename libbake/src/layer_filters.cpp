// Filters over a baked layer stack, computed when an atlas is loaded: the normals' mip levels (the paper's
// remedy for stray refraction normals) and the smooth filter's footprint mask.
#include "libbake/layer_filters.h"

#include <algorithm>

namespace libbake {

std::vector<std::vector<glm::vec3>> normalMipLevels(const LayerStack& st, int levels) {
    std::vector<std::vector<glm::vec3>> out;
    if (st.normal.empty() || st.layers < 1 || st.width < 1 || st.height < 1) return out;
    int w = st.width, h = st.height;
    std::vector<glm::vec3> prev(size_t(st.layers) * size_t(w) * size_t(h));
    for (size_t i = 0; i < prev.size(); ++i) {
        const glm::vec3 n = st.normalAt(i);
        prev[i] = glm::dot(n, n) > 0.25f ? glm::normalize(n) : glm::vec3(0.0f);
    }
    for (int k = 1; k <= levels && (w > 1 || h > 1); ++k) {
        const int nw = std::max(1, w >> 1), nh = std::max(1, h >> 1);
        std::vector<glm::vec3> cur(size_t(st.layers) * size_t(nw) * size_t(nh), glm::vec3(0.0f));
        for (int l = 0; l < st.layers; ++l)
            for (int y = 0; y < nh; ++y)
                for (int x = 0; x < nw; ++x) {
                    glm::vec3 sum(0.0f);
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx) {
                            const int sx = std::min(2 * x + dx, w - 1), sy = std::min(2 * y + dy, h - 1);
                            sum += prev[(size_t(l) * size_t(h) + size_t(sy)) * size_t(w) + size_t(sx)];
                        }
                    if (glm::dot(sum, sum) > 1e-12f)
                        cur[(size_t(l) * size_t(nh) + size_t(y)) * size_t(nw) + size_t(x)] =
                            glm::normalize(sum);
                }
        out.push_back(cur);
        prev.swap(cur);
        w = nw;
        h = nh;
    }
    return out;
}

}  // namespace libbake

namespace libbake {

std::vector<uint16_t> smoothFootprints(const LayerStack& st, float spread_texels, float thin_texels) {
    const int w = st.width, h = st.height;
    std::vector<uint16_t> mask(size_t(std::max(w, 0)) * size_t(std::max(h, 0)), 0);
    if (w < 1 || h < 1 || st.layers < 1 || st.resolution < 1) return mask;
    const float spread = spread_texels / float(st.resolution), thin = thin_texels / float(st.resolution);
    auto depth = [&](int l, int x, int y) {
        return l < st.layers ? st.depth[st.index(l, std::min(x, w - 1), std::min(y, h - 1))] : 1.0f;
    };
    const int slices = std::min((st.layers + 3) / 4, 16);
    for (int s = 0; s < slices; ++s)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                bool ok = true;
                for (int c = 0; c < 4 && ok; ++c) {
                    float lo = 2.0f, hi = -1.0f;
                    for (int k = 0; k < 4; ++k) {
                        const float v = depth(4 * s + c, x + (k & 1), y + (k >> 1));
                        lo = std::min(lo, v);
                        hi = std::max(hi, v);
                    }
                    ok = (lo < 1.0f) == (hi < 1.0f) && hi - lo <= spread;
                }
                for (int k = 0; k < 4 && ok; ++k)
                    for (int c = 0; c < 4 && ok; c += 2) {
                        const float d0 = depth(4 * s + c, x + (k & 1), y + (k >> 1)),
                                    d1 = depth(4 * s + c + 1, x + (k & 1), y + (k >> 1));
                        ok = !(d1 < 1.0f && d1 - d0 < thin);
                    }
                if (ok) mask[size_t(y) * size_t(w) + size_t(x)] |= uint16_t(1u << s);
            }
    return mask;
}

}  // namespace libbake
