// Parallel loops over an image in square tiles (TBB), the unit of work for ray batches.
#pragma once

#include <functional>

namespace libtrace {

struct TileRect {
    int x0, y0, x1, y1;  // half-open: [x0, x1) x [y0, y1)
};

// Calls `fn` for every tile of a width x height image, in parallel. `fn` must be thread-safe.
// Returning false from `fn` cancels the remaining tiles (best effort).
void forEachTile(int width, int height, int tile_size, const std::function<bool(const TileRect&)>& fn);

}  // namespace libtrace
