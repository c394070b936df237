// Shader programs for the preview's renderers (impostors and triangles): compile, link, fail with the log.
#pragma once

#include "gl/gl_api.h"  // the GL entry points, loaded from the context

#include <algorithm>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <string>
#include <utility>
#include <vector>

#include "libbake/encoding.h"
#include "libbake/error.h"
#include "libpreview/impostor_renderer.h"

namespace libpreview {

[[noreturn]] inline void glFail(const std::string& what) {
    throw libbake::Error(libbake::ErrorCode::Internal, "", "OpenGL: " + what);
}

// A GL_TIME_ELAPSED query from construction to stop(): the time the GL says the draws in between took (a
// GPU's own clock; llvmpipe's is the CPU's).
class GpuTimer {
  public:
    GpuTimer() {
        glGenQueries(1, &query_);
        glBeginQuery(GL_TIME_ELAPSED, query_);
    }
    ~GpuTimer() {
        if (running_) glEndQuery(GL_TIME_ELAPSED);
        glDeleteQueries(1, &query_);
    }
    GpuTimer(const GpuTimer&) = delete;
    GpuTimer& operator=(const GpuTimer&) = delete;
    double stop() {  // seconds; waits for the result
        glEndQuery(GL_TIME_ELAPSED);
        running_ = false;
        GLuint64 ns = 0;
        glGetQueryObjectui64v(query_, GL_QUERY_RESULT, &ns);
        return double(ns) * 1e-9;
    }

  private:
    GLuint query_ = 0;
    bool running_ = true;
};

inline GLuint compileShader(GLenum type, const char* src, const char* name) {
    GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        glDeleteShader(s);
        glFail(std::string(name) + " does not compile: " + log);
    }
    return s;
}

// Links a vertex and a fragment shader (both deleted here); `what` names them in the error.
inline GLuint linkProgram(const char* vert, const char* vert_name, const char* frag, const char* frag_name,
                          const char* what) {
    GLuint vs = compileShader(GL_VERTEX_SHADER, vert, vert_name);
    GLuint fs = compileShader(GL_FRAGMENT_SHADER, frag, frag_name);
    GLuint p = glCreateProgram();
    glAttachShader(p, vs);
    glAttachShader(p, fs);
    glLinkProgram(p);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetProgramInfoLog(p, sizeof log, nullptr, log);
        glDeleteProgram(p);
        glFail(std::string(what) + " do not link: " + log);
    }
    return p;
}

// A w x h texture of `internal` format attached to the bound framebuffer at `attachment`.
inline GLuint attachTexture(GLenum internal, GLenum attachment, int w, int h) {
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, internal, w, h);
    glFramebufferTexture2D(GL_FRAMEBUFFER, attachment, GL_TEXTURE_2D, tex, 0);
    return tex;
}

// Binds framebuffer `fbo` (w x h), clears its first `colors` attachments to 0 and its depth to 1, and
// sets the depth test every draw of the preview uses.
inline void beginFrame(GLuint fbo, int w, int h, int colors) {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, w, h);
    const float zero[4] = {0, 0, 0, 0};
    for (int k = 0; k < colors; ++k) glClearBufferfv(GL_COLOR, k, zero);
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
}

// The colour attachments in order: glDrawBuffers' list for a framebuffer's first N.
inline constexpr GLenum kColorAttachments[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                                               GL_COLOR_ATTACHMENT3, GL_COLOR_ATTACHMENT4};

// RenderOptions::colour_only: beginFrame's clears are finished here, outside the timed draw, and the colour
// and depth are cleared again (as a game's frame clears them) for a draw into the colour target alone.
// endColourOnly sets the framebuffer's first `colors` draw buffers back.
inline void beginColourOnly() {
    glFinish();
    const float zero[4] = {0, 0, 0, 0}, one = 1.0f;
    glClearBufferfv(GL_COLOR, 0, zero);
    glClearBufferfv(GL_DEPTH, 0, &one);
    const GLenum draw = GL_COLOR_ATTACHMENT0;
    glDrawBuffers(1, &draw);
}
inline void endColourOnly(int colors) { glDrawBuffers(colors, kColorAttachments); }

// The instances nearest first (by where each puts `center`), so that nearer ones fill the depth buffer first.
inline std::vector<const Instance*> frontToBack(const std::vector<Instance>& instances, const glm::dvec3& center,
                                                const libtrace::Camera& cam) {
    // Perspective: by the distance from the eye; orthographic: by the view-axis depth (the eye is only a
    // point of its plane, and the distance from it puts an instance at the picture's edge behind one in
    // the middle at the same depth).
    glm::dvec3 right, up, forward;
    cam.basis(right, up, forward);
    std::vector<std::pair<double, const Instance*>> order;
    order.reserve(instances.size());
    for (const Instance& in : instances) {
        const glm::dvec3 c = glm::dvec3(in.model * glm::dvec4(center, 1.0)) - cam.eye;
        order.push_back({cam.ortho ? glm::dot(c, forward) : glm::length(c), &in});
    }
    std::sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<const Instance*> out;
    out.reserve(order.size());
    for (const auto& o : order) out.push_back(o.second);
    return out;
}

