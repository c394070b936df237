// Draws baked atlases the way a game does: instanced billboards whose fragment shader ray-marches the
// depth layers (shaders/impostor.vert, shaders/impostor.frag). Needs a current GL context (GlContext).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "libbake/atlas.h"
#include "libbake/layer_filters.h"
#include "libbake/shader_data.h"
#include "libbake/sparse_depth.h"
#include "libtrace/camera.h"
#include "libtrace/reference_render.h"

namespace libpreview {

// How layer textures are filtered. Smooth: bilinear depths and normals only where the 2 x 2 texels around
// the sample hold the same layers (libbake::smoothFootprints), nearest elsewhere; bilinear: the GPU's
// everywhere, silhouettes included.
enum class TextureFilter { Nearest, Bilinear, Smooth };
const char* filterName(TextureFilter filter);
// The `auto` policy, in one place: smooth where rays bounce (a mirror or a refraction magnifies a stair
// step's normal: reflective sphere 23.5 -> 30.5 dB against the reference) and on multi-axis atlases (the
// nearest texel's layer choice leaves scattered speckles where axes meet; smooth removes them and
// halves the duck's depth error, at 1.3x nearest's frame time, measured in the README); nearest for opaque
// one-axis atlases (smooth costs them 1.7x frame time for a smaller gain).
TextureFilter defaultFilter(libtrace::ShadingMode mode, int axes = 1);
// "auto", "nearest", "bilinear" or "smooth" (auto resolved for `mode` and an atlas of `axes` bake axes);
// false for anything else.
bool parseFilter(const std::string& name, libtrace::ShadingMode mode, TextureFilter& filter, int axes = 1);

// How rays find the layers. Hierarchical (the default): a walk down the atlas's occupancy pyramid
// (libbake::occupancyPyramid) that skips empty blocks whole and tests every texel column the ray passes
// through, so nothing thinner than a step is stepped over. Linear: the paper's scheme, `linear_steps`
// equal segments through the bounding sphere, then `binary_steps` of bisection (kept for comparison and
// for engines that want a fixed cost).
enum class March { Linear, Hierarchical };
const char* marchName(March march);
// "auto" (hierarchical), "hierarchical" or "linear"; false for anything else.
bool parseMarch(const std::string& name, March& march);

// What each instance's quad covers. Box (the default): the projection of the frame's box (the manifest's
// frames.list[].bounds; atlases without them draw the sphere's), the smallest of four rectangles around it;
// sphere: the projected bounding sphere's square, as before 2026-12-18. Either way every pixel the atlas can
// show is covered; the box draws fewer that miss.
enum class Proxy { Box, Sphere };

struct RenderOptions {
    March march = March::Hierarchical;
    int linear_steps = 16;  // linear march: steps through the bounding sphere (1 to 1024)
    int binary_steps = 8;   // bisection steps after the first inside sample (0 to 64; both marches)
    TextureFilter filter = TextureFilter::Nearest;  // defaultFilter(mode, axes) for the CLI's auto
    float normal_lod = 0.0f;  // read normals from this mip level (each texel the mean of 2^lod x 2^lod)
    libtrace::Lighting lighting;  // mode, light, shadows, Fresnel, optics, environment: as the reference
    glm::vec3 background{0.0f};   // linear RGB behind the impostors
    int shadow_steps = 32;        // linear march: steps of the shadow march
    bool count_fetches = false;   // fill PreviewFrame::fetches
    // Draw what a game draws: the colour and the depth only. The impostors with the shader a port compiles
    // (IMPOSTOR_INSTRUMENT 0: one colour output, no fetch report), the triangles (MeshRenderer) and the
    // benchmarks' octahedral baseline into their colour target alone; the other targets are cleared before
    // the timed draw. The frame time is then what an engine pays; the frame read back has its colour, depth
    // and coverage, and no distances, normals, albedo, levels or flags (zeros). Not with count_fetches.
    bool colour_only = false;
    // Level of detail by screen footprint (hierarchical march, view rays): the walk stops descending the
    // occupancy pyramid at blocks at most this many pixels wide and tests those blocks as segments, instead
    // of every voxel (marchLevel). 0: always voxels, the exact march. At verify's sizes a voxel is wider than
    // a pixel and nothing changes; it pays where an impostor covers few pixels (a crowd, the asteroid ring).
    float lod_pixels = 0.5f;
    // A bounded worst case (hierarchical march, view rays): once a pixel's march has made this many texture
    // fetches, the walk descends no further and tests each block the pyramid does not rule out as one
    // segment (the columns under its midpoint: a linear march with the blocks as steps); from twice the
    // budget on, the next such block is the hit at its entry and an empty one ends the ray (a miss). 0: no
    // budget.
    int fetch_budget = 0;
    // Far away, the cheaper march (hierarchical march only): instances whose bounding sphere is at most this
    // many pixels across (sphereScreenPixels, chosen per instance on the CPU as an engine's LOD group does)
    // are drawn in a second draw by the linear variant, two steps per pixel of the sphere's diameter (4 to 64),
    // instead of the pyramid walk. 0: never.
    float lod_linear_pixels = 16.0f;
    // Both shortcuts above step over 1-texel shells, which atlases whose open pieces are shells by topology
    // hold (libbake::Atlas::open_shell_triangles): such atlases walk to voxels unless this is set (measured,
    // 28 views: grass-trees-tall at 16 px IoU 0.81 with the shortcuts, 0.96 without; a ring of 20 000 of
    // them 4-5 s against 12-14 s on llvmpipe).
    bool lod_on_shells = false;
    Proxy proxy = Proxy::Box;
    // Occlusion culling (opaque and reflective, several instances, no fetch budget): a depth pre-pass draws
    // each instance's occluder ball (a ball inside its frame's solid, libbake::innerBall) and an impostor
    // fragment behind such a ball's front skips its march (one fetch). The picture does not change.
    bool occlusion = true;
    // Several instances (perspective or orthographic): before the draw, the CPU leaves out the instances with no pixel
    // on screen where they could show and, with occlusion in effect, those behind nearer instances' balls at
    // every such pixel (render/instance_culling.h), as a GPU-driven engine culls instances against its depth
    // pyramid. The picture does not change; fetch counts lose the left-out fragments (one fetch each where
    // the pre-pass culled them).
    bool instance_culling = true;
    // With instance_culling: an instance drawn whose rectangle of pixels where its rays meet its sphere and box
    // nearer instances' balls hide a quarter or more of is clipped (gl_ClipDistance) to the rectangle where the
    // same test finds it may show, so the fragments of its quad that would be discarded (behind those balls, or
    // missing it) are never set up (clipping every quad costs llvmpipe more than it saves where little is cut).
    // Only rounding moves: the clipped quad's varyings are interpolated from other vertices, so a ray grazing
    // an edge may round the other way (docs/shader.md).
    bool quad_clip = true;
    // The view ray clipped to each frame's 26-DOP as well as its box (with Proxy::Box; impostor_traversal.glsl's
    // clipToDop): the ten slabs across the box's edges and corners, computed at load from the layers. Rays
    // through the box's empty corners miss at once, and a linear march skips its steps outside the DOP.
    bool dop_clip = true;
};

// Whether RenderOptions::occlusion takes effect for these options (opaque and reflective, no fetch budget);
// the renderer also needs several instances and some frame with an occluder ball.
bool occlusionApplies(const RenderOptions& options);

// The pyramid level the hierarchical march stops at for a view ray, the shader's lodLevel(): the largest L
// (at most `pyramid_top`) with 2^L <= texels_per_pixel * lod_pixels; 0 where lod_pixels <= 0.
int marchLevel(double texels_per_pixel, double lod_pixels, int pyramid_top);
// An instance's bounding sphere (object-space `center`, `radius`, placed by `model`) across on screen, in
// pixels of cam's height (infinite with the eye inside it): what RenderOptions::lod_linear_pixels compares.
double sphereScreenPixels(const libtrace::Camera& cam, const glm::dmat4& model, const glm::dvec3& center, double radius);

struct Instance {
    glm::dmat4 model{1.0};  // object -> world; rotation, uniform scale, translation
    int frame = 0;          // animation frame (tile) this instance shows
};

constexpr uint8_t kNoLevel = 255;
constexpr uint8_t kLinearLevel = 99;  // PreviewFrame::levels where lod_linear_pixels chose the linear march

struct PreviewFrame {
    libtrace::GBuffer frame;      // the same buffers as the reference renderer (row 0 at the top)
    std::vector<uint8_t> rgba;  // sRGB-encoded RGBA8 picture, row 0 at the top
    std::vector<float> depth;   // window depth in [0, 1], 1 where nothing was drawn
    // Per pixel (impostors only): the pyramid level the view ray's march stopped at (0: voxels), kNoLevel where
    // no impostor drew it.
    std::vector<uint8_t> levels;
    std::vector<uint8_t> budget_cut;  // per pixel: 1 where RenderOptions::fetch_budget ended the march
    // Per pixel: 1 where the depth the impostor wrote is nearer than its quad's (the shader declares
    // depth_greater, so a GPU's early depth test would be wrong there; tests hold it to 0).
    std::vector<uint8_t> nearer_than_quad;
    double seconds = 0.0;       // wall time for the draw, submission to glFinish
    double gpu_seconds = 0.0;   // the same draw timed by the GL itself (a GL_TIME_ELAPSED query)
    // Instance culling on the CPU before the draw (RenderOptions::occlusion, several instances): its time,
    // which `seconds` and `gpu_seconds` include, and the instances it left out (off screen, or behind nearer
    // instances' occluder balls at every pixel), of `instances` drawn or left out.
    double cull_seconds = 0.0;
    size_t instances = 0, culled_off_screen = 0, culled_hidden = 0;
    // With RenderOptions::count_fetches: per pixel (row 0 at the top), the texture reads every impostor
    // fragment there made (depth slices and pyramid blocks, the march's cost), summed over instances.
    std::vector<uint32_t> fetches;
    // With count_fetches: per pixel, how many impostor fragments ran there (hit or miss): the proxies' overdraw.
    std::vector<uint32_t> fragments;
};

// Bytes a render of width x height holds at its peak (the framebuffer's five attachments and depth, their
// read-back, the frame's buffers), for a memory guard before anything is allocated.
uint64_t frameBytes(int width, int height);

// How the depth slices beyond each bake axis's first are stored on the GPU (libbake/sparse_depth.h), and with
// them the normals and albedo of every layer (PNG maps and block maps): as pages of 8 x 8 tiles where some
// texel holds a layer of the slice (the default: the duck's 78.8 -> 31.1 MiB, 33.8 -> 21.9 with block maps,
// its full-screen frame on llvmpipe up to 8 % slower, every verify figure the same), or whole, as before.
enum class LayerStorage { Sparse, Dense };

class ImpostorRenderer {
  public:
    // Loads the atlas (manifest, layer images) into textures and builds the shader program. Needs a
    // current GL context (GlContext).
    explicit ImpostorRenderer(const std::string& atlas_dir, LayerStorage layer_storage = LayerStorage::Sparse);
    explicit ImpostorRenderer(libbake::Atlas atlas, LayerStorage layer_storage = LayerStorage::Sparse);
    ~ImpostorRenderer();

