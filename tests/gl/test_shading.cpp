// One shading source for both renderers: libtrace/shading.glsl evaluated as C++ (libtrace::glsl, what the
// reference renderer calls) and as GLSL on the GL the preview uses (OSMesa), over a grid of directions.
#include "gl/gl_api.h"  // libpreview's GL entry points (loaded by GlContext)
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "libpreview/gl_context.h"
#include "libtrace/reference_render.h"
#include "libtrace/shading.h"

namespace {

std::string readSource(const std::string& rel) {
    std::ifstream f(std::string(IMPOSTOR_SOURCE_DIR) + "/" + rel);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

GLuint compile(GLenum type, const std::string& src) {
    const GLuint s = glCreateShader(type);
    const char* p = src.c_str();
    glShaderSource(s, 1, &p, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    char log[4096] = {0};
    if (!ok) glGetShaderInfoLog(s, sizeof log, nullptr, log);
    EXPECT_TRUE(ok) << log;
    return s;
}

// The grid: W x H directions over the sphere (azimuth x elevation) plus the six axes in the first row.
std::vector<glm::vec3> directions(int w, int h) {
    std::vector<glm::vec3> d(size_t(w) * size_t(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double az = (x + 0.5) / w * 2.0 * M_PI, el = ((y + 0.5) / h - 0.5) * M_PI;
            d[size_t(y * w + x)] = glm::vec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
        }
    const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int k = 0; k < 6; ++k) d[size_t(k)] = axes[k];
    return d;
}

const glm::vec3 kAlbedo(0.9f, 0.5f, 0.2f), kLight = glm::normalize(glm::vec3(0.4f, 0.8f, 0.45f));

}  // namespace

TEST(Shading, GlslAndCppEvaluateTheSameSource) {
    const int W = 96, H = 48;
    libpreview::GlContext gl(W, H);
    const std::vector<glm::vec3> dirs = directions(W, H);
    // Directions in as a float texture, so both languages start from the same bits.
    GLuint in_tex, out_tex[2], fbo, vao;
    glGenTextures(1, &in_tex);
    glBindTexture(GL_TEXTURE_2D, in_tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, W, H, 0, GL_RGB, GL_FLOAT, dirs.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);  // complete without mip levels
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenTextures(2, out_tex);
    for (int k = 0; k < 2; ++k) {
        glBindTexture(GL_TEXTURE_2D, out_tex[k]);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, W, H);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GLenum(GL_COLOR_ATTACHMENT0 + k), GL_TEXTURE_2D, out_tex[k], 0);
    }
    const GLenum draw[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, draw);
    ASSERT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
    const std::string vs = "#version 450 core\nvoid main() { vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);"
                           " gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }\n";
    const std::string fs = "#version 450 core\n" + readSource("libtrace/include/libtrace/shading.glsl") +
                           "\nuniform sampler2D uDirs;\nlayout(location = 0) out vec4 out0;\n"
                           "layout(location = 1) out vec4 out1;\nvoid main() {\n"
                           "    vec3 d = texelFetch(uDirs, ivec2(gl_FragCoord.xy), 0).xyz;\n"
                           "    out0 = vec4(proceduralEnvironment(d), schlick(d.z));\n"
                           "    out1 = vec4(equirectUv(d), lambert(vec3(0.9f, 0.5f, 0.2f), d,"
                           " normalize(vec3(0.4f, 0.8f, 0.45f)), 0.25f).xy);\n}\n";
    const GLuint prog = glCreateProgram();
    glAttachShader(prog, compile(GL_VERTEX_SHADER, vs));
    glAttachShader(prog, compile(GL_FRAGMENT_SHADER, fs));
    glLinkProgram(prog);
    GLint linked = 0;
    glGetProgramiv(prog, GL_LINK_STATUS, &linked);
    ASSERT_TRUE(linked);
    glUseProgram(prog);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, in_tex);
    glUniform1i(glGetUniformLocation(prog, "uDirs"), 0);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glViewport(0, 0, W, H);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    std::vector<glm::vec4> o0(dirs.size()), o1(dirs.size());
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, o0.data());
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, o1.data());
    ASSERT_EQ(glGetError(), GLenum(GL_NO_ERROR));

    size_t checker_cells = 0, checker_differ = 0;
    double env_err = 0.0, uv_err = 0.0, lambert_err = 0.0, schlick_err = 0.0;
    for (size_t i = 0; i < dirs.size(); ++i) {
        const glm::vec3 d = dirs[i];
        const glm::vec3 env = libtrace::glsl::proceduralEnvironment(d);
        const glm::vec2 uv = libtrace::glsl::equirectUv(d);
        const glm::vec3 lit = libtrace::glsl::lambert(kAlbedo, d, kLight, 0.25f);
        EXPECT_EQ(env, libtrace::environment(d)) << "the reference renderer calls the shared source";
        if (d.y < 0.0f) {
            // Checker cells: the same cell unless a direction lies on a cell edge within the two atan's
            // rounding (llvmpipe's and libm's differ in the last bits).
            ++checker_cells;
            checker_differ += glm::vec3(o0[i]) != env;
        } else {
            env_err = std::max(env_err, double(glm::length(glm::vec3(o0[i]) - env)));
        }
        if (std::abs(uv.x - 0.5f) < 0.499f) uv_err = std::max(uv_err, double(glm::length(glm::vec2(o1[i]) - uv)));
        lambert_err = std::max(lambert_err, double(std::abs(o1[i].z - lit.x) + std::abs(o1[i].w - lit.y)));
        schlick_err = std::max(schlick_err, double(std::abs(o0[i].w - libtrace::glsl::schlick(d.z))));
    }
    std::printf("shading.glsl, GLSL against C++ over %zu directions: sky %.2g, equirect uv %.2g, Lambert %.2g, "
                "Schlick %.2g; checker cells differing %zu of %zu\n",
                dirs.size(), env_err, uv_err, lambert_err, schlick_err, checker_differ, checker_cells);
    EXPECT_LT(env_err, 1e-5);
    EXPECT_LT(uv_err, 1e-4);  // llvmpipe's atan and acos are approximations: 5e-5 measured, 0.4 texel of 8192
    EXPECT_LT(lambert_err, 1e-5);
    EXPECT_LT(schlick_err, 1e-5);
    EXPECT_LE(checker_differ, checker_cells / 200);  // at most 0.5 %: cell edges only
    glDeleteProgram(prog);
    glDeleteTextures(1, &in_tex);
    glDeleteTextures(2, out_tex);
    glDeleteFramebuffers(1, &fbo);
    glDeleteVertexArrays(1, &vao);
}
