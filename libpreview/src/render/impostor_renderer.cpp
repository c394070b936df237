#include "libpreview/impostor_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "libbake/atlas.h"
#include "libbake/error.h"
#include "libbake/gpu_bytes.h"
#include "libbake/layer_filters.h"
#include "gl/gl_program.h"
#include "render/atlas_textures.h"
#include "render/instance_culling.h"
#include "render/shader_contract.h"
#include "shaders.h"  // generated: kImpostorVert, kImpostorFrag

namespace libpreview {

namespace {
constexpr int kInstanceFloats = 21;  // per instance: the model matrix, the frame, the clip rectangle (impostor.vert)
}  // namespace

const char* filterName(TextureFilter f) {
    switch (f) {
        case TextureFilter::Nearest:
            return "nearest";
        case TextureFilter::Bilinear:
            return "bilinear";
        case TextureFilter::Smooth:
            return "smooth";
    }
    return "nearest";
}

uint64_t frameBytes(int width, int height) {
    // Attachments RGBA8 + 4 x RGBA32F + depth32F + the fetch counter (R32UI) = 92 B, read back once
    // (92 B), the Frame's buffers (about 90 B) and the picture (4 B) per pixel.
    return uint64_t(width) * uint64_t(height) * 278;
}

const char* marchName(March m) { return m == March::Linear ? "linear" : "hierarchical"; }

double sphereScreenPixels(const libtrace::Camera& cam, const glm::dmat4& model, const glm::dvec3& center, double radius) {
    const double r = radius * glm::length(glm::dvec3(model[0]));  // uniform scale
    if (cam.ortho) return 2.0 * r / cam.ortho_height * cam.height;
    const double d = glm::length(glm::dvec3(model * glm::dvec4(center, 1.0)) - cam.eye);
    if (d <= r) return std::numeric_limits<double>::infinity();  // the eye inside the sphere
    // The sphere's silhouette cone, half-angle asin(r / d), against the vertical field of view.
    return std::tan(std::asin(r / d)) / std::tan(glm::radians(cam.fov_deg) / 2.0) * cam.height;
}

int marchLevel(double texels_per_pixel, double lod_pixels, int pyramid_top) {
    if (!(lod_pixels > 0.0) || !(texels_per_pixel > 0.0)) return 0;
    const double blocks = std::max(texels_per_pixel * lod_pixels, 1.0);
    return std::clamp(int(std::floor(std::log2(blocks))), 0, std::max(0, pyramid_top));
}

bool parseMarch(const std::string& name, March& m) {
    if (name == "auto" || name == "hierarchical") m = March::Hierarchical;
    else if (name == "linear") m = March::Linear;
    else return false;
    return true;
}

TextureFilter defaultFilter(libtrace::ShadingMode mode, int axes) {
    return libbake::defaultReach(mode == libtrace::ShadingMode::Opaque, axes) == libbake::PyramidReach::Own
               ? TextureFilter::Nearest
               : TextureFilter::Smooth;
}

bool parseFilter(const std::string& name, libtrace::ShadingMode mode, TextureFilter& f, int axes) {
    if (name == "auto") f = defaultFilter(mode, axes);
    else if (name == "nearest") f = TextureFilter::Nearest;
    else if (name == "bilinear") f = TextureFilter::Bilinear;
    else if (name == "smooth") f = TextureFilter::Smooth;
    else return false;
    return true;
}

struct ImpostorRenderer::Gl {
    GLuint program = 0, vao = 0, quad = 0, instances = 0;
    GLuint view_block = 0, atlas_block = 0;  // the contract's two uniform buffers (render/shader_contract.h)
    GLuint depth_tex = 0, normal_tex = 0, albedo_tex = 0, env_tex = 0, smooth_mask = 0, linear_sampler = 0;
    GLuint pyramid[3] = {0, 0, 0};  // occupancy pyramids per TextureFilter (what a read reaches), built on first use
    GLuint union_grid[3] = {0, 0, 0};  // multi-axis: their union as 3D grids (libbake::unionGrid), per filter
    int union_level = 99, union_size = 0;
    const libtrace::EnvironmentMap* env_source = nullptr;  // what env_tex holds
    GLuint fbo = 0, color = 0, surface = 0, albedo = 0, flags = 0, path = 0, zbuffer = 0, fetches = 0, fragments = 0;
    GLuint bounds = 0;  // per frame: its box's corners and its occluder ball (RGBA32F, 3 x frames)
    // Sparse depth (libbake/sparse_depth.h): the pool of pages and the table of tiles; `sparse_defines` what
    // every variant then compiles with (IMPOSTOR_SPARSE 1, the whole slices and the pool's side), else empty.
    GLuint depth_pages = 0, page_table = 0, normal_pages = 0, albedo_pages = 0;
    bool sparse_maps = false;  // the normals and albedo paged, every slice's (libbake::sparseMaps)
    GLuint normal_whole = 0;   // with sparse_maps, every layer's normals with their mips: --normal-lod's, made on first use
    bool depth_in_pyramid = false;  // this draw reads the first depth slice from the pyramid (libbake::firstSliceInPyramid)
    GLuint depth_whole = 0;    // with sparse layers, each axis's first slice's four layers (RGBA): --filter bilinear's,
                               // made on first use (depth_tex holds their pairs, which a bilinear read would blend)
    std::string sparse_defines;
    bool sparse_bilinear = false;  // the draw's filter is bilinear (--filter bilinear): the pool's reads are too
    bool normals_whole = false;    // the draw reads normal_whole (--normal-lod above 0 with sparse_maps)
    GLuint occ_fbo = 0, occ_depth = 0, occ_program = 0;  // the occlusion pre-pass: depth only
    int occ_w = 0, occ_h = 0;
    int fb_w = 0, fb_h = 0;
    // cullOrder's instances, kept from frame to frame (a crowd's are tens of megabytes, whose allocation and
    // first touch took most of its time).
    std::vector<CullInstance> cull_scratch;

    ~Gl() {
        const GLuint tex[] = {depth_tex,  normal_tex, albedo_tex, env_tex,       smooth_mask,   color,
                              surface,    albedo,     flags,      path,          zbuffer,       pyramid[0],
                              pyramid[1], pyramid[2], fetches,    union_grid[0], union_grid[1], union_grid[2],
                              fragments,  bounds,     occ_depth,  depth_pages,   page_table,
                              normal_pages, albedo_pages, normal_whole, depth_whole};
        glDeleteTextures(GLsizei(std::size(tex)), tex);
        if (linear_sampler) glDeleteSamplers(1, &linear_sampler);
        if (fbo) glDeleteFramebuffers(1, &fbo);
        if (occ_fbo) glDeleteFramebuffers(1, &occ_fbo);
        if (occ_program) glDeleteProgram(occ_program);
        const GLuint bufs[] = {quad, instances, view_block, atlas_block};
        glDeleteBuffers(GLsizei(std::size(bufs)), bufs);
        if (vao) glDeleteVertexArrays(1, &vao);
        for (const auto& [key, p] : variants) glDeleteProgram(p);
    }

