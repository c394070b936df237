#include "libpreview/mesh_renderer.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "gl/gl_program.h"
#include "libbake/encoding.h"
#include "shaders.h"  // generated: kMeshVert, kMeshFrag

namespace libpreview {

struct MeshRenderer::Gl {
    GLuint program = 0, vao = 0, vertices = 0, indices = 0, instances = 0;
    SurfaceTargets targets{false};

    ~Gl() {
        GLuint bufs[] = {vertices, indices, instances};
        glDeleteBuffers(3, bufs);
        if (vao) glDeleteVertexArrays(1, &vao);
        if (program) glDeleteProgram(program);
    }
};

namespace {

// Area-weighted vertex normals (a triangle's cross product is twice its area along its normal).
std::vector<glm::vec3> vertexNormals(const libtrace::Mesh& m) {
    std::vector<glm::dvec3> sum(m.positions.size(), glm::dvec3(0.0));
    for (const glm::uvec3& t : m.triangles) {
        const glm::dvec3 n = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
        for (int k = 0; k < 3; ++k) sum[t[k]] += n;
    }
    std::vector<glm::vec3> out(sum.size());
    for (size_t i = 0; i < sum.size(); ++i) {
        const double len = glm::length(sum[i]);
        out[i] = len > 0.0 ? glm::vec3(sum[i] / len) : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    return out;
}

}  // namespace

MeshRenderer::MeshRenderer(const libtrace::Mesh& mesh, const glm::dvec3& center)
    : gl_(std::make_unique<Gl>()), center_(center), triangles_(mesh.triangleCount()) {
    // One draw's index count is a GLsizei: the most a single instanced draw can take.
    if (mesh.triangleCount() > size_t(std::numeric_limits<GLsizei>::max() / 3))
        throw libbake::Error(libbake::ErrorCode::TooLarge, "",
                             "the mesh's " + std::to_string(mesh.triangleCount()) +
                                 " triangles are more than one OpenGL draw takes");
    Gl& g = *gl_;
    g.program = linkProgram(kMeshVert, "mesh.vert", kMeshFrag, "mesh.frag", "mesh shaders");
    const size_t n = mesh.vertexCount();
    const std::vector<glm::vec3> normals = mesh.normals.size() == n ? mesh.normals : vertexNormals(mesh);
    // Each vertex's colour: its vertex colour times the base colour factor of the first triangle using it.
    std::vector<glm::vec4> colors(n, glm::vec4(-1.0f));
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const uint32_t mi = t < mesh.triangle_material.size() ? mesh.triangle_material[t] : 0;
        const glm::vec4 factor = mi < mesh.materials.size() ? mesh.materials[mi].base_color_factor : glm::vec4(1.0f);
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = mesh.triangles[t][k];
            if (colors[v].x < 0.0f) colors[v] = factor * (mesh.colors.size() == n ? mesh.colors[v] : glm::vec4(1.0f));
        }
    }
    std::vector<float> data;
    data.reserve(n * 10);
    for (size_t i = 0; i < n; ++i) {
        const glm::vec3 p(mesh.positions[i] - center);
        const glm::vec4 c = colors[i].x < 0.0f ? glm::vec4(1.0f) : colors[i];
        const float v[10] = {p.x, p.y, p.z, normals[i].x, normals[i].y, normals[i].z, c.r, c.g, c.b, c.a};
        data.insert(data.end(), v, v + 10);
    }
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &g.vertices);
    glBindBuffer(GL_ARRAY_BUFFER, g.vertices);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
    const GLsizei stride = 10 * sizeof(float);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
    glGenBuffers(1, &g.indices);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.indices);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.triangles.size() * sizeof(glm::uvec3)),
                 mesh.triangles.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &g.instances);
    glBindBuffer(GL_ARRAY_BUFFER, g.instances);
    for (int c = 0; c < 4; ++c) {
        glEnableVertexAttribArray(GLuint(3 + c));
        glVertexAttribPointer(GLuint(3 + c), 4, GL_FLOAT, GL_FALSE, 16 * sizeof(float),
                              reinterpret_cast<void*>(size_t(c) * 4 * sizeof(float)));
        glVertexAttribDivisor(GLuint(3 + c), 1);
    }
    glBindVertexArray(0);
    if (glGetError() != GL_NO_ERROR)
        throw libbake::Error(libbake::ErrorCode::TooLarge, "",
                             "the mesh's " + std::to_string(mesh.triangleCount()) +
                                 " triangles do not fit this OpenGL's buffers");
}

MeshRenderer::~MeshRenderer() = default;

PreviewFrame MeshRenderer::render(const libtrace::Camera& cam, const std::vector<Instance>& instances,
                                  const RenderOptions& o, const ImpostorRenderer& impostors) {
    if (!o.instance_culling) return render(cam, instances, o);
    std::vector<Instance> frame0 = instances;
    for (Instance& in : frame0) in.frame = 0;
    PreviewFrame counts;
    PreviewFrame f = render(cam, impostors.drawnInstances(cam, frame0, o, &counts), o);
    f.seconds += counts.cull_seconds;
    f.gpu_seconds += counts.cull_seconds;
    f.cull_seconds = counts.cull_seconds;
    f.instances = counts.instances;
    f.culled_off_screen = counts.culled_off_screen;
    f.culled_hidden = counts.culled_hidden;
    return f;
}

PreviewFrame MeshRenderer::render(const libtrace::Camera& cam, const std::vector<Instance>& instances,
                                  const RenderOptions& o) {
    Gl& g = *gl_;
    const int w = cam.width, h = cam.height;
    g.targets.begin(w, h);
    // Front to back, as the impostors are drawn; positions are relative to the centre.
    const GLsizei count = bindInstancedDraw(g.program, g.vao, g.instances, cam, instances, center_,
                                            glm::translate(glm::dmat4(1.0), center_), o);
    if (o.colour_only) beginColourOnly();
    const auto t0 = std::chrono::steady_clock::now();
    GpuTimer timer;
    glDrawElementsInstanced(GL_TRIANGLES, GLsizei(triangles_ * 3), GL_UNSIGNED_INT, nullptr, count);
    const double gpu_seconds = timer.stop();
    glFinish();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.colour_only) endColourOnly(g.targets.colors());
    if (GLenum e = glGetError(); e != GL_NO_ERROR) glFail("triangle draw failed (error " + std::to_string(e) + ")");
    PreviewFrame out = g.targets.read(o.background);
    out.seconds = seconds;
    out.gpu_seconds = gpu_seconds;
    return out;
}

void compositeByDepth(PreviewFrame& f, const PreviewFrame& g) {
    if (f.depth.size() != g.depth.size() || f.frame.width != g.frame.width)
        throw libbake::Error(libbake::ErrorCode::Internal, "", "compositeByDepth: pictures of different sizes");
    for (size_t i = 0; i < f.depth.size(); ++i) {
        if (!(g.depth[i] < f.depth[i])) continue;
        f.depth[i] = g.depth[i];
        for (int c = 0; c < 4; ++c) f.rgba[i * 4 + size_t(c)] = g.rgba[i * 4 + size_t(c)];
        f.frame.covered[i] = g.frame.covered[i];
        f.frame.distance[i] = g.frame.distance[i];
        f.frame.normal[i] = g.frame.normal[i];
        f.frame.color[i] = g.frame.color[i];
        f.frame.albedo[i] = g.frame.albedo[i];
        if (i < f.levels.size()) f.levels[i] = kNoLevel;  // drawn by g, not by an impostor's march
    }
}

}  // namespace libpreview
