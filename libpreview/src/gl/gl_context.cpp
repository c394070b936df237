#include "libpreview/gl_context.h"

#include "gl/gl_api.h"  // first: GL's headers with the prototypes that give the pointers their types

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "libbake/error.h"

namespace libpreview {

bool parseGlApi(const std::string& s, GlApi& out) {
    if (s == "auto") out = GlApi::Auto;
    else if (s == "egl") out = GlApi::Egl;
    else if (s == "osmesa") out = GlApi::OsMesa;
    else return false;
    return true;
}

const char* glApiName(GlApi a) {
    switch (a) {
        case GlApi::Egl: return "egl";
        case GlApi::OsMesa: return "osmesa";
        default: return "auto";
    }
}

namespace {

// A library opened once for the process (never closed: drivers do not expect to be unloaded), or null.
void* openLibrary(std::initializer_list<const char*> names) {
    for (const char* n : names)
        if (void* h = dlopen(n, RTLD_NOW | RTLD_LOCAL)) return h;
    return nullptr;
}

// OSMesa's entry points, from libOSMesa at run time (linking it would bind every gl* call to its copy).
struct OsMesaApi {
    decltype(&::OSMesaCreateContextAttribs) createContextAttribs = nullptr;
    decltype(&::OSMesaMakeCurrent) makeCurrent = nullptr;
    decltype(&::OSMesaDestroyContext) destroyContext = nullptr;
    decltype(&::OSMesaGetProcAddress) getProcAddress = nullptr;
    bool ok = false;
};

const OsMesaApi& osmesa() {
    static const OsMesaApi api = [] {
        OsMesaApi a;
        void* h = openLibrary({"libOSMesa.so.8", "libOSMesa.so"});
        if (!h) return a;
        a.createContextAttribs = reinterpret_cast<decltype(a.createContextAttribs)>(dlsym(h, "OSMesaCreateContextAttribs"));
        a.makeCurrent = reinterpret_cast<decltype(a.makeCurrent)>(dlsym(h, "OSMesaMakeCurrent"));
        a.destroyContext = reinterpret_cast<decltype(a.destroyContext)>(dlsym(h, "OSMesaDestroyContext"));
        a.getProcAddress = reinterpret_cast<decltype(a.getProcAddress)>(dlsym(h, "OSMesaGetProcAddress"));
        a.ok = a.createContextAttribs && a.makeCurrent && a.destroyContext && a.getProcAddress;
        return a;
    }();
    return api;
}

void* osmesaProc(const char* name) { return reinterpret_cast<void*>(osmesa().getProcAddress(name)); }

// EGL's entry points, from libEGL (GLVND's, which finds the installed drivers) at run time.
struct EglApi {
    PFNEGLGETPROCADDRESSPROC getProcAddress = nullptr;
    PFNEGLQUERYSTRINGPROC queryString = nullptr;
    PFNEGLGETDISPLAYPROC getDisplay = nullptr;
    PFNEGLINITIALIZEPROC initialize = nullptr;
    PFNEGLBINDAPIPROC bindApi = nullptr;
    PFNEGLCREATECONTEXTPROC createContext = nullptr;
    PFNEGLDESTROYCONTEXTPROC destroyContext = nullptr;
    PFNEGLMAKECURRENTPROC makeCurrent = nullptr;
    PFNEGLGETERRORPROC getError = nullptr;
    PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay = nullptr;  // EGL_EXT_platform_base
    PFNEGLQUERYDEVICESEXTPROC queryDevices = nullptr;              // EGL_EXT_device_enumeration
    PFNEGLQUERYDEVICESTRINGEXTPROC queryDeviceString = nullptr;    // EGL_EXT_device_query
    std::string clientExtensions;
    bool ok = false;
};

const EglApi& egl() {
    static const EglApi api = [] {
        EglApi a;
        void* h = openLibrary({"libEGL.so.1", "libEGL.so"});
        if (!h) return a;
        auto sym = [&](auto& f, const char* name) { f = reinterpret_cast<std::decay_t<decltype(f)>>(dlsym(h, name)); };
        sym(a.getProcAddress, "eglGetProcAddress");
        sym(a.queryString, "eglQueryString");
        sym(a.getDisplay, "eglGetDisplay");
        sym(a.initialize, "eglInitialize");
        sym(a.bindApi, "eglBindAPI");
        sym(a.createContext, "eglCreateContext");
        sym(a.destroyContext, "eglDestroyContext");
        sym(a.makeCurrent, "eglMakeCurrent");
        sym(a.getError, "eglGetError");
        a.ok = a.getProcAddress && a.queryString && a.getDisplay && a.initialize && a.bindApi &&
               a.createContext && a.destroyContext && a.makeCurrent && a.getError;
        if (!a.ok) return a;
        const char* ext = a.queryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);  // client extensions (null: none)
        a.clientExtensions = ext ? ext : "";
        auto proc = [&](auto& f, const char* name) {
            f = reinterpret_cast<std::decay_t<decltype(f)>>(a.getProcAddress(name));
        };
        proc(a.getPlatformDisplay, "eglGetPlatformDisplayEXT");
        proc(a.queryDevices, "eglQueryDevicesEXT");
        proc(a.queryDeviceString, "eglQueryDeviceStringEXT");
        return a;
    }();
    return api;
}

void* eglProc(const char* name) { return reinterpret_cast<void*>(egl().getProcAddress(name)); }

bool hasExtension(const std::string& list, const char* name) {
    const std::string padded = " " + list + " ";
    return padded.find(" " + std::string(name) + " ") != std::string::npos;
}

// One kind of context at a time: the loaded entry points belong to it.
int g_live[3] = {0, 0, 0};

}  // namespace