    // The fragment shader is specialised per mode, shadowing and filter (game engines' shader
    // permutations): llvmpipe runs every branch of a uniform `if` under a mask, so a mode's code costs all
    // the others their time. Compiled on first use.
    std::map<int, GLuint> variants;
    // The framebuffer's colour targets: colour, surface, albedo, flags, path (framebuffer(), readBack).
    static constexpr int kColorTargets = 5;
    int oct_normals = 0;  // IMPOSTOR_NORMAL_OCT: 1 BC5 octahedral normals (R, G), 2 ASTC ones (R, A); set before any variant
    // far: IMPOSTOR_FAR, the linear march with farSteps() (RenderOptions::lod_linear_pixels' instances).
    // colour_only: IMPOSTOR_INSTRUMENT 0, the port's variant (one colour output, no fetch report).
    GLuint variant(libtrace::ShadingMode shading, bool shadows, bool smooth, int axes, March march, bool far = false,
                   bool colour_only = false) {
        const int mode = int(shading);
        if (far) march = March::Linear;
        const bool bilinear = !sparse_defines.empty() && sparse_bilinear, whole = sparse_maps && normals_whole;
        const int bits = ((((depth_in_pyramid ? 1 : 0) * 2 + (colour_only ? 1 : 0)) * 2 + (whole ? 1 : 0)) * 2 + (bilinear ? 1 : 0)) * 2 + (far ? 1 : 0);
        const int key = ((bits * 2 + int(march)) * 4 + axes) * 4 * 4 + mode * 4 + (shadows ? 2 : 0) + (smooth ? 1 : 0);
        auto it = variants.find(key);
        if (it != variants.end()) return it->second;
        std::string frag = kImpostorFrag;
        // The CPU's instance culling sizes far instances' balls by this constant, as occluder.vert does.
        if (frag.find("const int kFarMinSteps = " + std::to_string(contract::kFarMinSteps) + ";") == std::string::npos)
            glFail("impostor_uniforms.glsl's kFarMinSteps differs from shader_contract.h's");
        const size_t eol = frag.find('\n');
        frag.insert(eol + 1, std::string("#define IMPOSTOR_INSTRUMENT ") + (colour_only ? "0" : "1") +
                                 "\n#define IMPOSTOR_MODE " + std::to_string(mode) + "\n#define IMPOSTOR_SHADOWS " +
                                 std::to_string(shadows ? 1 : 0) + "\n#define IMPOSTOR_SMOOTH " +
                                 std::to_string(smooth ? 1 : 0) + "\n#define IMPOSTOR_AXES " + std::to_string(axes) +
                                 "\n#define IMPOSTOR_MARCH " + std::to_string(march == March::Hierarchical ? 1 : 0) +
                                 "\n#define IMPOSTOR_FAR " + std::to_string(far ? 1 : 0) +
                                 "\n#define IMPOSTOR_NORMAL_OCT " + std::to_string(oct_normals) + "\n" + sparse_defines +
                                 (bilinear ? "#define IMPOSTOR_SPARSE_BILINEAR 1\n" : "") +
                                 (whole ? "#define IMPOSTOR_NORMALS_WHOLE 1\n" : "") +
                                 (depth_in_pyramid ? "#define IMPOSTOR_DEPTH_IN_PYRAMID 1\n" : ""));
        const GLuint p = linkProgram(kImpostorVert, "impostor.vert", frag.c_str(), "impostor.frag", "impostor shaders");
        contract::checkContract(p);  // the blocks and units against their C++ mirror, once per variant
        variants[key] = p;
        return p;
    }

    // The occlusion pre-pass: every instance's occluder ball's front into the pre-pass's depth, then bound for
    // the impostors (`program`) to read.
    void drawOccluders(GLsizei count) {
        glBindFramebuffer(GL_FRAMEBUFFER, occ_fbo);
        const float one = 1.0f;
        glClearBufferfv(GL_DEPTH, 0, &one);
        glUseProgram(occ_program);
        glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, count);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glActiveTexture(GLenum(GL_TEXTURE0 + contract::kOccluder));
        glBindTexture(GL_TEXTURE_2D, occ_depth);
        glUseProgram(program);
    }

    // The pre-pass's depth as the CPU's instance culling found it, in place of drawing it.
    void uploadOccluders(int w, int h, const std::vector<float>& depth) {
        glActiveTexture(GLenum(GL_TEXTURE0 + contract::kOccluder));
        glBindTexture(GL_TEXTURE_2D, occ_depth);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
    }

    // The occlusion pre-pass's framebuffer: one depth texture, no colour.
    void occluderFramebuffer(int w, int h) {
        if (!occ_program) occ_program = linkProgram(kOccluderVert, "occluder.vert", kOccluderFrag, "occluder.frag", "occluder shaders");
        if (occ_fbo && w == occ_w && h == occ_h) return;
        if (occ_fbo) {
            glDeleteTextures(1, &occ_depth);
            glDeleteFramebuffers(1, &occ_fbo);
        }
        occ_w = w;
        occ_h = h;
        glGenFramebuffers(1, &occ_fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, occ_fbo);
        occ_depth = attachTexture(GL_DEPTH_COMPONENT32F, GL_DEPTH_ATTACHMENT, w, h);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glDrawBuffer(GL_NONE);
        glReadBuffer(GL_NONE);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) glFail("occluder framebuffer incomplete");
    }

    void framebuffer(int w, int h) {
        if (fbo && w == fb_w && h == fb_h) return;
        if (fbo) {
            GLuint tex[] = {color, surface, albedo, flags, path, zbuffer, fetches, fragments};
            glDeleteTextures(GLsizei(std::size(tex)), tex);
            glDeleteFramebuffers(1, &fbo);
        }
        fb_w = w;
        fb_h = h;
        glGenFramebuffers(1, &fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        auto attach = [&](GLuint& tex, GLenum internal, GLenum attachment) { tex = attachTexture(internal, attachment, w, h); };
        attach(color, GL_RGBA8, GL_COLOR_ATTACHMENT0);
        attach(surface, GL_RGBA32F, GL_COLOR_ATTACHMENT1);
        attach(albedo, GL_RGBA32F, GL_COLOR_ATTACHMENT2);
        attach(flags, GL_RGBA32F, GL_COLOR_ATTACHMENT3);
        attach(path, GL_RGBA32F, GL_COLOR_ATTACHMENT4);
        attach(zbuffer, GL_DEPTH_COMPONENT32F, GL_DEPTH_ATTACHMENT);
        static_assert(kColorTargets == int(std::size(kColorAttachments)));
        glDrawBuffers(kColorTargets, kColorAttachments);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            glFail("framebuffer incomplete");
        // The fetch counter: every fragment adds its texture reads (an image, so that rays that miss count).
        glGenTextures(1, &fetches);
        glBindTexture(GL_TEXTURE_2D, fetches);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32UI, w, h);
        // And the fragments that ran there (hit or miss): what the proxy's size costs.
        glGenTextures(1, &fragments);
        glBindTexture(GL_TEXTURE_2D, fragments);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32UI, w, h);
    }
};

bool occlusionApplies(const RenderOptions& o) {
    // A translucent solid hides nothing; with a fetch budget a ray may give up and miss.
    return o.occlusion && o.lighting.mode != libtrace::ShadingMode::Translucent && o.fetch_budget <= 0;
}

ImpostorRenderer::ImpostorRenderer(const std::string& dir, LayerStorage layer_storage)
    : ImpostorRenderer(libbake::readAtlas(dir), layer_storage) {}


