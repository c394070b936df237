// The GLSL ES 3.00 shaders a port compiles (build/libpreview/es/, from es_header.glsl and the same sources as
// the preview's), compiled and linked by a real OpenGL ES driver: Mesa's, through an EGL context without a
// surface. glslangValidator (ctest -L shaders) checks each stage against the language; this checks what only
// a driver does: the stages link (the vertex outputs meet the fragment inputs), the samplers and uniform
// blocks fit its limits, and the two blocks a port binds are there.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string readFile(const std::string& path) {
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// An OpenGL ES 3 context on Mesa's surfaceless platform, and the entry points the checks call.
struct EsContext {
    std::string why;  // empty when it is current
    PFNGLCREATESHADERPROC createShader = nullptr;
    PFNGLSHADERSOURCEPROC shaderSource = nullptr;
    PFNGLCOMPILESHADERPROC compileShader = nullptr;
    PFNGLGETSHADERIVPROC getShaderiv = nullptr;
    PFNGLGETSHADERINFOLOGPROC getShaderInfoLog = nullptr;
    PFNGLCREATEPROGRAMPROC createProgram = nullptr;
    PFNGLATTACHSHADERPROC attachShader = nullptr;
    PFNGLLINKPROGRAMPROC linkProgram = nullptr;
    PFNGLGETPROGRAMIVPROC getProgramiv = nullptr;
    PFNGLGETPROGRAMINFOLOGPROC getProgramInfoLog = nullptr;
    PFNGLDELETESHADERPROC deleteShader = nullptr;
    PFNGLDELETEPROGRAMPROC deleteProgram = nullptr;
    PFNGLGETUNIFORMBLOCKINDEXPROC getUniformBlockIndex = nullptr;
    PFNGLGETSTRINGPROC getString = nullptr;

    EsContext() {
        void* lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            why = "no libEGL.so.1";
            return;
        }
        auto getProc = reinterpret_cast<PFNEGLGETPROCADDRESSPROC>(dlsym(lib, "eglGetProcAddress"));
        auto platformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(getProc("eglGetPlatformDisplayEXT"));
        auto initialize = reinterpret_cast<PFNEGLINITIALIZEPROC>(dlsym(lib, "eglInitialize"));
        auto bindApi = reinterpret_cast<PFNEGLBINDAPIPROC>(dlsym(lib, "eglBindAPI"));
        auto createContext = reinterpret_cast<PFNEGLCREATECONTEXTPROC>(dlsym(lib, "eglCreateContext"));
        auto makeCurrent = reinterpret_cast<PFNEGLMAKECURRENTPROC>(dlsym(lib, "eglMakeCurrent"));
        if (!platformDisplay || !initialize || !bindApi || !createContext || !makeCurrent) {
            why = "libEGL lacks eglGetPlatformDisplayEXT";
            return;
        }
        EGLDisplay d = platformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
        EGLContext c = EGL_NO_CONTEXT;
        if (d == EGL_NO_DISPLAY || !initialize(d, nullptr, nullptr) || !bindApi(EGL_OPENGL_ES_API) ||
            (c = createContext(d, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs)) == EGL_NO_CONTEXT ||
            !makeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, c)) {
            why = "no OpenGL ES 3 context on Mesa's surfaceless EGL (libegl-mesa0, libgl1-mesa-dri)";
            return;
        }
        auto load = [&](auto& f, const char* name) { f = reinterpret_cast<std::decay_t<decltype(f)>>(getProc(name)); };
        load(createShader, "glCreateShader");
        load(shaderSource, "glShaderSource");
        load(compileShader, "glCompileShader");
        load(getShaderiv, "glGetShaderiv");
        load(getShaderInfoLog, "glGetShaderInfoLog");
        load(createProgram, "glCreateProgram");
        load(attachShader, "glAttachShader");
        load(linkProgram, "glLinkProgram");
        load(getProgramiv, "glGetProgramiv");
        load(getProgramInfoLog, "glGetProgramInfoLog");
        load(deleteShader, "glDeleteShader");
        load(deleteProgram, "glDeleteProgram");
        load(getUniformBlockIndex, "glGetUniformBlockIndex");
        load(getString, "glGetString");
    }

    // Compiles and links the pair: empty on success, else the driver's log.
    std::string link(const std::string& vert, const std::string& frag, GLuint* kept = nullptr) {
        GLuint program = createProgram();
        std::string log;
        for (auto [type, src] : {std::pair{GLenum(GL_VERTEX_SHADER), &vert}, std::pair{GLenum(GL_FRAGMENT_SHADER), &frag}}) {
            GLuint s = createShader(type);
            const char* text = src->c_str();
            shaderSource(s, 1, &text, nullptr);
            compileShader(s);
            GLint ok = 0;
            getShaderiv(s, GL_COMPILE_STATUS, &ok);
            if (!ok) {
                char buf[4096] = {0};
                getShaderInfoLog(s, sizeof buf, nullptr, buf);
                log += std::string(type == GL_VERTEX_SHADER ? "vertex: " : "fragment: ") + buf;
            }
            attachShader(program, s);
            deleteShader(s);
        }
        if (log.empty()) {
            linkProgram(program);
            GLint ok = 0;
            getProgramiv(program, GL_LINK_STATUS, &ok);
            if (!ok) {
                char buf[4096] = {0};
                getProgramInfoLog(program, sizeof buf, nullptr, buf);
                log = std::string("link: ") + buf;
            }
        }
        if (kept && log.empty()) *kept = program;
        else deleteProgram(program);
        return log;
    }
};