struct GlContext::Impl {
    GlApi api = GlApi::Auto;
    OSMesaContext osmesa_ctx = nullptr;
    std::vector<unsigned char> buffer;
    EGLDisplay egl_display = EGL_NO_DISPLAY;
    EGLContext egl_ctx = EGL_NO_CONTEXT;

    // Each returns an empty string on success, else why it failed.
    std::string openOsMesa();
    std::string openEglDisplay(EGLDisplay d, const std::string& what);
    std::string openEgl(bool hardware, bool rest);  // hardware devices; the surfaceless and default displays
    std::string loadFunctions(GlApi a);
    void close();
};

std::string GlContext::Impl::loadFunctions(GlApi a) {
    const int other = a == GlApi::Egl ? int(GlApi::OsMesa) : int(GlApi::Egl);
    if (g_live[other] > 0) return "a context of the other kind is still open in this process";
    const std::string missing = loadGlFunctions(a == GlApi::Egl ? eglProc : osmesaProc);
    if (!missing.empty()) return "the driver has no " + missing;
    if (!glGetString(GL_VERSION)) return "the context does not answer glGetString";
    api = a;
    ++g_live[int(a)];
    return "";
}

std::string GlContext::Impl::openOsMesa() {
    const OsMesaApi& m = osmesa();
    if (!m.ok) return "OSMesa: cannot load libOSMesa.so.8 (is libosmesa6 installed?)";
    const int attribs[] = {OSMESA_FORMAT,        OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 4, OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    osmesa_ctx = m.createContextAttribs(attribs, nullptr);
    if (!osmesa_ctx) return "OSMesa: cannot create an OpenGL 4.5 core context";
    // The default framebuffer is only needed to make the context current; rendering goes to an FBO.
    buffer.assign(4 * 4 * 4, 0);
    std::string why;
    if (!m.makeCurrent(osmesa_ctx, buffer.data(), GL_UNSIGNED_BYTE, 4, 4)) why = "cannot make the context current";
    else why = loadFunctions(GlApi::OsMesa);
    if (!why.empty()) {
        m.destroyContext(osmesa_ctx);
        osmesa_ctx = nullptr;
        return "OSMesa: " + why;
    }
    return "";
}

std::string GlContext::Impl::openEglDisplay(EGLDisplay d, const std::string& what) {
    const EglApi& e = egl();
    EGLint major = 0, minor = 0;
    if (d == EGL_NO_DISPLAY || !e.initialize(d, &major, &minor)) return what + ": no display";
    const char* ext = e.queryString(d, EGL_EXTENSIONS);
    const std::string exts = ext ? ext : "";
    std::string why;
    if (!hasExtension(exts, "EGL_KHR_surfaceless_context") || !hasExtension(exts, "EGL_KHR_no_config_context"))
        why = "no EGL_KHR_surfaceless_context or EGL_KHR_no_config_context";
    else if (!e.bindApi(EGL_OPENGL_API))
        why = "no desktop OpenGL";
    if (why.empty()) {
        const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        egl_ctx = e.createContext(d, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
        if (egl_ctx == EGL_NO_CONTEXT) why = "cannot create an OpenGL 4.5 core context";
        else if (!e.makeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_ctx)) why = "cannot make the context current";
        else why = loadFunctions(GlApi::Egl);
    }
    if (!why.empty()) {
        if (egl_ctx != EGL_NO_CONTEXT) e.destroyContext(d, egl_ctx);
        egl_ctx = EGL_NO_CONTEXT;
        return what + ": " + why;
    }
    egl_display = d;
    return "";
}

std::string GlContext::Impl::openEgl(bool hardware, bool rest) {
    const EglApi& e = egl();
    if (!e.ok) return "EGL: cannot load libEGL.so.1 (is libegl1 installed?)";
    std::string why;
    auto note = [&](const std::string& w) { why += (why.empty() ? "" : "; ") + w; };
    // Devices (EGL_EXT_platform_device): GPUs first; Mesa lists its software rasteriser as a device too.
    // IMPOSTOR_EGL_DEVICE=N (a farm node's GPU per task): only the N-th GPU, nothing else.
    const char* pick_env = std::getenv("IMPOSTOR_EGL_DEVICE");
    int pick = -1;
    if (pick_env && *pick_env) {
        char* end = nullptr;
        const long v = std::strtol(pick_env, &end, 10);
        if (*end || v < 0 || v > 255)
            throw libbake::Error(libbake::ErrorCode::GlUnavailable, "",
                                 "IMPOSTOR_EGL_DEVICE=" + libbake::printable(pick_env, 40) + " is not a GPU's number (0 to 255)");
        pick = int(v);
    }
    std::vector<EGLDeviceEXT> software;
    int gpus = 0;
    if (e.getPlatformDisplay && e.queryDevices && e.queryDeviceString &&
        hasExtension(e.clientExtensions, "EGL_EXT_platform_device")) {
        EGLDeviceEXT devices[16];
        EGLint n = 0;
        if (!e.queryDevices(16, devices, &n)) n = 0;
        for (EGLint i = 0; i < n; ++i) {
            const char* dext = e.queryDeviceString(devices[i], EGL_EXTENSIONS);
            if (dext && hasExtension(dext, "EGL_MESA_device_software")) {
                software.push_back(devices[i]);
                continue;
            }
            const int gpu = gpus++;
            if (!hardware || (pick >= 0 && gpu != pick)) continue;
            const std::string w = openEglDisplay(e.getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr),
                                                 "EGL GPU " + std::to_string(gpu));
            if (w.empty()) return "";
            note(w);
        }
    }
    if (pick >= 0) {  // asked for one GPU: no other way stands in for it
        throw libbake::Error(libbake::ErrorCode::GlUnavailable, "",
                             "IMPOSTOR_EGL_DEVICE=" + std::to_string(pick) + ": " +
                                 (pick < gpus ? why : "EGL lists " + std::to_string(gpus) + " GPU" + (gpus == 1 ? "" : "s")));
    }
    if (!rest) return why.empty() ? "EGL: no hardware device" : why;
    if (e.getPlatformDisplay && hasExtension(e.clientExtensions, "EGL_MESA_platform_surfaceless")) {
        const std::string w = openEglDisplay(e.getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                                             "EGL surfaceless");
        if (w.empty()) return "";
        note(w);
    }
    for (EGLDeviceEXT dev : software) {
        const std::string w = openEglDisplay(e.getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, dev, nullptr), "EGL software device");
        if (w.empty()) return "";
        note(w);
    }
    const std::string w = openEglDisplay(e.getDisplay(EGL_DEFAULT_DISPLAY), "EGL default display");
    if (w.empty()) return "";
    note(w);
    return why;
}