    PreviewFrame render(const libtrace::Camera& camera, const std::vector<Instance>& instances,
                        const RenderOptions& options);
    // The instances render() would draw for these options (RenderOptions::instance_culling's leaving out; no
    // GL), nearest first; `counts`, where given, gets the culling's time and counts (cull_seconds, instances,
    // culled_off_screen, culled_hidden). For drawing the same scene otherwise (the triangles, as an engine
    // that culls its mesh instances the same way).
    std::vector<Instance> drawnInstances(const libtrace::Camera& camera, const std::vector<Instance>& instances,
                                         const RenderOptions& options, PreviewFrame* counts = nullptr) const;

    const libbake::Atlas& atlas() const { return atlas_; }
    // What this atlas's textures take in GPU memory, read back from the GL (every level of every texture the
    // shaders read; pyramids and union grids built so far, the default filter's at load): the manifest's
    // bytes.gpu (libbake::gpuBytes) is this at load.
    uint64_t gpuBytes() const;
    // Whether the layers beyond each axis's first four are stored as pages (LayerStorage::Sparse and an atlas
    // with such layers), and their normals and albedo with them.
    bool sparseLayers() const { return sparse_layers_; }
    bool sparseMaps() const { return sparse_maps_; }
    // True when the smooth mask, normal mips and default pyramid came from the atlas's shader data files
    // (manifest version 3) rather than computed at load.
    bool storedShaderData() const { return from_files_; }
    glm::dvec3 center() const { return atlas_.center; }  // bounding sphere, object space
    double radius() const { return atlas_.radius; }

