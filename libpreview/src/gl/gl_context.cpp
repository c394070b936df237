#define GL_GLEXT_PROTOTYPES 1
#include "libpreview/gl_context.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <cstdlib>
#include <vector>

#include "libbake/error.h"

namespace libpreview {

struct GlContext::Impl {
    OSMesaContext ctx = nullptr;
    std::vector<unsigned char> buffer;
};

GlContext::GlContext(int width, int height) : impl_(std::make_unique<Impl>()) {
    if (std::getenv("IMPOSTOR_NO_GL"))  // lets tests and users check the error path on any machine
        throw libbake::Error(libbake::ErrorCode::GlUnavailable, "", "OpenGL disabled by IMPOSTOR_NO_GL");
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           4,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           5,
                           0};
    impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!impl_->ctx)
        throw libbake::Error(libbake::ErrorCode::GlUnavailable, "",
                             "cannot create an OSMesa OpenGL 4.5 core context (is libosmesa6 installed?)");
    // The default framebuffer is only needed to make the context current; rendering goes to an FBO.
    (void)width;
    (void)height;
    impl_->buffer.assign(4 * 4 * 4, 0);
    if (!OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, 4, 4)) {
        OSMesaDestroyContext(impl_->ctx);
        impl_->ctx = nullptr;
        throw libbake::Error(libbake::ErrorCode::GlUnavailable, "", "cannot make the OSMesa context current");
    }
}

GlContext::~GlContext() {
    if (impl_ && impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

std::string GlContext::renderer() const {
    auto str = [](GLenum e) {
        const GLubyte* s = glGetString(e);
        return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    return str(GL_RENDERER) + ", " + str(GL_VERSION);
}

int GlContext::maxSize() const {
    GLint tex = 0, rb = 0, vp[2] = {0, 0};
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &tex);
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb);
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, vp);
    int m = tex;
    if (rb > 0 && rb < m) m = rb;
    if (vp[0] > 0 && vp[0] < m) m = vp[0];
    if (vp[1] > 0 && vp[1] < m) m = vp[1];
    return m;
}

}  // namespace libpreview