ImpostorRenderer::ImpostorRenderer(libbake::Atlas atlas, LayerStorage layer_storage)
    : gl_(std::make_unique<Gl>()), atlas_(std::move(atlas)), layer_storage_(layer_storage) {
    axis_count_ = std::max(1, int(atlas_.bakes.size()));
    const libbake::LayerStack joined = libbake::joinAxes(atlas_, axis_layers_, axis_base_);
    // What the bake stored for the shader (manifest version 3), else computed here as the bake would.
    std::optional<libbake::ShaderData> stored = libbake::readShaderData(atlas_);
    from_files_ = stored.has_value();
    if (!stored) {
        stored.emplace();
        stored->smooth_mask = libbake::smoothMaskTexture(joined);
        stored->bounds = libbake::boundsTexture(atlas_, joined, axis_layers_, axis_base_);
        if (!joined.normal.empty()) stored->normal_mips = libbake::normalMipTexture(joined);
    }
    upload(joined, *stored);
    const TextureFilter filter = defaultFilter(libtrace::ShadingMode::Opaque, axis_count_);
    GLint max3d = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
    if (from_files_ && stored->pyramids.reach == reachOf(filter) && stored->pyramids.union_grid.depth <= max3d)
        uploadPyramid(stored->pyramids, filter);
    else
        uploadPyramid(joined, filter);
}

libbake::PyramidReach ImpostorRenderer::reachOf(TextureFilter filter) {
    return filter == TextureFilter::Nearest  ? libbake::PyramidReach::Own
           : filter == TextureFilter::Smooth ? libbake::PyramidReach::Smooth
                                             : libbake::PyramidReach::Bilinear;
}

// The occupancy pyramids of the filter's reach, computed from the layers (libbake::pyramidTextures).
void ImpostorRenderer::uploadPyramid(const libbake::LayerStack& st, TextureFilter filter) {
    GLint max3d = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
    uploadPyramid(libbake::pyramidTextures(atlas_, st, axis_layers_, axis_base_, reachOf(filter), max3d), filter);
}

// Every bake axis's pyramid in one 2D array texture with its mip levels (slice frame * axes + k: axis k's
// for that frame, RGBA16); several axes: their union as one R8 3D texture with a level per pyramid level
// from the grid's first (the shader reads "marked" as above one half, distances below it).
void ImpostorRenderer::uploadPyramid(const libbake::PyramidTextures& t, TextureFilter filter) {
    GLint max_layers = 0;
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
    if (t.pyramid.layers > max_layers)
        throw libbake::Error(libbake::ErrorCode::TooLarge, atlas_.dir,
                             std::to_string(atlas_.frameCount()) + " frames x " + std::to_string(axis_count_) +
                                 " axes need more texture array slices than this OpenGL has (" +
                                 std::to_string(max_layers) + ")");
    GLuint& tex = gl_->pyramid[int(filter)];
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    uploadLevels(GL_TEXTURE_2D_ARRAY, GL_RGBA16, GL_RGBA, GL_UNSIGNED_SHORT, t.pyramid);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    pyramid_levels_ = int(t.pyramid.levels.size());
    if (!t.union_grid.levels.empty()) {
        GLuint& grid = gl_->union_grid[int(filter)];
        glGenTextures(1, &grid);
        glBindTexture(GL_TEXTURE_3D, grid);
        uploadLevels(GL_TEXTURE_3D, GL_R8, GL_RED, GL_UNSIGNED_BYTE, t.union_grid);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        gl_->union_level = t.union_first_level;
        gl_->union_size = t.union_grid.width;
    }
    if (glGetError() != GL_NO_ERROR) glFail("uploading the occupancy pyramid failed");
}


// The smooth filter's mask, kept on the CPU until a draw filters smoothly (at load where the default draw does).
void ImpostorRenderer::uploadSmoothMaskOnce() {
    if (gl_->smooth_mask) return;
    uploadSmoothMask(gl_->smooth_mask, pending_mask_);
    pending_mask_ = libbake::Ktx2Image{};
}

// Per frame (a row each): its box and its occluder ball (libbake::boundsTexture), widened by the frame's
// 26-DOP (texels 3-7), computed here from the layers: the stored shader data holds the box and the ball only,
// so atlases baked before the DOP get one too.
void ImpostorRenderer::uploadBounds(const libbake::LayerStack& st, const libbake::Ktx2Image& stored) {
    has_bounds_ = !atlas_.frame_bounds.empty() && int(atlas_.frame_bounds.size()) == atlas_.frameCount();
    const float* texels = reinterpret_cast<const float*>(stored.levels.at(0).data());
    for (int f = 0; f < atlas_.frameCount(); ++f) occluders_ += texels[(size_t(f) * 3 + 2) * 4 + 3] > 0.0f;
    bounds_texels_.assign(texels, texels + size_t(atlas_.frameCount()) * 12);
    const libbake::Ktx2Image bounds =
        has_bounds_ ? libbake::withDopSlabs(atlas_, st, axis_layers_, axis_base_, stored) : stored;
    glGenTextures(1, &gl_->bounds);
    glBindTexture(GL_TEXTURE_2D, gl_->bounds);
    uploadLevels(GL_TEXTURE_2D, GL_RGBA32F, GL_RGBA, GL_FLOAT, bounds);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

// Whether the pyramid the default draw reads holds the layers' own 16 bits at level 0: one built here, or one
// the bake stored since it rounds so (its manifest's bytes.gpu_maps.whole_depth_layers 0: earlier ones rounded
// a layer down by one where its float product fell below the integer).
bool ImpostorRenderer::exactPyramid() const {
    if (!from_files_) return true;
    const nlohmann::json& d = atlas_.document;
    if (!d.contains("bytes") || !d["bytes"].is_object() || !d["bytes"].contains("gpu_maps") || !d["bytes"]["gpu_maps"].is_object())
        return false;
    const nlohmann::json& maps = d["bytes"]["gpu_maps"];
    return maps.contains("whole_depth_layers") && maps["whole_depth_layers"] == 0;
}

void ImpostorRenderer::upload(const libbake::LayerStack& st, const libbake::ShaderData& data) {
    Gl& g = *gl_;
    g.oct_normals = !atlas_.normal_blocks ? 0 : atlas_.normal_blocks == uint32_t(libbake::VkFormat::ASTC_4x4_UNORM_BLOCK) ? 2 : 1;
    has_normal_ = !st.normal.empty();
    has_albedo_ = !st.albedo.empty();
    joined_layers_ = st.layers;
    const bool block_maps = atlas_.normal_blocks || atlas_.albedo_blocks;
    const libbake::SparseDepth sparse =
        libbake::sparseDepth(st, axis_count_, axis_base_, block_maps ? libbake::kBlockPage : libbake::kSparsePage);
    // Paged where some axis has sparse slices; the maps with them where libbake::pagedMaps decides so (as the
    // bake decided the manifest's sparse_maps), block pools built (and allocated) only where the GL holds them.
    GLint max_layers = 0;
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
    const bool pool_fits = sparse.map_pool.layers * libbake::kMapPageLayers <= max_layers;
    std::optional<libbake::PagedMaps> paged;
    if (layer_storage_ == LayerStorage::Sparse && (!block_maps || pool_fits)) paged = libbake::pagedMaps(atlas_, st, sparse, axis_base_);
    std::optional<libbake::SparseMaps> maps;
    std::optional<libbake::BlockPools> block_pools;
    if (paged) {
        maps = paged->values;
        block_pools = std::move(paged->blocks);
    }
    if (layer_storage_ == LayerStorage::Sparse && sparse.sparse > 0) {
        if (sparse.pool.layers > max_layers || sparse.tableLayers(maps.has_value()) > max_layers || (maps && !pool_fits))
            throw libbake::Error(libbake::ErrorCode::TooLarge, atlas_.dir,
                                 std::to_string(sparse.pages) + " depth pages and " + std::to_string(sparse.map_pages) +
                                     " map pages need more texture array slices than this OpenGL has (" +
                                     std::to_string(max_layers) + ")");
        whole_pairs_ = sparse.pairs;
        first_in_pyramid_ = exactPyramid() && libbake::firstSliceInPyramid(axis_count_, st.layers, atlas_.depth_format, sparse.pairs);
        uploadSparseDepth(first_in_pyramid_ ? nullptr : &g.depth_tex, g.depth_pages, g.page_table, st, sparse,
                          atlas_.depth_format, maps.has_value());
        g.sparse_maps = maps.has_value();
        g.sparse_defines = sparseDefines(sparse, g.sparse_maps);
        sparse_layers_ = true;
        sparse_maps_ = g.sparse_maps;
    } else {
        // At most four layers per axis: no depth texture where the pyramid holds the one slice (uploaded on the
        // first draw that reads it otherwise: uploadFirstSlice).
        first_in_pyramid_ = layer_storage_ == LayerStorage::Sparse && exactPyramid() &&
                            libbake::firstSliceInPyramid(axis_count_, st.layers, atlas_.depth_format, false);
        if (!first_in_pyramid_) uploadDepth(g.depth_tex, st, atlas_.depth_format);
    }
    g.depth_in_pyramid = first_in_pyramid_;
    g.program = g.variant(libtrace::ShadingMode::Opaque, false, false, axis_count_,
                          March::Hierarchical);  // a broken shader fails here
    // The mask only where the default draw reads it (libbake::gpuBytes counts it so); else on first use.
    pending_mask_ = data.smooth_mask;
    if (defaultFilter(libtrace::ShadingMode::Opaque, axis_count_) == TextureFilter::Smooth) uploadSmoothMaskOnce();
    linearSampler(g.linear_sampler);
    uploadLayerMaps(st, data, sparse, maps, block_pools);
    uploadBounds(st, data.bounds);

    const float corners[] = {-1, -1, 1, -1, -1, 1, 1, 1};
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &g.quad);
    glBindBuffer(GL_ARRAY_BUFFER, g.quad);
    glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glGenBuffers(1, &g.instances);
    glBindBuffer(GL_ARRAY_BUFFER, g.instances);
    // Per instance (kInstanceFloats): the model matrix (locations 1-4), the frame (location 5) and the clip
    // rectangle (location 7).
    for (int c = 0; c < 6; ++c) {
        const GLuint location = GLuint(c < 5 ? 1 + c : 7);
        glEnableVertexAttribArray(location);
        glVertexAttribPointer(location, c == 4 ? 1 : 4, GL_FLOAT, GL_FALSE, sizeof(float) * kInstanceFloats,
                              reinterpret_cast<void*>(sizeof(float) * (c < 5 ? 4 * size_t(c) : 17)));
        glVertexAttribDivisor(location, 1);
    }
    if (glGetError() != GL_NO_ERROR) glFail("setting up textures and buffers failed");
}