  private:
    struct Gl;
    void upload(const libbake::LayerStack& stack, const libbake::ShaderData& data);
    // The normals and albedo: block maps as the files hold them, paged where `maps` (libbake::sparseMaps),
    // else whole.
    void uploadLayerMaps(const libbake::LayerStack& stack, const libbake::ShaderData& data, const libbake::SparseDepth& sparse,
                         const std::optional<libbake::SparseMaps>& maps, const std::optional<libbake::BlockPools>& block_pools);
    unsigned normalBlockFormat() const;  // the GL's compressed formats of the block maps (GLenum)
    unsigned albedoBlockFormat() const;
    // With paged maps, every layer's normals whole with their mips, for --normal-lod: made on first use.
    void uploadWholeNormals();
    // With sparse layers, each axis's first slice's four layers whole, for --filter bilinear: made on first use.
    void uploadWholeFirstSlices();
    void uploadFirstSlice();
    void prepareTextures(const RenderOptions& o);
    bool exactPyramid() const;
    void uploadPyramid(const libbake::LayerStack& stack, TextureFilter filter);
    void uploadPyramid(const libbake::PyramidTextures& textures, TextureFilter filter);
    void uploadSmoothMaskOnce();
    void uploadBounds(const libbake::LayerStack& st, const libbake::Ktx2Image& stored);
    static libbake::PyramidReach reachOf(TextureFilter filter);
    void uploadEnvironment(const libtrace::EnvironmentMap* env);
    void bindTextures(const RenderOptions& options);
    // occlude: the pre-pass runs; far_first: the first instance (in drawing order) the far variant draws.
    struct DrawPlan {
        std::vector<const Instance*> order;  // what is drawn: the walk's first, then the far variant's
        size_t near_count = 0, instances = 0;  // the walk's; all before culling
        bool occlude = false;
        size_t culled_off_screen = 0, culled_hidden = 0;
        double cull_seconds = 0.0;
        // Per instance of `order` (empty: none), the rectangle impostor.vert clips its quad to (cullInstances).
        std::vector<glm::vec4> clip;
        // With occlusion culling, the pre-pass's depth as the CPU's culling found it (rows from the bottom,
        // view-axis depth over the far plane): uploaded in place of drawing the balls. Empty: drawn.
        std::vector<float> occluder;
    };
    // occluder_depth: with occlusion culling, the pre-pass's depth too (DrawPlan::occluder).
    DrawPlan planDraw(const libtrace::Camera& camera, const std::vector<Instance>& instances,
                      const RenderOptions& options, bool occluder_depth = false) const;
    void cullOrder(const libtrace::Camera& camera, const RenderOptions& options, bool occlude,
                   std::vector<const Instance*>& order, size_t& near_count, size_t& off_screen, size_t& hidden,
                   std::vector<glm::vec4>* clip, std::vector<float>* occluder = nullptr) const;
    void setUniforms(const libtrace::Camera& camera, const RenderOptions& options, bool occlude = false,
                     int far_first = 1 << 30);
    PreviewFrame readBack(const libtrace::Camera& camera, const RenderOptions& options);
    std::unique_ptr<Gl> gl_;
    libbake::Atlas atlas_;
    bool has_normal_ = false, has_albedo_ = false;
    int normal_levels_ = 1;
    int joined_layers_ = 0;  // every axis's layers in one stack (libbake::joinAxes), each axis from a multiple of 4
    LayerStorage layer_storage_ = LayerStorage::Sparse;
    bool sparse_layers_ = false, sparse_maps_ = false;
    bool whole_pairs_ = false;  // each axis's first slice as its pair (libbake::SparseDepth::pairs)
    bool first_in_pyramid_ = false;  // no texture of the first depth slice at load: read from the pyramid (libbake::firstSliceInPyramid)
    bool from_files_ = false;             // the mask, normal mips and default pyramid came from the atlas's files
    int pyramid_levels_ = 1;
    // The smooth filter's mask where the default filter is nearest (opaque, one axis): uploaded on the first draw
    // that filters smoothly (another mode, --filter smooth), so the default draw's GPU memory holds none.
    libbake::Ktx2Image pending_mask_;
    int axis_count_ = 1;                  // bake axes (the shader variant is specialised per count)
    bool has_bounds_ = false;             // the manifest gave every frame's box
    int occluders_ = 0;                   // frames with an occluder ball
    std::vector<float> bounds_texels_;    // per frame: its box and its occluder ball (libbake::boundsTexture)
    glm::ivec3 axis_layers_{0}, axis_base_{0};  // per axis: layers, first layer in the texture arrays
};

}  // namespace libpreview
