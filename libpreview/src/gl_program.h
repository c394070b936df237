// Shader programs for the preview's renderers (impostors and triangles): compile, link, fail with the log.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <glm/glm.hpp>
#include <string>
#include <utility>
#include <vector>

#include "libbake/error.h"
#include "libpreview/impostor_renderer.h"

namespace libpreview {

[[noreturn]] inline void glFail(const std::string& what) {
    throw libbake::Error(libbake::ErrorCode::Internal, "", "OpenGL: " + what);
}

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

// The instances nearest first (by the distance from the eye to where each puts `center`), so that nearer
// ones fill the depth buffer first.
inline std::vector<const Instance*> frontToBack(const std::vector<Instance>& instances, const glm::dvec3& center,
                                                const glm::dvec3& eye) {
    std::vector<std::pair<double, const Instance*>> order;
    order.reserve(instances.size());
    for (const Instance& in : instances)
        order.push_back({glm::length(glm::dvec3(in.model * glm::dvec4(center, 1.0)) - eye), &in});
    std::sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<const Instance*> out;
    out.reserve(order.size());
    for (const auto& o : order) out.push_back(o.second);
    return out;
}

}  // namespace libpreview
