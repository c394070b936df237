// Animation frames tiled into one atlas: the grid and the tiling (libbake/bake.h, AtlasLayout).
#include "stages.h"

namespace libbake {

AtlasLayout layoutFrames(int frames, int tile, int gutter) {
    AtlasLayout l;
    l.tile = tile;
    l.gutter = gutter;
    l.frames = frames;
    l.cols = std::max(1, int(std::ceil(std::sqrt(double(frames)))));
    l.rows = (frames + l.cols - 1) / l.cols;
    if (l.width() > 16384 || l.height() > 16384)
        throw Error(ErrorCode::TooLarge, "",
                    std::to_string(frames) + " frames of " + std::to_string(tile) + "^2 (gutter " +
                        std::to_string(gutter) + ") need a " + std::to_string(l.width()) + " x " +
                        std::to_string(l.height()) +
                        " atlas; the limit is 16384 (fewer frames or a lower resolution)");
    return l;
}

LayerStack tileFrames(const std::vector<LayerStack>& frames, const AtlasLayout& l) {
    LayerStack a;
    if (frames.empty()) return a;
    const LayerStack& f0 = frames.front();
    a.resolution = f0.resolution;
    a.layers = f0.layers;
    a.width = l.width();
    a.height = l.height();
    const size_t n = size_t(a.width) * size_t(a.height) * size_t(a.layers);
    a.depth.assign(n, 1.0f);
    if (!f0.normal.empty()) a.normal.assign(n, 0u);
    if (!f0.albedo.empty()) a.albedo.assign(n, 0u);
    for (size_t k = 0; k < frames.size(); ++k) {
        const LayerStack& f = frames[k];
        const glm::ivec2 o = l.origin(int(k));
        for (int layer = 0; layer < a.layers; ++layer)
            for (int y = 0; y < f.resolution; ++y) {
                const size_t src = f.index(layer, 0, y), dst = a.index(layer, o.x, o.y + y);
                std::copy_n(&f.depth[src], size_t(f.resolution), &a.depth[dst]);
                if (!a.normal.empty()) std::copy_n(&f.normal[src], size_t(f.resolution), &a.normal[dst]);
                if (!a.albedo.empty()) std::copy_n(&f.albedo[src], size_t(f.resolution), &a.albedo[dst]);
            }
    }
    return a;
}

}  // namespace libbake
