// Baking: one ray per texel centre along +w through the whole texture cube, every crossing collected,
// winding intervals per texel, then a fixed number of depth layers with a normal and an albedo each.
// This is the data the True Impostors fragment shader ray-marches (Risser 2007, section 3).
#pragma once

#include <cstdint>
#include <functional>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "libbake/encoding.h"
#include "libbake/volume.h"
#include "libtrace/mesh.h"

namespace libbake {

enum class OpenSurfaces { Topology, Rays };  // BakeSettings::open_surfaces

struct BakeSettings {
    int resolution = 512;       // texels per side of every layer texture (1 to 16384)
    std::optional<int> layers;  // a fixed, even count (2 to 64); unset: auto, the depth complexity the
                                // asset has (in pairs) capped by max_layers
    int max_layers = 8;         // cap for auto layers (even, 2 to 64)
    std::optional<int> axis;    // bake axis: 0 x, 1 y, 2 z; unset: auto, among the axes that cover at least
                                // 90 % of the texels the best one does, fewest truncated texels, then lowest
                                // depth complexity (trial bakes at probe_resolution; an animation's summed
                                // over up to 8 frames spread over it); with several axes the first (primary)
    // Bake axes (a Layered Depth Cube: one layer stack per axis, one volume and frame layout for all).
    // axes_list: exactly these (distinct, the first one primary; `axis` must be unset or the first);
    // otherwise axes_count 1 to 3 (the primary, then the axes that most reduce the low-density share), or
    // unset, auto: add axes while the chosen ones would sample more than `low_density_limit` of what a view
    // along x, y or z sees (over every frame) at less than half density (AxesChoice).
    std::optional<int> axes_count;
    std::vector<int> axes_list;
    double low_density_limit = 0.02;
    bool normals = true;   // per-layer normal maps
    bool albedo = true;    // per-layer albedo maps, written only when the asset has colour
    DepthFormat depth_format = DepthFormat::U16;
    NormalFormat normal_format = NormalFormat::Oct16;
    TextureEncoding textures = TextureEncoding::Png;  // normal and albedo maps: PNG, or BC or ASTC in KTX2 arrays
    float shell_thickness = 1.0f;  // texels: thickness given to open surfaces and paper-thin solids
    // Which crossings become shells (winding_intervals.h). Topology: every crossing of a piece the mesh's
    // topology finds open, and the crossings the winding counter cannot pair; Rays: only the latter.
    OpenSurfaces open_surfaces = OpenSurfaces::Topology;
    int padding_texels = 2;        // empty texels kept between the bounding sphere and each cube face
    int probe_resolution = 128;    // resolution of the trial bakes that choose an automatic axis
    bool refit = true;             // animations: refit the BVH between frames (false: rebuild it)
    int png_compression = 1;       // zlib level of the PNGs, 0 (none) to 9 (smallest): 1, "fast", by default
                                   // (measured in the README: 0.62x the write time of level 6 for 1.14x the bytes)
    bool reproducible = false;     // the manifest without times and dates: the same input and settings
                                   // give the same bytes on every run and thread count
    int gutter = 2;                // animations: empty texels around each frame's tile in the atlas
    std::optional<Sphere> sphere;  // the volume's sphere; unset: fitted to the mesh (every frame's)
    // Called now and then from worker threads (serialised): stage name and fraction done in [0, 1].
    // Returning false cancels the bake: it stops soon after and throws Error Cancelled.
    std::function<bool(const std::string& stage, double fraction)> progress;
};

// Layer data for every texel, `layers` boundaries each, increasing in w; unused boundaries hold the
// sentinel depth 1.0 (and normal / albedo 0). Planes are layer-major: index = layer * N * N + y * N + x,
// texel (x, y) holds the ray at u = (x + 0.5) / N, v = (y + 0.5) / N. Normals and albedo are kept packed
// at the precision the files store (encoding.h), a third of the memory of floats.
struct LayerStack {
    int resolution = 0;         // texels per side of one frame's tile
    int width = 0, height = 0;  // of the planes: resolution for one frame, the whole atlas once tiled
    int layers = 0;
    std::vector<float> depth;
    std::vector<uint32_t> normal;  // packNormalOct16: world orientation; empty when normals are off
    std::vector<uint32_t> albedo;  // packAlbedo; empty when albedo is off

