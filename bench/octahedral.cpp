#include "octahedral.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <string>

#include "gl/gl_program.h"  // libpreview's GL helpers
#include "libbake/block_compression.h"
#include "libbake/encoding.h"
#include "libbake/error.h"
#include "libtrace/reference_render.h"
#include "octahedral_shaders.h"  // generated: kOctahedralVert, kOctahedralFrag

namespace octahedral {

const char* layoutName(Layout layout) { return layout == Layout::Hemi ? "hemi" : "full"; }

namespace {

double signOf(double x) { return x >= 0.0 ? 1.0 : -1.0; }

}  // namespace

glm::dvec2 encode(const glm::dvec3& dir, Layout layout) {
    glm::dvec3 d = dir;
    if (layout == Layout::Hemi) {
        if (d.y < 0.0) {
            d.y = 0.0;
            if (std::abs(d.x) + std::abs(d.z) < 1e-9) d = glm::dvec3(0.0, 0.0, 1.0);
        }
        const glm::dvec3 p = d / (std::abs(d.x) + std::abs(d.y) + std::abs(d.z));
        return {p.x + p.z, p.x - p.z};
    }
    const glm::dvec3 p = d / (std::abs(d.x) + std::abs(d.y) + std::abs(d.z));
    if (p.y >= 0.0) return {p.x, p.z};
    return {(1.0 - std::abs(p.z)) * signOf(p.x), (1.0 - std::abs(p.x)) * signOf(p.z)};
}

glm::dvec3 decode(const glm::dvec2& g, Layout layout) {
    if (layout == Layout::Hemi) {
        const double x = 0.5 * (g.x + g.y), z = 0.5 * (g.x - g.y);
        return glm::normalize(glm::dvec3(x, std::max(0.0, 1.0 - std::abs(x) - std::abs(z)), z));
    }
    double x = g.x, z = g.y;
    const double y = 1.0 - std::abs(x) - std::abs(z);
    if (y < 0.0) {
        const double fx = (1.0 - std::abs(z)) * signOf(x), fz = (1.0 - std::abs(x)) * signOf(z);
        x = fx;
        z = fz;
    }
    return glm::normalize(glm::dvec3(x, y, z));
}

glm::dvec3 frameDirection(int i, int j, const Settings& s) {
    const double n1 = double(s.grid - 1);
    return decode({2.0 * i / n1 - 1.0, 2.0 * j / n1 - 1.0}, s.layout);
}

namespace {

// Spreads colour, normal and height from covered texels into `steps` rings of empty ones (alpha stays 0),
// within one frame of `frame` x `frame` texels at (x0, y0) of an atlas `size` wide.
void dilate(Atlas& a, int x0, int y0, int frame, int steps) {
    const int size = a.size();
    std::vector<uint8_t> filled(size_t(frame) * size_t(frame));
    for (int y = 0; y < frame; ++y)
        for (int x = 0; x < frame; ++x)
            filled[size_t(y) * size_t(frame) + size_t(x)] = a.albedo[(size_t(y0 + y) * size_t(size) + size_t(x0 + x)) * 4 + 3] > 0;
    for (int step = 0; step < steps; ++step) {
        std::vector<uint8_t> next = filled;
        for (int y = 0; y < frame; ++y)
            for (int x = 0; x < frame; ++x) {
                if (filled[size_t(y) * size_t(frame) + size_t(x)]) continue;
                int sum[7] = {0, 0, 0, 0, 0, 0, 0}, count = 0;
                const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
                for (int k = 0; k < 4; ++k) {
                    if (nx[k] < 0 || ny[k] < 0 || nx[k] >= frame || ny[k] >= frame) continue;
                    if (!filled[size_t(ny[k]) * size_t(frame) + size_t(nx[k])]) continue;
                    const size_t q = (size_t(y0 + ny[k]) * size_t(size) + size_t(x0 + nx[k])) * 4;
                    for (int c = 0; c < 3; ++c) sum[c] += a.albedo[q + size_t(c)];
                    for (int c = 0; c < 4; ++c) sum[3 + c] += a.normal_depth[q + size_t(c)];
                    ++count;
                }
                if (!count) continue;
                const size_t p = (size_t(y0 + y) * size_t(size) + size_t(x0 + x)) * 4;
                for (int c = 0; c < 3; ++c) a.albedo[p + size_t(c)] = uint8_t(sum[c] / count);
                for (int c = 0; c < 4; ++c) a.normal_depth[p + size_t(c)] = uint8_t(sum[3 + c] / count);
                next[size_t(y) * size_t(frame) + size_t(x)] = 1;
            }
        filled.swap(next);
    }
}

}  // namespace

Atlas bake(const libtrace::Mesh& mesh, const glm::dvec3& center, double radius, const Settings& s) {
    if (s.grid < 2 || s.atlas < s.grid)
        throw libbake::Error(libbake::ErrorCode::Usage, "", "octahedral: a grid of at least 2 x 2 frames, each a pixel or more");
    Atlas a;
    a.settings = s;
    a.center = center;
    a.radius = radius;
    a.frame_px = s.atlas / s.grid;
    const int size = a.size(), f = a.frame_px;
    a.albedo.assign(size_t(size) * size_t(size) * 4, 0);
    a.normal_depth.assign(size_t(size) * size_t(size) * 4, 128);
    a.basis.resize(size_t(s.grid) * size_t(s.grid) * 3);
    const libtrace::Scene scene(mesh, libtrace::Placement{center, 1.0 / radius, glm::dvec3(0.0)});
    libtrace::Lighting lighting;
    for (int j = 0; j < s.grid; ++j)
        for (int i = 0; i < s.grid; ++i) {
            const glm::dvec3 dir = frameDirection(i, j, s);
            libtrace::Camera cam;
            const double distance = 2.0 * radius;
            cam.eye = center + dir * distance;
            cam.target = center;
            cam.ortho = true;
            cam.ortho_height = 2.0 * radius;
            cam.width = cam.height = f;
            cam.near_plane = distance * 1e-3;
            cam.far_plane = distance * 10.0;
            glm::dvec3 right, up, forward;
            cam.basis(right, up, forward);
            const size_t k = size_t(j) * size_t(s.grid) + size_t(i);
            a.basis[k * 3] = glm::vec3(right);
            a.basis[k * 3 + 1] = glm::vec3(up);
            a.basis[k * 3 + 2] = glm::vec3(-forward);
            const libtrace::GBuffer pic = libtrace::renderReference(scene, cam, lighting);
            for (int y = 0; y < f; ++y)
                for (int x = 0; x < f; ++x) {
                    const size_t src = size_t(y) * size_t(f) + size_t(x);
                    if (!pic.covered[src]) continue;
                    const size_t dst = (size_t(j * f + y) * size_t(size) + size_t(i * f + x)) * 4;
                    for (int c = 0; c < 3; ++c) {
                        a.albedo[dst + size_t(c)] = libbake::toUnorm8(libbake::linearToSrgb(pic.albedo[src][c]));
                        a.normal_depth[dst + size_t(c)] = libbake::toUnorm8(pic.normal[src][c] * 0.5f + 0.5f);
                    }
                    a.albedo[dst + 3] = 255;
                    const double height = std::clamp((distance - double(pic.distance[src])) / radius, -1.0, 1.0);
                    a.normal_depth[dst + 3] = libbake::toUnorm8(float(height * 0.5 + 0.5));
                }
            dilate(a, i * f, j * f, f, s.dilate);
        }
    return a;
}

struct Renderer::Gl {
    GLuint program = 0, vao = 0, corners = 0, instances = 0;
    GLuint albedo = 0, normal_depth = 0, basis = 0;
    libpreview::SurfaceTargets targets{true};
    int grid = 0, frame_px = 0;
    float radius = 1.0f;
    bool hemi = false;

