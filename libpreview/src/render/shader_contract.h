// The C++ mirror of libpreview/shaders/impostor_uniforms.glsl: one struct per std140 uniform block (members in
// the block's order, padded as std140 lays them out, every size and offset asserted here) and the unit of every
// texture. checkContract holds a linked program to the mirror once, when the program is made (block sizes,
// every member's offset, every sampler's unit), so a change on one side only fails loudly at link time.
#pragma once

#include <cstddef>
#include <glm/glm.hpp>

#include "gl/gl_program.h"

namespace libpreview::contract {

// std140: a mat3 is three columns of four floats.
struct Mat3 {
    glm::vec4 c[3];
    Mat3() = default;
    explicit Mat3(const glm::mat3& m) {
        for (int k = 0; k < 3; ++k) c[k] = glm::vec4(m[k], 0.0f);
    }
};
static_assert(sizeof(Mat3) == 48);

// `uniform ImpostorView` (binding 0): per draw.
struct ViewBlock {
    glm::mat4 view_proj;          // uViewProj
    glm::vec3 eye;                // uEye
    float ambient;                // uAmbient
    glm::vec3 view_dir;           // uViewDir
    int32_t ortho;                // uOrtho
    glm::vec3 light;              // uLight
    float ior;                    // uIor
    glm::vec3 absorption;         // uAbsorption
    int32_t max_bounces;          // uMaxBounces
    int32_t linear_steps;         // uLinearSteps
    int32_t binary_steps;         // uBinarySteps
    int32_t shadow_steps;         // uShadowSteps
    int32_t fresnel;              // uFresnel
    int32_t has_env_map;          // uHasEnvMap
    float normal_lod;             // uNormalLod
    int32_t union_level;          // uUnionLevel
    int32_t union_size;           // uUnionSize
    int32_t count_fetches;        // uCountFetches
    float lod_pixels;             // uLodPixels
    int32_t fetch_budget;         // uFetchBudget
    float near_plane;             // uNearPlane
    int32_t occlusion;            // uOcclusion
    float occluder_far;           // uOccluderFar
    int32_t occluder_far_first;   // uOccluderFarFirst
    int32_t occluder_linear;      // uOccluderLinear
};
static_assert(sizeof(ViewBlock) == 192);
static_assert(offsetof(ViewBlock, eye) == 64 && offsetof(ViewBlock, view_dir) == 80 && offsetof(ViewBlock, light) == 96);
static_assert(offsetof(ViewBlock, absorption) == 112 && offsetof(ViewBlock, linear_steps) == 128);
static_assert(offsetof(ViewBlock, has_env_map) == 144 && offsetof(ViewBlock, count_fetches) == 160);
static_assert(offsetof(ViewBlock, lod_pixels) == 164 && offsetof(ViewBlock, fetch_budget) == 168 &&
              offsetof(ViewBlock, near_plane) == 172);

// `uniform ImpostorAtlas` (binding 1): per atlas (and its filter's union grid).
struct AtlasBlock {
    Mat3 to_uvw;                  // uToUvw
    Mat3 axis_perm[3];            // uAxisPerm
    glm::vec4 axis_w[3];          // uAxisW
    glm::ivec4 axis_layers;       // uAxisLayers
    glm::ivec4 axis_base;         // uAxisBase
    glm::vec3 center;             // uCenter
    float radius;                 // uRadius
    glm::vec2 atlas_size;         // uAtlasSize
    float half_size;              // uHalfSize
    float sphere_radius;          // uSphereRadius
    float texel;                  // uTexel
    float tile_size;              // uTileSize
    float gutter;                 // uGutter
    int32_t grid_cols;            // uGridCols
    int32_t layers;               // uLayers
    int32_t has_normal;           // uHasNormal
    int32_t has_albedo;           // uHasAlbedo
    int32_t pyramid_top;          // uPyramidTop
    int32_t has_bounds;           // uHasBounds
    int32_t has_dop;              // uHasDop
    int32_t pad_[2];
};
static_assert(sizeof(AtlasBlock) == 352);
static_assert(offsetof(AtlasBlock, axis_perm) == 48 && offsetof(AtlasBlock, axis_w) == 192);
static_assert(offsetof(AtlasBlock, axis_layers) == 240 && offsetof(AtlasBlock, center) == 272);
static_assert(offsetof(AtlasBlock, atlas_size) == 288 && offsetof(AtlasBlock, texel) == 304 && offsetof(AtlasBlock, layers) == 320);

constexpr GLuint kViewBinding = 0, kAtlasBinding = 1;  // the blocks' binding points
constexpr GLuint kFetchImageUnit = 0;                  // uFetchImage (IMPOSTOR_INSTRUMENT)
constexpr GLuint kFragmentImageUnit = 1;               // uFragmentImage (IMPOSTOR_INSTRUMENT)
// impostor_uniforms.glsl's kFarMinSteps: the far variant's fewest linear steps, by which occluder.vert shrinks
// a far instance's ball (the CPU's instance culling sizes the balls the same way; the renderer checks the shader's text).
constexpr int kFarMinSteps = 4;

// Every texture's unit, as impostor_uniforms.glsl declares it (`layout(binding = N)`).
enum Unit : GLint {
    kDepth = 0,
    kNormal = 1,
    kAlbedo = 2,
    kEnvMap = 3,
    kDepthLinear = 4,
    kNormalLinear = 5,
    kSmoothMask = 6,
    kPyramid = 7,
    kUnion = 8,
    kBounds = 9,
    kOccluder = 10,
    kDepthPages = 11,   // IMPOSTOR_SPARSE: uDepthPages
    kPageTable = 12,    // uPageTable
    kNormalPages = 13,  // IMPOSTOR_SPARSE_MAPS: uNormalPages
    kAlbedoPages = 14,  // uAlbedoPages
    kUnitCount = 15,
};

// libbake::Error Internal naming what differs: a block whose size or a member whose offset is not the
// mirror's, a sampler not at its unit.
void checkContract(GLuint program);

}  // namespace libpreview::contract
