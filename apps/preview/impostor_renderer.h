// Draws baked atlases the way a game does: instanced billboards whose fragment shader ray-marches the
// depth layers (shaders/impostor.vert, shaders/impostor.frag). Needs a current GL context (GlContext).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "libbake/bake.h"
#include "libtrace/camera.h"
#include "libtrace/reference_render.h"

namespace preview {

struct RenderOptions {
    int linear_steps = 16;  // linear search steps through the bounding sphere (1 to 1024)
    int binary_steps = 8;   // bisection steps after the first inside sample (0 to 64)
    bool bilinear = false;  // filter layer textures bilinearly (default nearest)
    bool smooth = false;    // topology-aware bilinear: filter only where the 2 x 2 texels agree on the layers
    float normal_lod = 0.0f;  // read normals from this mip level (each texel the mean of 2^lod x 2^lod)
    libtrace::Lighting lighting;
    glm::vec3 background{0.0f};  // linear RGB behind the impostors
    bool shadows = false;        // self-shadowing (march towards the light from each hit)
    int shadow_steps = 32;       // linear steps of that march
    bool reflective = false;  // mirror tinted by albedo, one bounce inside the volume, else the environment
    bool fresnel = false;     // reflective: Schlick blend (F0 0.04) with the lit surface instead
};

struct Instance {
    glm::dmat4 model{1.0};  // object -> world; rotation, uniform scale, translation
    int frame = 0;          // animation frame (tile) this instance shows
};

struct PreviewFrame {
    libtrace::Frame frame;      // the same buffers as the reference renderer (row 0 at the top)
    std::vector<uint8_t> rgba;  // sRGB-encoded RGBA8 picture, row 0 at the top
    std::vector<float> depth;   // window depth in [0, 1], 1 where nothing was drawn
    double seconds = 0.0;       // GPU (llvmpipe) time for the draw, glFinish included
};

class ImpostorRenderer {
  public:
    // Loads the atlas (manifest, layer images) into textures and builds the shader program.
    explicit ImpostorRenderer(const std::string& atlas_dir);
    ~ImpostorRenderer();

    PreviewFrame render(const libtrace::Camera& camera, const std::vector<Instance>& instances,
                        const RenderOptions& options);

    const nlohmann::json& manifest() const { return manifest_; }
    glm::dvec3 center() const { return center_; }  // bounding sphere, object space
    double radius() const { return radius_; }
    int frameCount() const { return frames_; }
    double frameTime(int k) const { return k >= 0 && size_t(k) < times_.size() ? times_[size_t(k)] : 0.0; }
    // The frame shown at time t (seconds), wrapping around the clip: the last frame at or before t.
    int frameAt(double t) const;

  private:
    struct Gl;
    std::unique_ptr<Gl> gl_;
    nlohmann::json manifest_;
    glm::dvec3 center_{0.0};
    double radius_ = 1.0, half_size_ = 1.0;
    glm::ivec3 axes_{0, 1, 2};
    int layers_ = 0, resolution_ = 1;
    int frames_ = 1, cols_ = 1, gutter_ = 0, atlas_w_ = 1, atlas_h_ = 1;
    std::vector<double> times_;
    double period_ = 0.0;
    bool has_normal_ = false, has_albedo_ = false;
    int normal_levels_ = 1;
};

}  // namespace preview