    glm::vec3 normalAt(size_t i) const { return unpackNormalOct16(normal[i]); }
    glm::vec4 albedoAt(size_t i) const { return unpackAlbedo(albedo[i]); }

    size_t index(int layer, int x, int y) const {
        return (size_t(layer) * size_t(height) + size_t(y)) * size_t(width) + size_t(x);
    }
};

// What one bake axis's trace measured (over every frame, or per frame).
struct BakeStats {
    uint64_t texels = 0;
    uint64_t covered_texels = 0;          // texels whose ray meets the solid
    uint64_t hits = 0;                    // crossings after merging shared-edge copies
    uint64_t truncated_texels = 0;        // texels with more boundaries than layers (smallest gaps closed)
    uint64_t open_surface_hits = 0;       // crossings baked by the thin-shell rule
    uint64_t open_surface_texels = 0;     // texels with at least one such crossing
    uint64_t widened_intervals = 0;       // paper-thin intervals widened to the shell thickness
    uint64_t back_face_first_texels = 0;  // rays whose first crossing is a back face (inside-out meshes)
    int max_depth_complexity = 0;         // most boundaries any texel has (before truncation)
    std::vector<uint64_t> depth_complexity_histogram;  // [k] = texels with k boundaries
    double trace_seconds = 0.0;  // the full-resolution rays
};

// What the bake's shared stages took (every axis shares the volume, the BVH and the frames' poses).
struct BakeTimes {
    size_t degenerate_triangles = 0;
    double volume_seconds = 0.0;      // bounding sphere
    double bvh_seconds = 0.0;         // Embree scene build
    double probe_seconds = 0.0;       // trial bakes for --axis auto
    double bvh_update_seconds = 0.0;  // animations: refits (or rebuilds) between frames
    double pose_seconds = 0.0;        // animations: posing frames 1.. (skinning, morphing, reading files)
    double fill_seconds = 0.0;        // layer stacks from the intervals
};

struct AxisProbe {
    int axis = 0;
    int resolution = 0;
    uint64_t covered_texels = 0;
    uint64_t truncated_texels = 0;
    int max_depth_complexity = 0;
    double mean_depth_complexity = 0.0;  // over covered texels
};

// The surface-orientation survey over every frame that `axes auto` decides on. A set of bake axes (bit a
// = axis a) samples a surface element at less than half density where every axis in it lies within 60
// degrees of the element's plane (|n . axis| < 0.5). What matters is what a view sees: seen along world
// axis j, each element counts with its projected area (area |n_j|); a set's share is the largest, over
// j, of the projected area it samples below half density (the end caps of a rod are a sliver of its
// area but all a view along it sees).
struct AxesChoice {
    bool automatic = false;            // chosen by the rule (axes_count 0)
    double limit = 0.0;                // the low-density share auto accepts
    double area = 0.0;                 // total surface area over every frame (object units squared)
    double projected[3] = {};          // area seen along x, y, z
    double low_projected[8][3] = {};   // [set][j]: of that, sampled below half density by the set
    double low_share[8] = {};          // [set] = max over j of low_projected / projected
    int frames_surveyed = 0;           // frames whose surfaces were summed
    std::vector<int> axes;             // the chosen axes, primary first
    std::string reason;                // one line: why these
};

// One bake axis: its layer stack per animation frame and its statistics. An atlas has one to three, the
// primary (the one volume.axis names) first; every axis is this type, none is special beyond its place.
struct AxisBake {
    Axis axis = Axis::Z;
    std::vector<LayerStack> frames;      // one per animation frame; a static bake has one
    BakeStats stats;                     // over all frames
    std::vector<BakeStats> frame_stats;  // per frame (covered, truncated, complexity, hits, trace time)