// The ES source with a port's defines where es_header.glsl says they go: after the precision statements.
std::string withDefines(const std::string& es, const std::string& defines) {
    const std::string mark = "precision highp usampler2D;\n";
    const size_t at = es.find(mark);
    EXPECT_NE(at, std::string::npos) << "es_header.glsl's last precision statement moved";
    return at == std::string::npos ? es : es.substr(0, at + mark.size()) + defines + es.substr(at + mark.size());
}

}  // namespace

TEST(EsShaders, MesaCompilesAndLinksTheVariantsAPortUses) {
    EsContext es;
    ASSERT_TRUE(es.why.empty()) << es.why;
    std::printf("%s, %s\n", reinterpret_cast<const char*>(es.getString(GL_RENDERER)),
                reinterpret_cast<const char*>(es.getString(GL_VERSION)));
    const std::string dir = IMPOSTOR_ES_SHADER_DIR;
    const std::string vert = readFile(dir + "/impostor.vert"), frag = readFile(dir + "/impostor.frag");
    ASSERT_EQ(vert.rfind("#version 300 es\n", 0), 0u) << dir << "/impostor.vert";
    ASSERT_EQ(frag.rfind("#version 300 es\n", 0), 0u) << dir << "/impostor.frag";
    // As written (the header's defaults: a multi-axis atlas, the hierarchical march, the smooth filter).
    GLuint program = 0;
    EXPECT_EQ(es.link(vert, frag, &program), "");
    if (program) {
        EXPECT_NE(es.getUniformBlockIndex(program, "ImpostorView"), GL_INVALID_INDEX);
        EXPECT_NE(es.getUniformBlockIndex(program, "ImpostorAtlas"), GL_INVALID_INDEX);
        es.deleteProgram(program);
    }
    int linked = 1;
    for (int mode : {0, 1, 2})
        for (int axes : {1, 2, 3})
            for (int march : {0, 1})
                for (int smooth : {0, 1}) {
                    const int shadows = mode == 0 ? 1 : 0, far = march == 0 && axes == 3 ? 1 : 0;
                    const std::string defines =
                        "#define IMPOSTOR_MODE " + std::to_string(mode) + "\n#define IMPOSTOR_SHADOWS " +
                        std::to_string(shadows) + "\n#define IMPOSTOR_SMOOTH " + std::to_string(smooth) +
                        "\n#define IMPOSTOR_AXES " + std::to_string(axes) + "\n#define IMPOSTOR_MARCH " +
                        std::to_string(march) + "\n#define IMPOSTOR_FAR " + std::to_string(far) + "\n";
                    EXPECT_EQ(es.link(withDefines(vert, defines), withDefines(frag, defines)), "") << defines;
                    ++linked;
                }
    EXPECT_EQ(es.link(readFile(dir + "/occluder.vert"), readFile(dir + "/occluder.frag")), "") << "occluder";
    std::printf("%d impostor programs and the occluder pre-pass linked\n", linked);
}
