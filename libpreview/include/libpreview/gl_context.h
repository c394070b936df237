// A headless OpenGL 4.5 core context: no display needed. Two ways to get one: OSMesa (Mesa's llvmpipe on
// the CPU, what every test and figure here uses) and EGL without a surface (a GPU's driver where one is:
// NVIDIA's or Mesa's through the EGL device platform; Mesa's surfaceless platform, llvmpipe without one).
// Rendering goes to framebuffer objects either way, so the pictures do not depend on the way.
#pragma once

#include <memory>
#include <string>

namespace libpreview {

enum class GlApi {
    Auto,    // IMPOSTOR_GL (auto|egl|osmesa) where set; else a hardware EGL device, else OSMesa, else EGL
    Egl,     // EGL: a hardware device first (IMPOSTOR_EGL_DEVICE=N: the N-th only), then Mesa's surfaceless
             // platform, then the default display
    OsMesa,  // OSMesa (libOSMesa.so.8, loaded at run time)
};

// "auto", "egl", "osmesa" (what --gl and IMPOSTOR_GL take); false for anything else.
bool parseGlApi(const std::string& s, GlApi& out);
const char* glApiName(GlApi a);

class GlContext {
  public:
    // Throws libbake::Error (GlUnavailable) with the reason when no context can be created (Auto: every
    // way's reason). One kind of context at a time in a process: the GL entry points are loaded from the
    // newest one.
    explicit GlContext(int width, int height, GlApi api = GlApi::Auto);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    GlApi api() const;             // the way that was used: Egl or OsMesa
    std::string renderer() const;  // GL_RENDERER, GL_VERSION (and "EGL" where it came through EGL)
    int maxSize() const;           // the largest framebuffer side this context supports

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace libpreview
