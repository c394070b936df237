// The peer technique, kept only to compare against: octahedral impostors as the bakers people use today
// make them (Amplify Impostors, Unreal's Impostor Baker, the Godot and three.js bakers). A grid of N x N
// orthographic pictures of the mesh, taken from directions on an octahedron (the full sphere, or the upper
// hemisphere only), tiled into one square atlas; per texel albedo + alpha (RGBA8, sRGB) and normal + depth
// (RGBA8: object normal, height above the frame's plane). At run time a camera-facing quad picks the three
// frames nearest the view direction, projects each fragment's ray onto each frame's plane, offsets that
// point once by the depth it reads there (the "depth parallax"), and blends the three by their barycentric
// weights; alpha 0.5 or more is drawn, and the blended depth is written.
//
// Baked with libtrace's reference renderer (the pictures verify compares with), drawn by its own shaders
// (bench/shaders/octahedral.vert, .frag) into the same frame buffers as the impostor renderer, so
// libpreview::verifySubject measures both the same way.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "libpreview/impostor_renderer.h"
#include "libtrace/mesh.h"

namespace octahedral {

enum class Layout {
    Full,  // the whole sphere: the octahedron's lower half folded out over the square's corners
    Hemi   // the upper hemisphere (y >= 0) over the whole square: views from below show the horizon's frames
};
const char* layoutName(Layout layout);  // "full", "hemi"

struct Settings {
    int grid = 16;     // N x N frames (the bakers' usual 16; 12 in some)
    int atlas = 2048;  // square atlas, pixels; a frame is atlas / grid pixels wide
    Layout layout = Layout::Full;
    int dilate = 4;    // texels of colour, normal and depth spread outwards from silhouettes (alpha stays 0),
                       // so bilinear samples at an edge do not mix in the background
};

// A point g of the grid's square [-1, 1]^2 and a unit direction (y up), both ways. Hemi: directions
// below the horizon encode as their horizontal part (on the horizon).
glm::dvec2 encode(const glm::dvec3& dir, Layout layout);
glm::dvec3 decode(const glm::dvec2& g, Layout layout);
// The direction (from the centre towards the camera) frame (i, j) is taken from: grid vertex
// (2i / (N - 1) - 1, 2j / (N - 1) - 1), so the poles and the horizon have frames of their own.
glm::dvec3 frameDirection(int i, int j, const Settings& settings);

struct Atlas {
    Settings settings;
    glm::dvec3 center{0.0};  // the bounding sphere the frames cover (object space)
    double radius = 1.0;
    int frame_px = 0;                   // atlas / grid
    std::vector<uint8_t> albedo;        // atlas^2 RGBA8: sRGB albedo, alpha = coverage (row 0 at the top)
    std::vector<uint8_t> normal_depth;  // atlas^2 RGBA8: object normal * 0.5 + 0.5, height in [-R, R] -> 0..255
    // Per frame j * N + i: the bake camera's right, up and direction to the camera (object space).
    std::vector<glm::vec3> basis;
    uint64_t gpu_bytes = 0;             // blockCompressed: the blocks' size (0: the RGBA8 textures, bytes())
    int size() const { return settings.grid * frame_px; }
    uint64_t bytes() const { return uint64_t(albedo.size()) + uint64_t(normal_depth.size()); }
    uint64_t gpuBytes() const { return gpu_bytes ? gpu_bytes : bytes(); }
};

// The atlas as engines ship it, block-compressed: both textures BC3 (a byte a texel, as BC7), encoded by
// libbake::compressBlocks and decoded again, so that drawing it samples the texel values a GPU samples from
// the blocks (its frame time stays RGBA8's); gpu_bytes is the blocks' size.
Atlas blockCompressed(const Atlas& atlas);

// Error Usage for a grid under 2 or an atlas smaller than the grid.
Atlas bake(const libtrace::Mesh& mesh, const glm::dvec3& center, double radius, const Settings& settings);

// Draws an Atlas (instanced, as ImpostorRenderer draws instances; the lighting's light and ambient,
// opaque Lambert). Needs a current GL context (libpreview::GlContext).
class Renderer {
  public:
    explicit Renderer(const Atlas& atlas);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Fills rgba, depth, seconds and the frame's covered, distance, normal, albedo and colour.
    libpreview::PreviewFrame render(const libtrace::Camera& camera, const std::vector<libpreview::Instance>& instances,
                                    const libpreview::RenderOptions& options);

  private:
    struct Gl;
    std::unique_ptr<Gl> gl_;
    glm::dvec3 center_;
};

}  // namespace octahedral