// What the triangle renderer and the octahedral baseline (bench/) do before a draw: binds `vao` and
// `program`, uploads the instances' transforms into `buffer` (front to back, relative to the eye, each
// times `local` on the right; the eye and the centre taken out in double) and sets the camera and light
// uniforms they share (uViewProj for eye-relative positions, uViewDir, uOrtho, uLight, uAmbient). Returns
// the instance count to draw.
inline GLsizei bindInstancedDraw(GLuint program, GLuint vao, GLuint buffer, const libtrace::Camera& cam,
                                 const std::vector<Instance>& instances, const glm::dvec3& centre,
                                 const glm::dmat4& local, const RenderOptions& o) {
    const std::vector<const Instance*> order = frontToBack(instances, centre, cam);
    std::vector<float> models;
    models.reserve(order.size() * 16);
    for (const Instance* in : order) {
        const glm::mat4 m(glm::translate(glm::dmat4(1.0), -cam.eye) * in->model * local);
        models.insert(models.end(), glm::value_ptr(m), glm::value_ptr(m) + 16);
    }
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(models.size() * sizeof(float)), models.data(), GL_STREAM_DRAW);
    glUseProgram(program);
    glm::dvec3 right, up, forward;
    cam.basis(right, up, forward);
    const glm::mat4 vp(cam.projection() * cam.view() * glm::translate(glm::dmat4(1.0), cam.eye));
    glUniformMatrix4fv(glGetUniformLocation(program, "uViewProj"), 1, GL_FALSE, glm::value_ptr(vp));
    glUniform3fv(glGetUniformLocation(program, "uViewDir"), 1, glm::value_ptr(glm::vec3(forward)));
    glUniform1i(glGetUniformLocation(program, "uOrtho"), cam.ortho);
    glUniform3fv(glGetUniformLocation(program, "uLight"), 1, glm::value_ptr(glm::normalize(o.lighting.light_dir)));
    glUniform1f(glGetUniformLocation(program, "uAmbient"), o.lighting.ambient);
    return GLsizei(order.size());
}

// The framebuffer the triangle renderer and the octahedral baseline (bench/) draw into: colour (sRGB
// RGBA8), surface (distance from the eye, world normal: RGBA32F), optionally linear albedo (RGBA32F), and
// depth; (re)allocated when the size changes.
struct SurfaceTargets {
    bool with_albedo = false;
    GLuint fbo = 0, color = 0, surface = 0, albedo = 0, zbuffer = 0;
    int w = 0, h = 0;

    explicit SurfaceTargets(bool albedo_target) : with_albedo(albedo_target) {}
    ~SurfaceTargets() { release(); }
    SurfaceTargets(const SurfaceTargets&) = delete;
    SurfaceTargets& operator=(const SurfaceTargets&) = delete;

    int colors() const { return with_albedo ? 3 : 2; }
    void release() {
        GLuint tex[] = {color, surface, albedo, zbuffer};
        glDeleteTextures(4, tex);  // zero names are ignored
        if (fbo) glDeleteFramebuffers(1, &fbo);
        fbo = color = surface = albedo = zbuffer = 0;
    }
    // Binds it at width x height, cleared (beginFrame).
    void begin(int width, int height) {
        if (!fbo || width != w || height != h) {
            release();
            w = width;
            h = height;
            glGenFramebuffers(1, &fbo);
            glBindFramebuffer(GL_FRAMEBUFFER, fbo);
            color = attachTexture(GL_RGBA8, GL_COLOR_ATTACHMENT0, w, h);
            surface = attachTexture(GL_RGBA32F, GL_COLOR_ATTACHMENT1, w, h);
            if (with_albedo) albedo = attachTexture(GL_RGBA32F, GL_COLOR_ATTACHMENT2, w, h);
            zbuffer = attachTexture(GL_DEPTH_COMPONENT32F, GL_DEPTH_ATTACHMENT, w, h);
            glDrawBuffers(colors(), kColorAttachments);
            if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) glFail("framebuffer incomplete");
        }
        beginFrame(fbo, w, h, colors());
    }
    // The last draw, rows flipped (GL's row 0 is the bottom): rgba over `background` where nothing was
    // drawn (alpha 0 in the colour target), window depth, and the frame's covered, distance, normal, colour
    // (and albedo when it has that target).
    PreviewFrame read(const glm::vec3& background) const {
        const size_t n = size_t(w) * size_t(h);
        std::vector<uint8_t> rgba(n * 4);
        std::vector<float> surf(n * 4), depth(n), alb(with_albedo ? n * 4 : 0);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glReadBuffer(GL_COLOR_ATTACHMENT0);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
        glReadBuffer(GL_COLOR_ATTACHMENT1);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, surf.data());
        if (with_albedo) {
            glReadBuffer(GL_COLOR_ATTACHMENT2);
            glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, alb.data());
        }
        glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
        PreviewFrame out;
        out.frame.resize(w, h);
        out.rgba.resize(n * 4);
        out.depth.resize(n);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const size_t src = size_t(h - 1 - y) * size_t(w) + size_t(x), dst = size_t(y) * size_t(w) + size_t(x);
                out.depth[dst] = depth[src];
                const bool hit = rgba[src * 4 + 3] > 0;
                out.rgba[dst * 4 + 3] = 255;
                for (int c = 0; c < 3; ++c)
                    out.rgba[dst * 4 + size_t(c)] =
                        hit ? rgba[src * 4 + size_t(c)] : libbake::toUnorm8(libbake::linearToSrgb(background[c]));
                if (!hit) continue;
                out.frame.covered[dst] = 1;
                out.frame.distance[dst] = surf[src * 4];
                out.frame.normal[dst] = glm::vec3(surf[src * 4 + 1], surf[src * 4 + 2], surf[src * 4 + 3]);
                for (int c = 0; c < 3; ++c)
                    out.frame.color[dst][c] = libbake::srgbToLinear(rgba[src * 4 + size_t(c)] / 255.0f);
                if (with_albedo)
                    out.frame.albedo[dst] = glm::vec4(alb[src * 4], alb[src * 4 + 1], alb[src * 4 + 2], alb[src * 4 + 3]);
            }
        return out;
    }
};

}  // namespace libpreview
