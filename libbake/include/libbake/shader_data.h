// What the impostor shader reads beyond the layer maps, as the textures a renderer uploads: the smooth
// filter's mask, the normals' mip levels, the hierarchical march's occupancy pyramids and (several axes)
// their union grid. The bake writes them into the atlas as KTX2 files (manifest `shader_data`, version 3),
// so an engine only uploads and draws; for atlases without them (versions 1 and 2) a renderer computes
// them here from the decoded layers, byte for byte what the bake writes.
#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "libbake/atlas.h"
#include "libbake/ktx2.h"
#include "libbake/layer_filters.h"

namespace libbake {

// Every bake axis's layers in one stack, as the shader's texture arrays hold them: axis k's layers start at
// base[k], a multiple of 4 so that each depth slice (4 layers) belongs to one axis, the gaps holding the
// sentinel (no normal, no albedo). `layers[k]`: axis k's count. One axis: its stack as it is.
LayerStack joinAxes(const Atlas& atlas, glm::ivec3& layers, glm::ivec3& base);
// The same from every axis's decoded stack (at most 3), the primary first.
LayerStack joinStacks(std::vector<LayerStack> axes, glm::ivec3& layers, glm::ivec3& base);

// What a renderer's default filter reaches (the one place that policy lives; libpreview::defaultFilter maps
// it to its filters): the nearest texel for opaque shading on one axis, else the smooth filter's footprint.
PyramidReach defaultReach(bool opaque, int axes);
// The pyramid a bake stores: the default filter's for opaque shading, defaultReach(true, axes).
PyramidReach storedReach(int axes);
const char* reachName(PyramidReach reach);

// The occupancy pyramids of every axis (libbake::occupancyPyramid) as one RGBA16 unorm 2D array with its
// mip levels, slice frame * axes + k holding axis k's; and for several axes their union grid
// (libbake::unionGrid) as one R8 unorm 3D texture, frames stacked along w, one level per pyramid level from
// `union_first_level`: marked blocks 255, an unmarked block of the first level its chessboard distance to
// the nearest marked one (1 to 127, libbake::chessboardDistance: the march's empty-space leaps), 0 above.
// The grid is at most 128^3 a frame and at most `max_3d_size` deep (frames x side); none (no levels) for
// one axis or when fewer than 4 blocks a side would fit.
struct PyramidTextures {
    PyramidReach reach = PyramidReach::Own;
    Ktx2Image pyramid;     // R16G16B16A16_UNORM
    Ktx2Image union_grid;  // R8_UNORM, 3D
    int union_first_level = 0;
};
// `smooth_mask`: smoothFootprints(joined) where the caller has it (computed here otherwise, where the reach
// needs it).
PyramidTextures pyramidTextures(const Atlas& atlas, const LayerStack& joined, const glm::ivec3& layers,
                                const glm::ivec3& base, PyramidReach reach, int max_3d_size = 2048,
                                const std::vector<uint16_t>* smooth_mask = nullptr, PyramidShape shape = {});

// The occupancy pyramid's shape an atlas stores: pyramidShape(resolution), or the power of two with its full
// mip chain that atlases written before 2026-12-25 store (as the manifest's shader_data.pyramid.width and
// levels say).
PyramidShape storedPyramidShape(const Atlas& atlas);

// The smooth filter's mask (libbake::smoothFootprints) as an R16 unsigned integer 2D texture.
Ktx2Image smoothMaskTexture(const LayerStack& joined, const std::vector<uint16_t>* smooth_mask = nullptr);

// A normal as the shader's RGB10_A2 texel: each component c as c * 0.5 + 0.5 in 10 bits, alpha 3.
uint32_t packNormal10(const glm::vec3& n);
// The normals' mip levels 1 to 6 (libbake::normalMipLevels) as an A2B10G10R10 2D array whose level 0 is
// the normals' level 1: a renderer uploads its level k as the normal texture's level k + 1. None (no
// levels) without normals or for a 1 x 1 atlas.
Ktx2Image normalMipTexture(const LayerStack& joined);

// Per frame, one row of 3 RGBA32F texels, object space less the atlas's centre (which instances' transforms
// fold in): the frame's box min (w: the radius found inside every axis's solid, for a linear march's
// steps), its box max (w 0), and its occluder ball's centre and radius (0: none). The box is the manifest's
// frames.list[].bounds widened to what the layers hold (libbake::layersBox), within the cube; the cube
// where the manifest has no boxes. The ball: libbake::innerBall, shrunk by 1.5 texels (what the filters
// may move a surface by), at least a tenth of the radius.
Ktx2Image boundsTexture(const Atlas& atlas, const LayerStack& joined, const glm::ivec3& layers, const glm::ivec3& base);

// The directions of dopSlabs, in the primary axis's texture space p (p[k] = the cube's coordinate along the
// primary bake's axis k): across the box's six edge pairs and four corner pairs (with the box's own three, a
// 26-DOP). impostor_traversal.glsl's clipToDop writes the same ten in this order (GLSL cannot include this
// header; tests/gl's TheViewRayIsClippedToTheDop fails where the two disagree).
constexpr int kDopDirections[10][3] = {{1, 1, 0}, {1, -1, 0}, {1, 0, 1}, {1, 0, -1}, {0, 1, 1},
                                       {0, 1, -1}, {1, 1, 1}, {1, 1, -1}, {1, -1, 1}, {-1, 1, 1}};
// Frame `frame`'s 26-DOP less its box, as the preview uploads it (uBounds' texels 3-7 beside boundsTexture's
// row; impostor.vert's vDop): along each of kDopDirections n, the least and the most of n . p over every
// covered column's cell of every axis (what layersBox bounds), widened by a texel along each axis (|n|_1
// texels) and rounded outwards. Order: the lows of directions 0-3, their highs, the lows of 4-7, their highs,
// the lows of 8 and 9, their highs. Where nothing is covered, slabs every ray misses (low 1, high 0).
std::array<float, 20> dopSlabs(const Atlas& atlas, const LayerStack& joined, const glm::ivec3& layers,
                               const glm::ivec3& base, int frame);
// boundsTexture's rows (3 texels a frame) widened to 8 by each frame's dopSlabs (5 texels), as the preview
// uploads uBounds (frames in parallel).
Ktx2Image withDopSlabs(const Atlas& atlas, const LayerStack& joined, const glm::ivec3& layers, const glm::ivec3& base,
                       const Ktx2Image& bounds);

struct ShaderData {
    Ktx2Image smooth_mask, normal_mips, bounds;
    PyramidTextures pyramids;
};
ShaderData computeShaderData(const Atlas& atlas, const LayerStack& joined, const glm::ivec3& layers,
                             const glm::ivec3& base);

// Writes the textures into `dir` (shader_*.ktx2, Zstandard-compressed) and returns the manifest block
// that describes them (`shader_data`: per texture its file, vkFormat, dimensions and what it is for).
nlohmann::json writeShaderData(const std::filesystem::path& dir, const ShaderData& data);

// The atlas's stored textures (manifest `shader_data`), each checked against what this atlas needs (format,
// dimensions, levels) before use: Error BadAtlas naming the file otherwise. None for a manifest without them.
std::optional<ShaderData> readShaderData(const Atlas& atlas);

// Adds the shader data of the atlas in `dir` to the folder and manifest.json (version 3), computed from
// `decoded` (every axis's layers as the reader decodes the files: libbake::decodedLayers), or where that is
// empty from the layers read back. The bake's last step, on its temporary folder; returns the manifest.
nlohmann::json addShaderData(const std::string& dir, std::vector<LayerStack> decoded = {});

}  // namespace libbake
