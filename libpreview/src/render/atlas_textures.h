// Internal: an atlas's layers as the textures the impostor shader reads, in the formats the files store
// (u8/u16 depth as RGBA16 unorm, f16/f32 as RGBA32F; normals RGB10_A2 (n / 2 + 1 / 2) with their mip levels; albedo sRGB8).
#pragma once

#include <glm/glm.hpp>

#include "gl/gl_program.h"
#include "libbake/atlas.h"

namespace libpreview {

// Every bake axis's layers in one stack (the texture arrays the shader reads): axis k's layers start at
// base[k], a multiple of 4 so that each depth slice (4 layers) belongs to one axis; the gaps hold the
// sentinel. One axis: its stack as it is.
libbake::LayerStack joinAxes(const libbake::Atlas& a, glm::ivec3& layers, glm::ivec3& base);

// An RGBA (or sRGB) 2D array texture of `count` slices, clamped at the edges.
void makeArray(GLuint& tex, GLenum internal, int w, int h, int count, GLenum format, GLenum type, const void* data);
// Depth: 4 layers per RGBA slice, sentinel 1.0 in unused channels.
void uploadDepth(GLuint& tex, const libbake::LayerStack& st, libbake::DepthFormat format);
// The smooth filter's footprints (libbake::smoothFootprints) and the bilinear sampler it reads through.
void uploadSmoothMask(GLuint& mask_tex, GLuint& sampler, const libbake::LayerStack& st);
// Normals: level 0 as baked, then libbake's normal mip levels; returns the number of levels.
int uploadNormals(GLuint& tex, const libbake::LayerStack& st);

}  // namespace libpreview
