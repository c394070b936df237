// A headless OpenGL 4.5 core context (OSMesa, Mesa's llvmpipe): no display, no GPU needed.
#pragma once

#include <memory>
#include <string>

namespace libpreview {

class GlContext {
  public:
    // Throws libbake::Error (GlUnavailable) with the reason when no context can be created.
    GlContext(int width, int height);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    std::string renderer() const;  // GL_RENDERER, GL_VERSION
    int maxSize() const;           // the largest framebuffer side this context supports

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace libpreview
