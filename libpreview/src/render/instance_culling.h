// Instance culling on the CPU, before the draw (RenderOptions::occlusion, several instances): the instances
// whose every fragment the occlusion pre-pass would cull, and those with no pixel on screen, are left out of
// the draw. What a GPU-driven engine does with a compute pass over its hierarchical depth; done here on the
// CPU (a 2-core machine's llvmpipe spends most of a crowd's frame setting up fragments that then stop at
// their first fetch: docs/benchmarks.md, "The paper's showcase"). The picture is the same byte for byte:
// an instance is left out only where the shader's own test would discard each of its fragments.
#pragma once

#include <libtrace/camera.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace libpreview {

// One instance as the shaders draw it, in world space.
struct CullInstance {
    glm::dvec3 centre{0.0};   // its bounding sphere's centre
    double radius = 0.0;      // that sphere's radius as impostor.vert widens it (uRadius x scale x 1.02)
    glm::dvec3 ball{0.0};     // its occluder ball's centre (occluder.vert)
    double ball_radius = 0.0; // that ball's radius as occluder.vert draws it (0: none drawn)
    // Where its fragments can show anything: rays that meet the sphere of this radius about `centre` (the
    // shader's clipToSphere, a little wider) and, with `has_box`, the box (its frame's, which the shader
    // clips the view ray to: clipToFrameBox) of that centre and half-axes, world space. A fragment whose ray
    // misses either is discarded whatever the pre-pass holds.
    double hit_radius = 0.0;  // 0: `radius`
    bool has_box = false;
    glm::dvec3 box_centre{0.0}, box_axes[3] = {glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)};
};

struct CullCounts {
    size_t off_screen = 0;  // no pixel centre of its quad on screen
    size_t hidden = 0;      // every pixel of its quad behind a nearer instance's occluder ball
};

// A side of a clip rectangle (cullInstances) beyond this magnitude does not cut.
// impostor.vert's own test is a side beyond +-2 (its aClip comment): this must lie beyond it.
constexpr float kNoClip = 4.0f;
static_assert(kNoClip > 2.0f, "impostor.vert treats a clip side beyond +-2 as not cutting");

// Per instance (the same order, which should be front to back: each instance is tested against the balls of
// those before it that were kept), 1 where it must be drawn and 0 where it can be left out (every pixel
// centre where its quad's ray can show it is behind a kept ball), for a perspective or an orthographic
// camera (parallel rays, each pixel's from its point of the eye's plane). Conservative: where a bound is not
// certain (the eye near an instance's sphere, a corner behind the eye; orthographic, a quad the shader lifts
// to the near plane) the instance is kept. The test is the shader's
// (impostor.frag: a fragment is culled where the pre-pass's depth is nearer than its quad's), taken per pixel
// centre with upper bounds on the balls' depths and lower bounds on the quads', with margins beyond the
// shader's float rounding.
//
// With `clip`, per instance kept the rectangle outside which the shader would discard each of its fragments
// (as a miss or as culled), in normalised device coordinates (x0, y0, x1, y1; y up), on pixel edges: the
// smallest that holds every pixel centre of its square where the test above finds it may show, where that
// is at most 3/4 of the one where its rays meet its sphere and box (nearer instances hide a quarter or more
// of it). A side that does not cut the square's rectangle, and every side of an instance not clipped, is
// beyond +-kNoClip. impostor.vert clips the quad to it (gl_ClipDistance).
//
// In parallel: the walk runs in `bands` bands of rows at once (0: one per 48 rows, at most the rows). Where
// each instance's ball lies within its box and its sphere of `hit_radius` (the renderer's do: a ball inside
// the solid), the result is the same for any count (tests/unit). Where one pokes out, a band where its
// instance is hidden leaves its mark there out, so the result may keep more and its depth lie deeper: still
// the shader's rule (checked against the brute-force oracle in 1 and 7 bands).
//
// With `occluder`, per pixel (rows from the top) the view-axis depth where its centre's ray enters the
// nearest kept instance's ball (a thousandth smaller than `ball_radius`, rounded up to a float; infinity
// where none): where occluder.frag draws the same balls, it writes a depth no deeper, so a renderer may hand
// the shader this in place of drawing the pre-pass (ImpostorRenderer does), and the test above is the
// shader's on it.
std::vector<uint8_t> cullInstances(const libtrace::Camera& cam, const std::vector<CullInstance>& instances,
                                   CullCounts* counts = nullptr, std::vector<glm::vec4>* clip = nullptr, int bands = 0,
                                   std::vector<float>* occluder = nullptr);

}  // namespace libpreview