// The GL's compressed formats of the block maps.
unsigned ImpostorRenderer::normalBlockFormat() const {
    return gl_->oct_normals == 2 ? GL_COMPRESSED_RGBA_ASTC_4x4_KHR : GL_COMPRESSED_RG_RGTC2;
}
unsigned ImpostorRenderer::albedoBlockFormat() const {
    return atlas_.albedo_blocks == uint32_t(libbake::VkFormat::BC3_SRGB_BLOCK)        ? GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT5_EXT
         : atlas_.albedo_blocks == uint32_t(libbake::VkFormat::ASTC_4x4_SRGB_BLOCK) ? GL_COMPRESSED_SRGB8_ALPHA8_ASTC_4x4_KHR
                                                                                    : GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT1_EXT;
}

void ImpostorRenderer::uploadLayerMaps(const libbake::LayerStack& st, const libbake::ShaderData& data,
                                       const libbake::SparseDepth& sparse, const std::optional<libbake::SparseMaps>& maps,
                                       const std::optional<libbake::BlockPools>& block_pools) {
    Gl& g = *gl_;
    // Block maps (--textures bc, astc): every axis's blocks at its base layer, as the files hold them; paged
    // (block_pools), their pages' blocks as libbake::blockMapPools copied them.
    auto blocks = [&](const char* map) { return libbake::readBlockMaps(atlas_, map); };
    const libbake::SparsePool& pool = sparse.map_pool;
    if (has_normal_ && atlas_.normal_blocks && block_pools) {  // pages only; --normal-lod's mips whole on first use
        makeCompressedArray(g.normal_pages, normalBlockFormat(), pool.side, pool.side, pool.layers * libbake::kMapPageLayers, block_pools->normal);
        normal_levels_ = 1 + libbake::normalMipCount(atlas_.width, atlas_.height);
    } else if (has_normal_ && atlas_.normal_blocks)
        normal_levels_ = uploadBlockArray(g.normal_tex, normalBlockFormat(), st.layers, blocks("normal"), axis_base_);
    else if (has_normal_ && maps) {  // pages only; --normal-lod's mips are uploaded whole on first use (render)
        uploadSparseLayers(g.normal_pages, GL_RGB10_A2, GL_UNSIGNED_INT_2_10_10_10_REV, st, sparse,
                           [&](size_t i) { return libbake::previewNormalTexel(st, i); }, maps->normal_empty);
        normal_levels_ = 1 + int(data.normal_mips.levels.size());
    } else if (has_normal_)
        normal_levels_ = uploadNormals(g.normal_tex, st, data.normal_mips);
    if (has_albedo_ && atlas_.albedo_blocks && block_pools)
        makeCompressedArray(g.albedo_pages, albedoBlockFormat(), pool.side, pool.side, pool.layers * libbake::kMapPageLayers, block_pools->albedo);
    else if (has_albedo_ && atlas_.albedo_blocks)
        uploadBlockArray(g.albedo_tex, albedoBlockFormat(), st.layers, blocks("albedo"), axis_base_);
    else if (has_albedo_ && maps)
        uploadSparseLayers(g.albedo_pages, GL_SRGB8_ALPHA8, GL_UNSIGNED_BYTE, st, sparse, [&](size_t i) { return st.albedo[i]; },
                           maps->albedo_empty);
    else if (has_albedo_)  // packed exactly as GL_SRGB8_ALPHA8 stores texels: sRGB RGB, linear A
        makeArray(g.albedo_tex, GL_SRGB8_ALPHA8, st.width, st.height, st.layers, GL_RGBA, GL_UNSIGNED_BYTE,
                  st.albedo.data());
    if (glGetError() != GL_NO_ERROR)
        glFail("uploading the layer maps failed (block-compressed maps need S3TC and RGTC, ASTC ones "
               "KHR_texture_compression_astc_ldr)");
}

ImpostorRenderer::~ImpostorRenderer() = default;

