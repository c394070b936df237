#include "render/shader_contract.h"

#include <string>
#include <vector>

namespace libpreview::contract {

namespace {

struct Member {
    const char* name;
    size_t offset;
};

// Every member of a block with its offset in the C++ mirror (arrays by their first element).
const std::vector<Member>& viewMembers() {
    static const std::vector<Member> m = {
        {"uViewProj", offsetof(ViewBlock, view_proj)},       {"uEye", offsetof(ViewBlock, eye)},
        {"uAmbient", offsetof(ViewBlock, ambient)},          {"uViewDir", offsetof(ViewBlock, view_dir)},
        {"uOrtho", offsetof(ViewBlock, ortho)},              {"uLight", offsetof(ViewBlock, light)},
        {"uIor", offsetof(ViewBlock, ior)},                  {"uAbsorption", offsetof(ViewBlock, absorption)},
        {"uMaxBounces", offsetof(ViewBlock, max_bounces)},   {"uLinearSteps", offsetof(ViewBlock, linear_steps)},
        {"uBinarySteps", offsetof(ViewBlock, binary_steps)}, {"uShadowSteps", offsetof(ViewBlock, shadow_steps)},
        {"uFresnel", offsetof(ViewBlock, fresnel)},          {"uHasEnvMap", offsetof(ViewBlock, has_env_map)},
        {"uNormalLod", offsetof(ViewBlock, normal_lod)},     {"uUnionLevel", offsetof(ViewBlock, union_level)},
        {"uUnionSize", offsetof(ViewBlock, union_size)},     {"uCountFetches", offsetof(ViewBlock, count_fetches)},
        {"uLodPixels", offsetof(ViewBlock, lod_pixels)},     {"uFetchBudget", offsetof(ViewBlock, fetch_budget)},
        {"uNearPlane", offsetof(ViewBlock, near_plane)},     {"uOcclusion", offsetof(ViewBlock, occlusion)},
        {"uOccluderFar", offsetof(ViewBlock, occluder_far)}, {"uOccluderFarFirst", offsetof(ViewBlock, occluder_far_first)},
        {"uOccluderLinear", offsetof(ViewBlock, occluder_linear)}};
    return m;
}

const std::vector<Member>& atlasMembers() {
    static const std::vector<Member> m = {
        {"uToUvw", offsetof(AtlasBlock, to_uvw)},           {"uAxisPerm[0]", offsetof(AtlasBlock, axis_perm)},
        {"uAxisW[0]", offsetof(AtlasBlock, axis_w)},        {"uAxisLayers", offsetof(AtlasBlock, axis_layers)},
        {"uAxisBase", offsetof(AtlasBlock, axis_base)},     {"uCenter", offsetof(AtlasBlock, center)},
        {"uRadius", offsetof(AtlasBlock, radius)},          {"uAtlasSize", offsetof(AtlasBlock, atlas_size)},
        {"uHalfSize", offsetof(AtlasBlock, half_size)},     {"uSphereRadius", offsetof(AtlasBlock, sphere_radius)},
        {"uTexel", offsetof(AtlasBlock, texel)},            {"uTileSize", offsetof(AtlasBlock, tile_size)},
        {"uGutter", offsetof(AtlasBlock, gutter)},          {"uGridCols", offsetof(AtlasBlock, grid_cols)},
        {"uLayers", offsetof(AtlasBlock, layers)},          {"uHasNormal", offsetof(AtlasBlock, has_normal)},
        {"uHasAlbedo", offsetof(AtlasBlock, has_albedo)},   {"uPyramidTop", offsetof(AtlasBlock, pyramid_top)},
        {"uHasBounds", offsetof(AtlasBlock, has_bounds)},   {"uHasDop", offsetof(AtlasBlock, has_dop)}};
    return m;
}

void checkBlock(GLuint program, const char* block, GLuint binding, size_t size, const std::vector<Member>& members) {
    const GLuint index = glGetUniformBlockIndex(program, block);
    if (index == GL_INVALID_INDEX) glFail(std::string("the shaders declare no uniform block ") + block);
    GLint data_size = 0, bound = -1;
    glGetActiveUniformBlockiv(program, index, GL_UNIFORM_BLOCK_DATA_SIZE, &data_size);
    glGetActiveUniformBlockiv(program, index, GL_UNIFORM_BLOCK_BINDING, &bound);
    if (size_t(data_size) != size)
        glFail(std::string("uniform block ") + block + " is " + std::to_string(data_size) + " bytes in the shaders, " +
               std::to_string(size) + " in shader_contract.h");
    if (GLuint(bound) != binding)
        glFail(std::string("uniform block ") + block + " is at binding " + std::to_string(bound) + ", the mirror says " +
               std::to_string(binding));
    for (const Member& m : members) {
        GLuint i = GL_INVALID_INDEX;
        glGetUniformIndices(program, 1, &m.name, &i);
        if (i == GL_INVALID_INDEX) glFail(std::string(block) + " has no member " + m.name);
        GLint offset = -1;
        glGetActiveUniformsiv(program, 1, &i, GL_UNIFORM_OFFSET, &offset);
        if (size_t(offset) != m.offset)
            glFail(std::string(block) + "." + m.name + " is at offset " + std::to_string(offset) + " in the shaders, " +
                   std::to_string(m.offset) + " in shader_contract.h");
    }
}

}  // namespace

void checkContract(GLuint program) {
    checkBlock(program, "ImpostorView", kViewBinding, sizeof(ViewBlock), viewMembers());
    checkBlock(program, "ImpostorAtlas", kAtlasBinding, sizeof(AtlasBlock), atlasMembers());
    static const std::pair<const char*, GLint> samplers[] = {
        {"uDepth", kDepth},           {"uNormal", kNormal},   {"uAlbedo", kAlbedo},        {"uEnvMap", kEnvMap},
        {"uDepthLinear", kDepthLinear}, {"uNormalLinear", kNormalLinear}, {"uSmoothMask", kSmoothMask},
        {"uPyramid", kPyramid},       {"uUnion", kUnion}, {"uBounds", kBounds}, {"uOccluder", kOccluder},
        {"uDepthPages", kDepthPages}, {"uPageTable", kPageTable}, {"uNormalPages", kNormalPages},
        {"uAlbedoPages", kAlbedoPages}};
    for (const auto& [name, unit] : samplers) {
        const GLint loc = glGetUniformLocation(program, name);
        if (loc < 0) continue;  // not used by this variant
        GLint bound = -1;
        glGetUniformiv(program, loc, &bound);
        if (bound != unit)
            glFail(std::string(name) + " is at unit " + std::to_string(bound) + " in the shaders, " + std::to_string(unit) +
                   " in shader_contract.h");
    }
}

}  // namespace libpreview::contract
