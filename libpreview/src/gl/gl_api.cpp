#include "gl/gl_api.h"

#define IMPOSTOR_GL_DEFINE(name) impostor_##name##_t impostor_##name = nullptr;
IMPOSTOR_GL_FUNCTIONS(IMPOSTOR_GL_DEFINE)
#undef IMPOSTOR_GL_DEFINE

namespace libpreview {

std::string loadGlFunctions(void* (*getProc)(const char*)) {
    std::string missing;
#define IMPOSTOR_GL_LOAD(name)                                                     \
    impostor_##name = reinterpret_cast<impostor_##name##_t>(getProc(#name)); \
    if (!impostor_##name && missing.empty()) missing = #name;
    IMPOSTOR_GL_FUNCTIONS(IMPOSTOR_GL_LOAD)
#undef IMPOSTOR_GL_LOAD
    return missing;
}

}  // namespace libpreview