uint64_t ImpostorRenderer::gpuBytes() const {
    const Gl& g = *gl_;
    uint64_t total = 0;
    auto add = [&](GLenum target, GLuint tex) {
        if (!tex) return;
        glBindTexture(target, tex);
        for (GLint level = 0;; ++level) {
            GLint w = 0, h = 0, d = 0, format = 0;
            glGetTexLevelParameteriv(target, level, GL_TEXTURE_WIDTH, &w);
            if (w <= 0) break;
            glGetTexLevelParameteriv(target, level, GL_TEXTURE_HEIGHT, &h);
            glGetTexLevelParameteriv(target, level, GL_TEXTURE_DEPTH, &d);
            glGetTexLevelParameteriv(target, level, GL_TEXTURE_INTERNAL_FORMAT, &format);
            uint64_t texel = 0;
            if (format == GL_COMPRESSED_RG_RGTC2 || format == GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT1_EXT ||
                format == GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT5_EXT || format == GL_COMPRESSED_RGBA_ASTC_4x4_KHR ||
                format == GL_COMPRESSED_SRGB8_ALPHA8_ASTC_4x4_KHR) {  // block maps: the GL's own size of the level
                GLint n = 0;
                glGetTexLevelParameteriv(target, level, GL_TEXTURE_COMPRESSED_IMAGE_SIZE, &n);
                total += uint64_t(n);
                continue;
            }
            switch (format) {
                case GL_RGBA32F: texel = 16; break;
                case GL_RGBA16:
                case GL_RGBA16F:
                case GL_RG32F:
                case GL_RG32UI: texel = 8; break;
                case GL_RG16:
                case GL_SRGB8_ALPHA8:
                case GL_R32UI:
                case GL_RGB10_A2: texel = 4; break;
                case GL_R16UI: texel = 2; break;
                case GL_R8: texel = 1; break;
                default: glFail("gpuBytes: a texture format it does not know (" + std::to_string(format) + ")");
            }
            total += uint64_t(w) * uint64_t(h) * uint64_t(std::max(d, 1)) * texel;
        }
    };
    add(GL_TEXTURE_2D_ARRAY, g.depth_tex);
    add(GL_TEXTURE_2D_ARRAY, g.depth_pages);
    add(GL_TEXTURE_2D_ARRAY, g.page_table);
    add(GL_TEXTURE_2D_ARRAY, g.normal_pages);
    add(GL_TEXTURE_2D_ARRAY, g.albedo_pages);
    add(GL_TEXTURE_2D_ARRAY, g.normal_whole);
    add(GL_TEXTURE_2D_ARRAY, g.depth_whole);
    add(GL_TEXTURE_2D_ARRAY, g.normal_tex);
    add(GL_TEXTURE_2D_ARRAY, g.albedo_tex);
    add(GL_TEXTURE_2D, g.smooth_mask);
    add(GL_TEXTURE_2D, g.bounds);
    for (int f = 0; f < 3; ++f) {
        add(GL_TEXTURE_2D_ARRAY, g.pyramid[f]);
        add(GL_TEXTURE_3D, g.union_grid[f]);
    }
    return total;
}

namespace {

// A uniform buffer of `bytes`, made on first use, filled and bound at its binding point.
void fillBlock(GLuint& buffer, GLuint binding, const void* data, size_t bytes) {
    if (!buffer) {
        glGenBuffers(1, &buffer);
        glBindBuffer(GL_UNIFORM_BUFFER, buffer);
        glBufferData(GL_UNIFORM_BUFFER, GLsizeiptr(bytes), nullptr, GL_DYNAMIC_DRAW);
    }
    glBindBuffer(GL_UNIFORM_BUFFER, buffer);
    glBufferSubData(GL_UNIFORM_BUFFER, 0, GLsizeiptr(bytes), data);
    glBindBufferBase(GL_UNIFORM_BUFFER, binding, buffer);
}

}  // namespace

void ImpostorRenderer::setUniforms(const libtrace::Camera& cam, const RenderOptions& o, bool occlude, int far_first) {
    const libbake::Atlas& a = atlas_;
    const libtrace::Lighting& li = o.lighting;
    glm::dvec3 right, up, forward;
    cam.basis(right, up, forward);
    contract::ViewBlock v{};
    // Camera-relative: the eye at the origin (every instance's transform has the eye subtracted in double
    // on the CPU, see render()), so an asset a million units out draws as one at the origin does.
    v.view_proj = glm::mat4(cam.projection() * cam.view() * glm::translate(glm::dmat4(1.0), cam.eye));
    v.eye = glm::vec3(0.0f);
    v.ambient = li.ambient;
    v.view_dir = glm::vec3(forward);
    v.ortho = cam.ortho;
    v.light = glm::normalize(li.light_dir);
    v.ior = li.ior;
    v.absorption = li.absorption;
    v.max_bounces = std::clamp(li.max_bounces, 1, 64);
    v.linear_steps = std::max(1, o.linear_steps);
    v.binary_steps = std::max(0, o.binary_steps);
    v.shadow_steps = std::max(1, o.shadow_steps);
    v.fresnel = li.fresnel;
    v.has_env_map = li.environment_map != nullptr;
    v.normal_lod = std::clamp(o.normal_lod, 0.0f, float(std::max(0, normal_levels_ - 1)));
    v.union_level = gl_->union_grid[int(o.filter)] ? gl_->union_level : 99;
    v.union_size = gl_->union_size;
    v.count_fetches = o.count_fetches;
    // Open pieces are 1-texel shells (open_shell_triangles): a block tested as one segment passes between
    // them, so their view rays walk to voxels (measured on the Utah teapot at 32 px: depth p95 1.08 R with
    // lod_pixels 0.5, 0.013 R without).
    v.lod_pixels = atlas_.open_shell_triangles > 0 && !o.lod_on_shells ? 0.0f : std::max(0.0f, o.lod_pixels);
    v.fetch_budget = std::max(0, o.fetch_budget);
    v.near_plane = float(cam.near_plane);
    v.occlusion = occlude;
    v.occluder_far = float(cam.far_plane);
    v.occluder_far_first = far_first;
    v.occluder_linear = o.march == March::Linear;
    fillBlock(gl_->view_block, contract::kViewBinding, &v, sizeof v);

    contract::AtlasBlock t{};
    glm::mat3 to_uvw(0.0f);
    for (int k = 0; k < 3; ++k) to_uvw[a.primary().axes[k]][k] = 1.0f;
    t.to_uvw = contract::Mat3(to_uvw);
    // Every bake axis: its layers, where they start in the arrays, the map from the primary axis's (u, v,
    // w) to its own, and its w direction in object space.
    for (size_t k = 0; k < 3; ++k) {
        glm::mat3 perm(1.0f);
        glm::vec3 w_dir(0.0f);
        if (k < a.bakes.size()) {
            glm::mat3 to_k(0.0f);
            for (int c = 0; c < 3; ++c) to_k[a.bakes[k].axes[c]][c] = 1.0f;
            perm = to_k * glm::transpose(to_uvw);
            w_dir[a.bakes[k].axes.z] = 1.0f;
        }
        t.axis_perm[k] = contract::Mat3(perm);
        t.axis_w[k] = glm::vec4(w_dir, 0.0f);
    }
    t.axis_layers = glm::ivec4(axis_layers_, 0);
    t.axis_base = glm::ivec4(axis_base_, 0);
    t.center = glm::vec3(0.0f);  // folded into each instance's transform
    t.radius = float(a.radius);
    t.atlas_size = glm::vec2(float(a.width), float(a.height));
    t.half_size = float(a.half_size);
    t.sphere_radius = float(a.radius / (2.0 * a.half_size)) * 1.0001f;
    t.texel = 1.0f / float(a.resolution);
    t.tile_size = float(a.resolution);
    t.gutter = float(a.layout.gutter);
    t.grid_cols = a.layout.cols;
    t.layers = a.primary().layers;
    t.has_normal = has_normal_;
    t.has_albedo = has_albedo_;
    t.pyramid_top = pyramid_levels_ - 1;
    t.has_bounds = has_bounds_ && o.proxy == Proxy::Box;
    t.has_dop = t.has_bounds && o.dop_clip;
    fillBlock(gl_->atlas_block, contract::kAtlasBinding, &t, sizeof t);
}

