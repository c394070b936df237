// The real mesh drawn as a game draws it: indexed triangles, instanced, the same camera, instances and
// opaque lighting as ImpostorRenderer (shaders/mesh.vert, mesh.frag), so one scene runs as triangles or as
// impostors and their frame times compare. Needs a current GL context (GlContext).
#pragma once

#include <memory>
#include <vector>

#include "libpreview/impostor_renderer.h"
#include "libtrace/mesh.h"

namespace libpreview {

class MeshRenderer {
  public:
    // Uploads positions (relative to `center`, the atlas's bounding-sphere centre for the same scene),
    // normals (the mesh's, else area-weighted vertex normals) and colours (vertex colour x the base colour
    // factor of the first triangle's material that uses the vertex; textures are not sampled, which makes
    // a triangle's fragment cheaper than a textured material's) and the index buffer. Error TooLarge when
    // the buffers do not fit this OpenGL.
    MeshRenderer(const libtrace::Mesh& mesh, const glm::dvec3& center);
    ~MeshRenderer();
    MeshRenderer(const MeshRenderer&) = delete;
    MeshRenderer& operator=(const MeshRenderer&) = delete;

    // Instances as ImpostorRenderer::render places them (Instance::frame is ignored: the mesh as given);
    // the lighting's light and ambient (opaque Lambert, no shadows). Fills rgba, depth, seconds and the
    // frame's covered, distance, normal and colour.
    PreviewFrame render(const libtrace::Camera& camera, const std::vector<Instance>& instances,
                        const RenderOptions& options);
    // The same, less the instances `impostors` leaves out of its own draw of this scene with these options
    // (RenderOptions::instance_culling; culled as frame 0, the mesh every instance shows here): its balls lie
    // inside the mesh's solid too, so the picture is the one with every instance, and the two compare as
    // engines that cull alike. The culling's time is in seconds and gpu_seconds, its counts in cull_seconds,
    // instances, culled_off_screen and culled_hidden. With instance_culling off, every instance.
    PreviewFrame render(const libtrace::Camera& camera, const std::vector<Instance>& instances,
                        const RenderOptions& options, const ImpostorRenderer& impostors);

    size_t triangles() const { return triangles_; }

  private:
    struct Gl;
    std::unique_ptr<Gl> gl_;
    glm::dvec3 center_;
    size_t triangles_ = 0;
};

// Puts `over` into `frame` wherever it is nearer (window depth): two renderers' pictures of one camera as
// one (the ring's impostors and its planet's triangles). Both must have the same size.
void compositeByDepth(PreviewFrame& frame, const PreviewFrame& over);

}  // namespace libpreview
