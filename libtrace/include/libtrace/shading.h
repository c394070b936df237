// The shading functions libtrace shares with the impostor shader: shading.glsl compiled as C++ (glm names
// its functions as GLSL does), so both renderers run the same source.
#pragma once

#include <glm/glm.hpp>

namespace libtrace::glsl {

using glm::vec2;
using glm::vec3;
using glm::abs, glm::acos, glm::asin, glm::atan, glm::clamp, glm::dot, glm::floor, glm::max, glm::mix,
    glm::normalize, glm::pow, glm::sqrt;

// Internal linkage: every translation unit that includes this gets its own copy (GLSL has no `inline`).
namespace {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include "libtrace/shading.glsl"
#pragma GCC diagnostic pop
}  // namespace

}  // namespace libtrace::glsl