// The environment image: uploaded once per map (RGB32F, u repeats, v clamps, bilinear).
void ImpostorRenderer::uploadEnvironment(const libtrace::EnvironmentMap* env) {
    Gl& g = *gl_;
    if (!env || env == g.env_source) return;
    if (!g.env_tex) glGenTextures(1, &g.env_tex);
    glBindTexture(GL_TEXTURE_2D, g.env_tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, env->width, env->height, 0, GL_RGB, GL_FLOAT, env->texels.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    g.env_source = env;
    if (glGetError() != GL_NO_ERROR)
        glFail("the environment image (" + std::to_string(env->width) + " x " + std::to_string(env->height) +
               ") does not fit this OpenGL");
}

void ImpostorRenderer::bindTextures(const RenderOptions& o) {
    Gl& g = *gl_;
    auto bind = [](contract::Unit unit, GLenum target, GLuint tex) {
        glActiveTexture(GLenum(GL_TEXTURE0 + unit));
        glBindTexture(target, tex);
    };
    const bool bilinear = o.filter == TextureFilter::Bilinear;
    const GLenum filter = bilinear ? GL_LINEAR : GL_NEAREST;
    const GLuint normals = g.normals_whole ? g.normal_whole : g.normal_tex;
    const GLuint depth = bilinear && g.depth_whole ? g.depth_whole : g.depth_tex;
    const std::pair<contract::Unit, GLuint> layers[] = {
        {contract::kDepth, depth}, {contract::kNormal, normals}, {contract::kAlbedo, g.albedo_tex}};
    for (const auto& [unit, tex] : layers) {
        bind(unit, GL_TEXTURE_2D_ARRAY, tex);
        if (!tex) continue;
        // The normals' mip levels are read only through --normal-lod (textureLod with that level).
        const bool mips = unit == contract::kNormal;
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER,
                        mips ? (bilinear ? GL_LINEAR_MIPMAP_NEAREST : GL_NEAREST_MIPMAP_NEAREST) : filter);
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, filter);
    }
    const libtrace::EnvironmentMap* env = o.lighting.environment_map.get();
    uploadEnvironment(env);
    bind(contract::kEnvMap, GL_TEXTURE_2D, env ? g.env_tex : 0);
    // The smooth filter: the same depth and normal textures through a bilinear sampler, and the mask.
    bind(contract::kDepthLinear, GL_TEXTURE_2D_ARRAY, depth);
    glBindSampler(contract::kDepthLinear, g.linear_sampler);
    bind(contract::kNormalLinear, GL_TEXTURE_2D_ARRAY, normals);
    glBindSampler(contract::kNormalLinear, g.linear_sampler);
    bind(contract::kSmoothMask, GL_TEXTURE_2D, g.smooth_mask);
    // Sparse layers: each pool through the bilinear sampler (a nearest read at a texel's centre: poolRead), the table.
    for (const auto& [unit, tex] : {std::pair<contract::Unit, GLuint>{contract::kDepthPages, g.depth_pages},
                                    {contract::kNormalPages, g.normal_pages}, {contract::kAlbedoPages, g.albedo_pages}}) {
        bind(unit, GL_TEXTURE_2D_ARRAY, tex);
        glBindSampler(GLuint(unit), tex ? g.linear_sampler : 0);
    }
    bind(contract::kPageTable, GL_TEXTURE_2D_ARRAY, g.page_table);
    bind(contract::kPyramid, GL_TEXTURE_2D_ARRAY, g.pyramid[int(o.filter)]);
    bind(contract::kUnion, GL_TEXTURE_3D, g.union_grid[int(o.filter)]);
    glBindImageTexture(contract::kFetchImageUnit, g.fetches, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
    glBindImageTexture(contract::kFragmentImageUnit, g.fragments, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
    bind(contract::kBounds, GL_TEXTURE_2D, g.bounds);
    bind(contract::kOccluder, GL_TEXTURE_2D, 0);  // bound to the pre-pass's depth when it runs
}

void ImpostorRenderer::uploadWholeNormals() {
    Gl& g = *gl_;
    if (g.normal_whole) return;
    // --normal-lod reads the mip levels of every layer, which the pages do not have: the whole normal
    // texture, read from the atlas again (once, on the first such draw).
    if (atlas_.normal_blocks) {
        uploadBlockArray(g.normal_whole, normalBlockFormat(), joined_layers_, libbake::readBlockMaps(atlas_, "normal"), axis_base_);
        return;
    }
    glm::ivec3 layers, base;
    const libbake::LayerStack joined = libbake::joinAxes(atlas_, layers, base);
    std::optional<libbake::ShaderData> stored = libbake::readShaderData(atlas_);
    uploadNormals(g.normal_whole, joined, stored ? stored->normal_mips : libbake::normalMipTexture(joined));
}

void ImpostorRenderer::uploadFirstSlice() {
    Gl& g = *gl_;
    if (g.depth_tex) return;
    // The first slice the pyramid stands in for at load (libbake::firstSliceInPyramid), for a draw that reads
    // it through another filter: read from the atlas again (once, on the first such draw), as upload() would
    // have stored it, the pair with pairs.
    glm::ivec3 layers, base;
    uploadWholeSlices(g.depth_tex, libbake::joinAxes(atlas_, layers, base), atlas_.depth_format, {0}, whole_pairs_);
}

void ImpostorRenderer::uploadWholeFirstSlices() {
    Gl& g = *gl_;
    if (g.depth_whole) return;
    // --filter bilinear blends the whole pairs' marks with their neighbours: each axis's first slice with its
    // four layers, read from the atlas again (once, on the first such draw).
    glm::ivec3 layers, base;
    const libbake::LayerStack joined = libbake::joinAxes(atlas_, layers, base);
    std::vector<int> first;
    for (int k = 0; k < axis_count_; ++k) first.push_back(axis_base_[k] / 4);
    uploadDepthSlices(g.depth_whole, joined, atlas_.depth_format, first);
}

// Leaves out of `order` (near_count of them first, drawn by the walk; the rest by the far variant) the instances
// cullInstances finds off screen, or (with `occlude`, the pre-pass drawn) hidden behind nearer ones' occluder
// balls, each ball sized as occluder.vert sizes it.
void ImpostorRenderer::cullOrder(const libtrace::Camera& cam, const RenderOptions& o, bool occlude,
                                 std::vector<const Instance*>& order, size_t& near_count, size_t& off_screen,
                                 size_t& hidden, std::vector<glm::vec4>* clip, std::vector<float>* occluder) const {
    std::vector<CullInstance>& in = gl_->cull_scratch;
    in.resize(order.size());
    // In parallel: each instance's own (the walk over them below is in order).
    tbb::parallel_for(tbb::blocked_range<size_t>(0, order.size(), 4096), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i < range.end(); ++i) {
        const glm::dmat4& m = order[i]->model;
        const int f = std::clamp(order[i]->frame, 0, atlas_.frameCount() - 1);
        const float* t = &bounds_texels_[size_t(f) * 12];
        const double scale = glm::length(glm::dvec3(m[0]));
        CullInstance& c = in[i];
        c.centre = glm::dvec3(m * glm::dvec4(atlas_.center, 1.0));
        c.radius = double(float(atlas_.radius)) * scale * 1.02;
        c.ball = glm::dvec3(m * glm::dvec4(atlas_.center + glm::dvec3(t[8], t[9], t[10]), 1.0));
        double r = double(t[11]) * scale;
        const double steps = i >= near_count ? double(contract::kFarMinSteps) : o.march == March::Linear ? double(std::max(1, o.linear_steps)) : 0.0;
        if (steps > 0.0) {
            const double inside = double(t[3]) * scale, half_step = double(float(atlas_.radius)) * scale / steps;
            r = std::min(r, std::sqrt(std::max(inside * inside - half_step * half_step, 0.0)));
        }
        c.ball_radius = occlude ? r : 0.0;  // no pre-pass: no balls, so only what cannot show is left out
        // Where it can show: its sphere (clipToSphere's, widened) and, where the shader clips to it, its frame's
        // box (widened by a thousandth of the radius), the box's texels being object space less the centre.
        c.hit_radius = atlas_.radius * scale * 1.001;
        c.has_box = false;
        if (has_bounds_ && o.proxy == Proxy::Box) {
            const glm::dvec3 lo(t[0], t[1], t[2]), hi(t[4], t[5], t[6]);
            c.has_box = true;
            c.box_centre = glm::dvec3(m * glm::dvec4(atlas_.center + 0.5 * (lo + hi), 1.0));
            for (int k = 0; k < 3; ++k) {
                glm::dvec3 e(0.0);
                e[k] = 0.5 * std::abs(hi[k] - lo[k]) + 1e-3 * atlas_.radius;
                c.box_axes[k] = glm::dmat3(m) * e;
            }
        }
    }
    });
    CullCounts counts;
    std::vector<float> bounds;
    const std::vector<uint8_t> keep = cullInstances(cam, in, &counts, clip, 0, occlude && occluder ? &bounds : nullptr);
    if (occlude && occluder) {
        // Rows from the bottom, as the GL's; depths over the far plane, rounded up, the clear value 1 where none.
        const int w = cam.width, h = cam.height;
        occluder->resize(bounds.size());
        const double far = cam.far_plane;
        tbb::parallel_for(0, h, [&](int y) {
            const float* from = &bounds[size_t(h - 1 - y) * size_t(w)];
            float* to = &(*occluder)[size_t(y) * size_t(w)];
            for (int x = 0; x < w; ++x)
                to[x] = from[x] >= far ? 1.0f : std::min(std::nextafter(float(double(from[x]) / far), 2.0f), 1.0f);
        });
    }
    off_screen = counts.off_screen;
    hidden = counts.hidden;
    size_t out = 0, near = 0;
    for (size_t i = 0; i < order.size(); ++i)
        if (keep[i]) {
            if (clip) (*clip)[out] = (*clip)[i];
            order[out++] = order[i];
            near += i < near_count;
        }
    order.resize(out);
    if (clip) clip->resize(out);
    near_count = near;
}