    ~Gl() {
        GLuint tex[] = {albedo, normal_depth, basis};
        glDeleteTextures(3, tex);
        GLuint bufs[] = {corners, instances};
        glDeleteBuffers(2, bufs);
        if (vao) glDeleteVertexArrays(1, &vao);
        if (program) glDeleteProgram(program);
    }
};

namespace {

GLuint texture2d(GLenum internal, int w, int h, GLenum format, GLenum type, const void* data, bool linear) {
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, internal, w, h);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, format, type, data);
    const GLint filter = linear ? GL_LINEAR : GL_NEAREST;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return tex;
}

}  // namespace

Atlas blockCompressed(const Atlas& atlas) {
    Atlas out = atlas;
    const int n = atlas.size();
    const uint32_t format = uint32_t(libbake::VkFormat::BC3_SRGB_BLOCK);  // the same blocks as BC3_UNORM's
    out.gpu_bytes = 0;
    for (std::vector<uint8_t>* texels : {&out.albedo, &out.normal_depth}) {
        const std::vector<uint8_t> blocks = libbake::compressBlocks(texels->data(), n, n, format);
        out.gpu_bytes += blocks.size();
        *texels = libbake::decompressBlocks(blocks.data(), n, n, format);
    }
    return out;
}

Renderer::Renderer(const Atlas& atlas) : gl_(std::make_unique<Gl>()), center_(atlas.center) {
    Gl& g = *gl_;
    g.program = libpreview::linkProgram(kOctahedralVert, "octahedral.vert", kOctahedralFrag, "octahedral.frag",
                                        "octahedral shaders");
    g.grid = atlas.settings.grid;
    g.frame_px = atlas.frame_px;
    g.radius = float(atlas.radius);
    g.hemi = atlas.settings.layout == Layout::Hemi;
    const int size = atlas.size();
    g.albedo = texture2d(GL_SRGB8_ALPHA8, size, size, GL_RGBA, GL_UNSIGNED_BYTE, atlas.albedo.data(), true);
    g.normal_depth = texture2d(GL_RGBA8, size, size, GL_RGBA, GL_UNSIGNED_BYTE, atlas.normal_depth.data(), true);
    std::vector<glm::vec4> basis;
    for (const glm::vec3& v : atlas.basis) basis.emplace_back(v, 0.0f);
    g.basis = texture2d(GL_RGBA32F, 3, g.grid * g.grid, GL_RGBA, GL_FLOAT, basis.data(), false);
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    const float corners[8] = {-1, -1, 1, -1, -1, 1, 1, 1};
    glGenBuffers(1, &g.corners);
    glBindBuffer(GL_ARRAY_BUFFER, g.corners);
    glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glGenBuffers(1, &g.instances);
    glBindBuffer(GL_ARRAY_BUFFER, g.instances);
    for (int c = 0; c < 4; ++c) {
        glEnableVertexAttribArray(GLuint(1 + c));
        glVertexAttribPointer(GLuint(1 + c), 4, GL_FLOAT, GL_FALSE, 16 * sizeof(float),
                              reinterpret_cast<void*>(size_t(c) * 4 * sizeof(float)));
        glVertexAttribDivisor(GLuint(1 + c), 1);
    }
    glBindVertexArray(0);
    if (GLenum e = glGetError(); e != GL_NO_ERROR)
        libpreview::glFail("octahedral atlas upload failed (error " + std::to_string(e) + ")");
}