void GlContext::Impl::close() {
    if (osmesa_ctx) osmesa().destroyContext(osmesa_ctx);
    if (egl_ctx != EGL_NO_CONTEXT) {
        const EglApi& e = egl();
        e.makeCurrent(egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        // The display stays initialised for the process (EGL displays are shared, and terminating one
        // unloads its driver, which then cannot be named in a leak report or reused cheaply).
        e.destroyContext(egl_display, egl_ctx);
    }
    if (api != GlApi::Auto) --g_live[int(api)];
    osmesa_ctx = nullptr;
    egl_ctx = EGL_NO_CONTEXT;
    api = GlApi::Auto;
}

GlContext::GlContext(int width, int height, GlApi api) : impl_(std::make_unique<Impl>()) {
    if (std::getenv("IMPOSTOR_NO_GL"))  // lets tests and users check the error path on any machine
        throw libbake::Error(libbake::ErrorCode::GlUnavailable, "", "OpenGL disabled by IMPOSTOR_NO_GL");
    // The default framebuffer is never drawn to (rendering goes to FBOs of the picture's size).
    (void)width;
    (void)height;
    if (api == GlApi::Auto) {
        if (const char* env = std::getenv("IMPOSTOR_GL"); env && *env && !parseGlApi(env, api))
            throw libbake::Error(libbake::ErrorCode::GlUnavailable, "",
                                 "IMPOSTOR_GL=" + libbake::printable(env, 40) + " is not auto, egl or osmesa");
    }
    std::string why;
    if (api == GlApi::Egl) {
        why = impl_->openEgl(true, true);
    } else if (api == GlApi::OsMesa) {
        why = impl_->openOsMesa();
    } else {  // a GPU where EGL has one, else OSMesa, else whatever else EGL offers
        why = impl_->openEgl(true, false);
        if (!why.empty()) why += "; " + impl_->openOsMesa();
        if (impl_->api == GlApi::Auto) why += "; " + impl_->openEgl(false, true);
    }
    if (impl_->api == GlApi::Auto)
        throw libbake::Error(libbake::ErrorCode::GlUnavailable, "",
                             "cannot create an OpenGL 4.5 core context (" + why + ")");
}

GlContext::~GlContext() {
    if (impl_) impl_->close();
}

GlApi GlContext::api() const { return impl_->api; }

std::string GlContext::renderer() const {
    auto str = [](GLenum e) {
        const GLubyte* s = glGetString(e);
        return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    return str(GL_RENDERER) + ", " + str(GL_VERSION) + (impl_->api == GlApi::Egl ? ", EGL" : ", OSMesa");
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