    const LayerStack& stack() const { return frames.front(); }
};

// An axis-aligned box in object space.
struct Box {
    glm::dvec3 min{0.0}, max{0.0};
};

struct BakeResult {
    Volume volume;                   // volume.axis: the primary axis, axes.front()
    // Per frame: the box that holds every surface the frame's layers can show (the posed triangles'
    // vertices, widened by the open-surface shell and one texel on every side, within the cube). What a
    // renderer's proxy must cover: the manifest's frames.list[k].bounds.
    std::vector<Box> frame_bounds;
    std::vector<AxisBake> axes;      // every bake axis, the primary first
    std::vector<double> frame_times;  // seconds, one per frame (0 for a static bake)
    BakeTimes times;
    std::vector<AxisProbe> probes;  // one per axis when the axis was chosen automatically
    AxesChoice axes_choice;
    bool has_normals = false;
    bool has_albedo = false;
    float shell_thickness = 0.0f;  // texture units
    uint64_t open_triangles = 0;   // triangles whose crossings were shells by topology (open_surfaces)
    uint64_t inside_out_triangles = 0;  // triangles of inside-out pieces, counted turned right (open_surfaces)
    double seconds = 0.0;

    AxisBake& primary() { return axes.front(); }
    const AxisBake& primary() const { return axes.front(); }
    // The primary axis's stack of frame 0 (a static one-axis bake's only stack).
    const LayerStack& stack() const { return axes.front().frames.front(); }
    size_t frameCount() const { return axes.front().frames.size(); }
};

// Throws libbake::Error (Usage for bad settings, TooLarge when the memory estimate exceeds what the
// machine has, Cancelled when the progress callback asked to stop).
BakeResult bake(const libtrace::Mesh& mesh, const BakeSettings& settings);

// An animation: frame 0 is `first`; pose(k, mesh) turns a copy of it into frame k in place (same
// triangles; positions and normals change). One volume for all frames (their union), one layer count
// (the most any frame needs, capped), the BVH refitted between frames (settings.refit).
BakeResult bakeFrames(const libtrace::Mesh& first, int frame_count,
                      const std::function<void(int, libtrace::Mesh&)>& pose, const std::vector<double>& times,
                      const BakeSettings& settings);

// How frames sit in the atlas: a grid of tiles, `gutter` empty texels around each (so filtering never
// reads a neighbour), frame k at column k % cols, row k / cols.
struct AtlasLayout {
    int tile = 0, gutter = 0, cols = 1, rows = 1, frames = 1;
    int width() const { return cols * (tile + 2 * gutter); }
    int height() const { return rows * (tile + 2 * gutter); }
    glm::ivec2 origin(int frame) const {  // the tile's first texel
        return {(frame % cols) * (tile + 2 * gutter) + gutter, (frame / cols) * (tile + 2 * gutter) + gutter};
    }
};
// The most square grid for `frames` tiles; Error TooLarge when the atlas would exceed 16384 texels a side.
AtlasLayout layoutFrames(int frames, int tile, int gutter);
// All frames tiled into one stack of layout.width() x layout.height() (sentinel and zeros around tiles).
LayerStack tileFrames(const std::vector<LayerStack>& frames, const AtlasLayout& layout);


// Checks settings (Error Usage) and the memory estimate (Error TooLarge) before any work is done.
void validateSettings(const BakeSettings& settings, int frames = 1);

// Bytes the bake will hold at its peak, for the memory guard (`axes` layer stacks per frame).
uint64_t estimateBakeBytes(const BakeSettings& settings, int frames = 1, int axes = 1);


}  // namespace libbake
