// Filters over a baked layer stack that a renderer computes when it loads an atlas (as an engine would at
// import): the normals' mip levels and the smooth filter's footprint mask.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "libbake/bake.h"

namespace libbake {

// Mip levels of the normal maps, the paper's remedy for refraction normals read off the surface
// (section 4: "the normal textures are mipmapped so each sampled point is actually the average of
// several neighboring points"). Level k (1..levels) has planes of max(1, width >> k) x max(1, height >> k)
// per layer; each texel averages the 2 x 2 texels of level k-1 that hold a surface on that layer (no
// surface: zero, as in level 0) and is renormalised, so empty texels neither shorten nor bend it. Returned
// as [level - 1][(layer * h_k + y) * w_k + x], unit vectors or zero.
std::vector<std::vector<glm::vec3>> normalMipLevels(const LayerStack& stack, int levels);

// Where the preview's smooth filter may blend: bit s of texel (x, y) (row-major, width x height) is set
// when the 2 x 2 texels (x..x+1, y..y+1; clamped at the edge) agree on layers 4s..4s+3 — each layer present
// in all four or in none, its depths within `spread_texels` texels of each other — and none of those
// texels holds an interval thinner than `thin_texels` (a 1-texel shell: blending would mix a sheet's two
// sides). Bilinear filtering there samples one continuous surface. Slices past 16 (64 layers) stay 0.
std::vector<uint16_t> smoothFootprints(const LayerStack& stack, float spread_texels = 32.0f,
                                       float thin_texels = 2.5f);

}  // namespace libbake