// What render() draws, in order: front to back (nearer impostors fill the depth buffer first); with
// lod_linear_pixels the small ones (far away) after the others, each group front to back, drawn by the far
// variant; less what instance culling leaves out.
ImpostorRenderer::DrawPlan ImpostorRenderer::planDraw(const libtrace::Camera& cam, const std::vector<Instance>& instances,
                                                      const RenderOptions& o, bool occluder_depth) const {
    DrawPlan plan;
    plan.order = frontToBack(instances, atlas_.center, cam);
    plan.near_count = plan.order.size();
    // Not for open pieces' shells, which the linear steps pass between (the teapot at 16 px: IoU 0.79,
    // 0.96 walking to voxels).
    if (o.march == March::Hierarchical && o.lod_linear_pixels > 0.0f &&
        (atlas_.open_shell_triangles == 0 || o.lod_on_shells)) {
        auto near = std::stable_partition(plan.order.begin(), plan.order.end(), [&](const Instance* in) {
            return !(sphereScreenPixels(cam, in->model, atlas_.center, atlas_.radius) <= o.lod_linear_pixels);
        });
        plan.near_count = size_t(near - plan.order.begin());
    }
    // Occlusion culling (occlusionApplies), where some frame has an occluder and more than one instance is drawn.
    plan.occlude = occlusionApplies(o) && occluders_ > 0 && plan.order.size() > 1;
    plan.instances = plan.order.size();
    if (o.instance_culling && plan.order.size() > 1) {
        const auto c0 = std::chrono::steady_clock::now();
        cullOrder(cam, o, plan.occlude, plan.order, plan.near_count, plan.culled_off_screen, plan.culled_hidden,
                  o.quad_clip ? &plan.clip : nullptr, occluder_depth ? &plan.occluder : nullptr);
        plan.cull_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    }
    return plan;
}

std::vector<Instance> ImpostorRenderer::drawnInstances(const libtrace::Camera& cam, const std::vector<Instance>& instances,
                                                       const RenderOptions& o, PreviewFrame* counts) const {
    RenderOptions leave_out = o;
    leave_out.quad_clip = false;  // which instances are drawn, not how
    const DrawPlan plan = planDraw(cam, instances, leave_out);
    std::vector<Instance> out;
    out.reserve(plan.order.size());
    for (const Instance* in : plan.order) out.push_back(*in);
    if (counts) {
        counts->cull_seconds = plan.cull_seconds;
        counts->instances = plan.instances;
        counts->culled_off_screen = plan.culled_off_screen;
        counts->culled_hidden = plan.culled_hidden;
    }
    return out;
}

// What this draw's filter and options read beyond what the load uploaded, made on first use (the smooth mask,
// the filter's pyramid, the whole normals, the first slices' four layers or the slice the pyramid stands in
// for), and the variant's switches that follow from them.
void ImpostorRenderer::prepareTextures(const RenderOptions& o) {
    Gl& g = *gl_;
    if (o.filter == TextureFilter::Smooth) uploadSmoothMaskOnce();
    if (o.march == March::Hierarchical && !g.pyramid[int(o.filter)]) {
        glm::ivec3 layers, base;  // this filter's pyramid, built on first use (the default's at load)
        uploadPyramid(libbake::joinAxes(atlas_, layers, base), o.filter);
    }
    g.sparse_bilinear = o.filter == TextureFilter::Bilinear;
    g.normals_whole = g.sparse_maps && has_normal_ && o.normal_lod > 0.0f;
    if (g.normals_whole) uploadWholeNormals();
    if (g.sparse_bilinear && whole_pairs_) uploadWholeFirstSlices();
    g.depth_in_pyramid = first_in_pyramid_ && o.filter == TextureFilter::Nearest;
    if (first_in_pyramid_ && !g.depth_in_pyramid && !(g.sparse_bilinear && whole_pairs_)) uploadFirstSlice();
}