Renderer::~Renderer() = default;

libpreview::PreviewFrame Renderer::render(const libtrace::Camera& cam, const std::vector<libpreview::Instance>& instances,
                                          const libpreview::RenderOptions& o) {
    Gl& g = *gl_;
    g.targets.begin(cam.width, cam.height);
    const GLsizei count = libpreview::bindInstancedDraw(g.program, g.vao, g.instances, cam, instances, center_,
                                                        glm::dmat4(1.0), o);
    auto loc = [&](const char* name) { return glGetUniformLocation(g.program, name); };
    glUniform3fv(loc("uCenter"), 1, glm::value_ptr(glm::vec3(center_)));
    glUniform1f(loc("uRadius"), g.radius);
    glUniform1i(loc("uGrid"), g.grid);
    glUniform1i(loc("uFramePx"), g.frame_px);
    glUniform1i(loc("uHemi"), g.hemi);
    const GLuint tex[3] = {g.albedo, g.normal_depth, g.basis};
    const char* names[3] = {"uAlbedo", "uNormalDepth", "uBasis"};
    for (int k = 0; k < 3; ++k) {
        glActiveTexture(GLenum(GL_TEXTURE0 + k));
        glBindTexture(GL_TEXTURE_2D, tex[k]);
        glUniform1i(loc(names[k]), k);
    }
    if (o.colour_only) libpreview::beginColourOnly();
    const auto t0 = std::chrono::steady_clock::now();
    libpreview::GpuTimer timer;
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, count);
    const double gpu_seconds = timer.stop();
    glFinish();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.colour_only) libpreview::endColourOnly(g.targets.colors());
    if (GLenum e = glGetError(); e != GL_NO_ERROR)
        libpreview::glFail("octahedral draw failed (error " + std::to_string(e) + ")");
    libpreview::PreviewFrame out = g.targets.read(o.background);
    out.seconds = seconds;
    out.gpu_seconds = gpu_seconds;
    return out;
}

}  // namespace octahedral
