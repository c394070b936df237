// Filters over a baked layer stack that a renderer computes when it loads an atlas (as an engine would at
// import): the normals' mip levels, the smooth filter's footprint mask and the hierarchical march's
// occupancy pyramid.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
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
// The mip levels a renderer builds above the normals (the shader's --normal-lod range), and how many of them
// a width x height atlas has (fewer where it reaches 1 x 1 first).
constexpr int kNormalMipLevels = 6;
int normalMipCount(int width, int height);

// Where the preview's smooth filter may blend: bit s of texel (x, y) (row-major, width x height) is set
// when the 2 x 2 texels (x..x+1, y..y+1; clamped at the edge) agree on layers 4s..4s+3 — each layer present
// in all four or in none, its depths within `spread_texels` texels of each other — and none of those
// texels holds an interval thinner than `thin_texels` (a 1-texel shell: blending would mix a sheet's two
// sides). Bilinear filtering there samples one continuous surface. Slices past 16 (64 layers) stay 0.
std::vector<uint16_t> smoothFootprints(const LayerStack& stack, float spread_texels = 32.0f,
                                       float thin_texels = 2.5f);

// The hierarchical march's empty-space pyramid (a min-max mipmap over the columns, as maximum mipmaps are
// for height fields), one per frame tile of one bake axis's layers [first_layer, first_layer + layers) of
// `stack`. Level 0 is `size` x `size` (pyramidShape: the tile, rounded up to a few blocks of the top level;
// the rest empty), level k one texel per 2^k x 2^k columns, up to the top level's few blocks. Each texel
// holds two ranges of w
// (min, max, min, max) that together contain all the solid its columns show: the interval from layer 0 to
// layer 1 and the one from layer 2 to the last (an odd count's last interval runs to w = 1), so the gap
// between a stack's shells stays visible. Stored as 16-bit unsigned normalised, minima rounded down and
// maxima up; an empty range is (1, 0). `reach` says what a read inside a column can see, for the filter
// the renderer samples with:
enum class PyramidReach {
    Own,       // nearest texel: the column's own layers
    Smooth,    // the smooth filter: bilinear where the 2 x 2 texels hold the same layers (the mask,
               // smoothFootprints), so a column also takes, from each footprint holding it that agrees,
               // what a read inside its texel can blend: half-way to those neighbours and a little more
               // (the extremes of bilinear values over the texel's quadrant, at its corners); where none
               // agrees, its own ranges (before 2026-12-24: its eight neighbours' whole ranges always)
    Bilinear,  // the GPU's bilinear everywhere: every neighbour's ranges, and where neighbours disagree
               // on a layer, it blends with the sentinel and may lie anywhere up to w = 1
};
// The pyramid's shape for tiles of `tile` texels a side: level 0 is `size` a side, levels 0 to `levels` - 1
// each halve it exactly (size is a multiple of 2^(levels - 1)), and the top level holds size >> (levels - 1)
// blocks a side, at most kPyramidTopBlocks: the smallest such size holding the tile, and of those the one
// with the most top blocks (the lowest top, so a walk starting at the top reads fewer levels on its way
// down: 512 is 16 blocks of 32, 6 levels). Before 2026-12-25 every pyramid was the next power of two with one
// top block (a 384^2 atlas took a 512^2 pyramid: 2.7 MiB an axis instead of 1.5; a 512^2 one 10 levels),
// which `legacy` gives (how atlases written before store it).
struct PyramidShape {
    int size = 0, levels = 0;
    bool operator==(const PyramidShape& o) const { return size == o.size && levels == o.levels; }
};
constexpr int kPyramidTopBlocks = 16;
PyramidShape pyramidShape(int tile, bool legacy = false);

struct OccupancyPyramid {
    int size = 0;    // level 0's side (pyramidShape)
    int levels = 0;  // its levels: size >> (levels - 1) blocks a side on the top one
    int tiles = 0;   // frames
    // [level][(tile * side + y) * side + x], side = size >> level: {min A, max A, min B, max B}
    std::vector<std::vector<std::array<uint16_t, 4>>> data;
    uint64_t bytes() const;  // what the levels hold, as a renderer uploads them
};
// `smooth_mask`: smoothFootprints(stack) where the caller has it (computed here otherwise).
// `shape`: pyramidShape(layout.tile) where left empty (another shape only for a reader of older atlases and
// for tests).
OccupancyPyramid occupancyPyramid(const LayerStack& stack, const AtlasLayout& layout, int first_layer, int layers,
                                  PyramidReach reach = PyramidReach::Own, const std::vector<uint16_t>* smooth_mask = nullptr,
                                  PyramidShape shape = {});