PreviewFrame ImpostorRenderer::render(const libtrace::Camera& cam, const std::vector<Instance>& instances,
                                      const RenderOptions& o) {
    Gl& g = *gl_;
    const int w = cam.width, h = cam.height;
    g.framebuffer(w, h);
    beginFrame(g.fbo, w, h, Gl::kColorTargets);

    const DrawPlan plan = planDraw(cam, instances, o, true);
    const std::vector<const Instance*>& order = plan.order;
    const size_t near_count = plan.near_count;
    const bool occlude = plan.occlude;
    std::vector<float> models;
    models.reserve(order.size() * kInstanceFloats);
    for (size_t i = 0; i < order.size(); ++i) {
        const Instance* in = order[i];
        // Object space relative to the atlas's centre, world space relative to the eye: both offsets are
        // taken out here in double, so the floats the shader sees stay small.
        const glm::mat4 m(glm::translate(glm::dmat4(1.0), -cam.eye) * in->model * glm::translate(glm::dmat4(1.0), atlas_.center));
        models.insert(models.end(), glm::value_ptr(m), glm::value_ptr(m) + 16);
        models.push_back(float(std::clamp(in->frame, 0, atlas_.frameCount() - 1)));
        const glm::vec4 r = plan.clip.empty() ? glm::vec4(-kNoClip, -kNoClip, kNoClip, kNoClip) : plan.clip[i];
        models.insert(models.end(), {r.x, r.y, r.z, r.w});
    }
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.instances);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(models.size() * sizeof(float)), models.data(), GL_STREAM_DRAW);

    const libtrace::Lighting& li = o.lighting;
    prepareTextures(o);
    if (o.count_fetches) {
        const GLuint zero_u = 0;
        glClearTexImage(g.fetches, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero_u);
        glClearTexImage(g.fragments, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero_u);
    }
    if (occlude) {
        g.occluderFramebuffer(w, h);
        glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    }
    if (o.colour_only && o.count_fetches) throw std::invalid_argument("colour_only draws no fetch counts");
    g.program = g.variant(li.mode, li.shadows, o.filter == TextureFilter::Smooth, axis_count_, o.march, false, o.colour_only);
    glUseProgram(g.program);
    setUniforms(cam, o, occlude, int(near_count));
    bindTextures(o);
    if (o.colour_only) beginColourOnly();
    const auto t0 = std::chrono::steady_clock::now();
    GpuTimer timer;
    if (occlude && !order.empty() && !plan.occluder.empty()) g.uploadOccluders(w, h, plan.occluder);
    else if (occlude && !order.empty()) g.drawOccluders(GLsizei(order.size()));
    for (int k = 0; k < 4; ++k) glEnable(GLenum(GL_CLIP_DISTANCE0 + k));
    if (near_count > 0) glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(near_count));
    if (near_count < order.size()) {
        glUseProgram(g.variant(li.mode, li.shadows, o.filter == TextureFilter::Smooth, axis_count_, o.march, true,
                               o.colour_only));
        glDrawArraysInstancedBaseInstance(GL_TRIANGLE_STRIP, 0, 4, GLsizei(order.size() - near_count),
                                          GLuint(near_count));
    }
    for (int k = 0; k < 4; ++k) glDisable(GLenum(GL_CLIP_DISTANCE0 + k));
    if (o.count_fetches) glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    const double gpu_seconds = timer.stop();
    glFinish();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.colour_only) endColourOnly(Gl::kColorTargets);
    if (GLenum e = glGetError(); e != GL_NO_ERROR) glFail("draw failed (error " + std::to_string(e) + ")");
    PreviewFrame out = readBack(cam, o);
    out.seconds = seconds + plan.cull_seconds;
    out.gpu_seconds = gpu_seconds + plan.cull_seconds;
    out.cull_seconds = plan.cull_seconds;
    out.instances = plan.instances;
    out.culled_off_screen = plan.culled_off_screen;
    out.culled_hidden = plan.culled_hidden;
    return out;
}

// Reads the attachments back, flipping rows (GL's row 0 is the bottom), into the reference's buffers.
PreviewFrame ImpostorRenderer::readBack(const libtrace::Camera& cam, const RenderOptions& o) {
    const int w = cam.width, h = cam.height;
    const libtrace::Lighting& li = o.lighting;
    const size_t n = size_t(w) * size_t(h);
    std::vector<uint8_t> rgba(n * 4);
    std::vector<float> surface(n * 4), albedo(n * 4), path(n * 4), depth(n), flags(n * 4);
    auto read = [&](GLenum attachment, GLenum type, void* data) {
        glReadBuffer(attachment);
        glReadPixels(0, 0, w, h, GL_RGBA, type, data);
    };
    read(GL_COLOR_ATTACHMENT0, GL_UNSIGNED_BYTE, rgba.data());
    read(GL_COLOR_ATTACHMENT1, GL_FLOAT, surface.data());
    read(GL_COLOR_ATTACHMENT2, GL_FLOAT, albedo.data());
    read(GL_COLOR_ATTACHMENT3, GL_FLOAT, flags.data());
    read(GL_COLOR_ATTACHMENT4, GL_FLOAT, path.data());
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
    PreviewFrame out;
    if (o.count_fetches) {
        std::vector<uint32_t> counts(n);
        for (auto [tex, to] : {std::pair{gl_->fetches, &out.fetches}, std::pair{gl_->fragments, &out.fragments}}) {
            glBindTexture(GL_TEXTURE_2D, tex);
            glGetTexImage(GL_TEXTURE_2D, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, counts.data());
            to->resize(n);
            for (int y = 0; y < h; ++y)
                std::memcpy(&(*to)[size_t(y) * size_t(w)], &counts[size_t(h - 1 - y) * size_t(w)], size_t(w) * 4);
        }
    }
    out.frame.resize(w, h);
    out.rgba.resize(n * 4);
    out.depth.resize(n);
    out.levels.assign(n, kNoLevel);
    out.budget_cut.assign(n, 0);
    out.nearer_than_quad.assign(n, 0);
    const glm::vec3 bg_srgb(libbake::linearToSrgb(o.background.r), libbake::linearToSrgb(o.background.g),
                            libbake::linearToSrgb(o.background.b));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t src = size_t(h - 1 - y) * size_t(w) + size_t(x), dst = size_t(y) * size_t(w) + size_t(x);
            out.depth[dst] = depth[src];
            const bool hit = rgba[src * 4 + 3] > 0;
            out.rgba[dst * 4 + 3] = 255;
            if (!hit && li.mode == libtrace::ShadingMode::Translucent) {
                // Translucent: the environment shows wherever no impostor covers (as in the reference).
                glm::dvec3 ro, rd;
                cam.pixelRay(x, y, ro, rd);
                const glm::vec3 e = libtrace::environment(glm::vec3(rd), li);
                out.frame.color[dst] = e;
                for (int c = 0; c < 3; ++c) out.rgba[dst * 4 + size_t(c)] = libbake::toUnorm8(libbake::linearToSrgb(e[c]));
                continue;
            }
            for (int c = 0; c < 3; ++c)
                out.rgba[dst * 4 + size_t(c)] = hit ? rgba[src * 4 + size_t(c)] : libbake::toUnorm8(bg_srgb[c]);
            if (!hit) continue;
            const float* s = &surface[src * 4];
            out.frame.exit_dir[dst] = glm::vec3(path[src * 4], path[src * 4 + 1], path[src * 4 + 2]);
            out.frame.inside[dst] = path[src * 4 + 3];
            out.frame.covered[dst] = 1;
            out.frame.shadowed[dst] = flags[src * 4] > 0.5f;
            out.levels[dst] = uint8_t(std::clamp(flags[src * 4 + 1], 0.0f, 254.0f) + 0.5f);
            out.budget_cut[dst] = flags[src * 4 + 2] > 0.5f;
            out.nearer_than_quad[dst] = flags[src * 4 + 3] > 1.5f;
            out.frame.distance[dst] = s[0];
            out.frame.normal[dst] = glm::vec3(s[1], s[2], s[3]);
            out.frame.albedo[dst] = glm::make_vec4(&albedo[src * 4]);
            for (int c = 0; c < 3; ++c)
                out.frame.color[dst][c] = libbake::srgbToLinear(rgba[src * 4 + size_t(c)] / 255.0f);
        }
    return out;
}

}  // namespace libpreview
