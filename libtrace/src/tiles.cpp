#include "libtrace/tiles.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <atomic>

namespace libtrace {

void forEachTile(int width, int height, int tile_size, const std::function<bool(const TileRect&)>& fn) {
    if (width <= 0 || height <= 0) return;
    if (tile_size < 1) tile_size = 1;
    const int tiles_x = (width + tile_size - 1) / tile_size;
    const int tiles_y = (height + tile_size - 1) / tile_size;
    std::atomic<bool> cancelled{false};
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, tiles_y, 1, 0, tiles_x, 1), [&](const tbb::blocked_range2d<int>& r) {
            for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
                for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx) {
                    if (cancelled.load(std::memory_order_relaxed)) return;
                    TileRect rect{tx * tile_size, ty * tile_size, std::min(width, (tx + 1) * tile_size),
                                  std::min(height, (ty + 1) * tile_size)};
                    if (!fn(rect)) cancelled = true;
                }
        });
}

}  // namespace libtrace