// Multi-axis atlases: the blocks any axis's pyramid may hold solid in, as 3D grids in the primary axis's
// voxels (so the march tests a coarse block with one read instead of one per axis). Level `first_level`
// (of the pyramids) is `size`^3 per tile; each level above halves it (a block is marked where one of its
// eight children is), up to the pyramid's top level. A block (i, j, m) of level k covers voxels [i, i + 1) *
// 2^k in u and likewise in v and w, of a tile `resolution` voxels a side. `to_axis[a]`: for bake axis a,
// which primary component gives each of its (u, v, w) (the permutation between their texture spaces).
// Data: [level - first_level][((tile * side + m) * side + j) * side + i], 1 where marked.
struct UnionGrid {
    int first_level = 0, size = 0, tiles = 0;
    std::vector<std::vector<uint8_t>> data;
    uint64_t bytes() const;
};
// The union grid's side per frame: the side of the lowest pyramid level at most 128 a side, halved (a level
// up, to the pyramid's top at most) until `frames` of them stacked fit `max_3d_size` (a GL's 3D texture
// limit; 2048 is what OpenGL 4.5 guarantees and what bakes store); 0 where fewer than 4 blocks a side would
// fit (no grid: the march reads every axis's pyramid). Its first level is log2(pyramid.size / side).
constexpr int kUnionGridMaxSide = 128;
int unionGridSide(const PyramidShape& pyramid, int frames, int max_3d_size = 2048);
UnionGrid unionGrid(const std::vector<OccupancyPyramid>& axes, const std::vector<glm::ivec3>& to_axis,
                    int resolution, int size);

// For a level of a union grid (`marks`: tiles of side^3 cells, as UnionGrid::data[k]), each cell's chessboard
// (L-infinity) distance in cells to the nearest marked cell of its own tile, at most `cap`: 0 where marked,
// `cap` where none is nearer (or the tile has none). Every cell within d - 1 of a cell at distance d is
// unmarked, so a ray may leave that cube of cells at once (the march's empty-space leaps).
std::vector<uint8_t> chessboardDistance(const std::vector<uint8_t>& marks, int side, int tiles, int cap);

// An occluder for hidden-surface culling: a ball inside the solid of frame `frame`, in texture cube
// coordinates (x, y, z order, as Volume::toCube) and texture units, for a renderer that draws these
// balls' fronts first and skips an impostor's fragment where one is nearer than its quad (nothing of it can
// show there). Inside for every bake axis at once: for each axis a (layers first_layer[a] ..
// + layers[a] of the stack, texture axes `axes[a]` as u, v, w) and every texel column whose cell the ball
// reaches, the ball's chord there lies within one solid interval. Then shrunk by `margin` (texture units:
// what filtering may move a surface) and to 90 %, so a march stepping through it cannot step over its
// rim. radius 0 where no ball of at least `min_radius` fits (before the shrinking). Candidates: the
// middles of the longest intervals of a 16 x 16 grid of the first axis's columns, best first, at most
// `tries` evaluated.
// Every column of frame `frame` that holds a layer, along every axis k (as innerBall's arguments): its cell in
// the cube [0, 1]^3 (object axes), the texel's square across and from its first layer to its last along
// axes[k].z, handed to `cell(lo, hi)`.
void forEachLayerCell(const LayerStack& stack, const AtlasLayout& layout, int frame, const std::vector<glm::ivec3>& axes,
                      const std::vector<int>& first_layer, const std::vector<int>& layers,
                      const std::function<void(const glm::dvec3& lo, const glm::dvec3& hi)>& cell);

// The object-space box of what frame `frame`'s layers hold along every axis (as innerBall's arguments; the
// volume's centre and half-size map the cube to object space): each covered column's cell from its first layer
// to its last, widened by a texel. A renderer widens a manifest's frames.list[].bounds to it, so a box too
// small cannot cut the picture. A point at the centre where nothing is covered.
Box layersBox(const LayerStack& stack, const AtlasLayout& layout, int frame, const std::vector<glm::ivec3>& axes,
              const std::vector<int>& first_layer, const std::vector<int>& layers, const glm::dvec3& center,
              double half_size);

struct InnerBall {
    glm::dvec3 center{0.5};
    double radius = 0.0;  // shrunk: what a renderer draws
    double inside = 0.0;  // the radius found inside every axis's solid (before the margin and the 90 %)
};
InnerBall innerBall(const LayerStack& stack, const AtlasLayout& layout, int frame, const std::vector<glm::ivec3>& axes,
                    const std::vector<int>& first_layer, const std::vector<int>& layers, double margin,
                    double min_radius, int tries = 12);

}  // namespace libbake
