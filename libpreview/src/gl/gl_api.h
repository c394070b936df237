// The OpenGL entry points the preview calls, as pointers loaded from the current context's own
// getProcAddress (OSMesa's or EGL's; gl_context.cpp), so one binary draws through OSMesa or through any
// EGL driver (Mesa, NVIDIA) without linking a GL library: a GL function called here that is not in this
// list does not link. Include this header, never <GL/gl.h> alone.
#pragma once

#define GL_GLEXT_PROTOTYPES 1  // the prototypes only give the pointers their types (decltype)
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

// X(name) for every entry point used.
#define IMPOSTOR_GL_FUNCTIONS(X) \
    X(glActiveTexture) \
    X(glAttachShader) \
    X(glBeginQuery) \
    X(glBindBuffer) \
    X(glBindBufferBase) \
    X(glBindFramebuffer) \
    X(glBindImageTexture) \
    X(glBindSampler) \
    X(glBindTexture) \
    X(glBindVertexArray) \
    X(glBufferData) \
    X(glBufferSubData) \
    X(glCheckFramebufferStatus) \
    X(glClearBufferfv) \
    X(glClearTexImage) \
    X(glCompileShader) \
    X(glCompressedTexSubImage3D) \
    X(glCreateProgram) \
    X(glCreateShader) \
    X(glDeleteBuffers) \
    X(glDeleteFramebuffers) \
    X(glDeleteProgram) \
    X(glDeleteQueries) \
    X(glDeleteSamplers) \
    X(glDeleteShader) \
    X(glDeleteTextures) \
    X(glDeleteVertexArrays) \
    X(glDepthFunc) \
    X(glDisable) \
    X(glDrawArrays) \
    X(glDrawArraysInstanced) \
    X(glDrawArraysInstancedBaseInstance) \
    X(glDrawBuffer) \
    X(glDrawBuffers) \
    X(glDrawElementsInstanced) \
    X(glEnable) \
    X(glEnableVertexAttribArray) \
    X(glEndQuery) \
    X(glFinish) \
    X(glFramebufferTexture2D) \
    X(glGenBuffers) \
    X(glGenFramebuffers) \
    X(glGenQueries) \
    X(glGenSamplers) \
    X(glGenTextures) \
    X(glGenVertexArrays) \
    X(glGetActiveUniformBlockiv) \
    X(glGetActiveUniformsiv) \
    X(glGetError) \
    X(glGetIntegerv) \
    X(glGetProgramInfoLog) \
    X(glGetProgramiv) \
    X(glGetQueryObjectui64v) \
    X(glGetShaderInfoLog) \
    X(glGetShaderiv) \
    X(glGetString) \
    X(glGetTexImage) \
    X(glGetTexLevelParameteriv) \
    X(glGetUniformBlockIndex) \
    X(glGetUniformIndices) \
    X(glGetUniformLocation) \
    X(glGetUniformiv) \
    X(glLinkProgram) \
    X(glMemoryBarrier) \
    X(glPixelStorei) \
    X(glReadBuffer) \
    X(glReadPixels) \
    X(glSamplerParameteri) \
    X(glShaderSource) \
    X(glTexImage2D) \
    X(glTexParameteri) \
    X(glTexStorage2D) \
    X(glTexStorage3D) \
    X(glTexSubImage2D) \
    X(glTexSubImage3D) \
    X(glUniform1f) \
    X(glUniform1i) \
    X(glUniform3fv) \
    X(glUniformMatrix4fv) \
    X(glUseProgram) \
    X(glVertexAttribDivisor) \
    X(glVertexAttribPointer) \
    X(glViewport)

// Each pointer's type, taken from the prototype before the names below become macros.
#define IMPOSTOR_GL_DECLARE(name) \
    using impostor_##name##_t = decltype(&::name); \
    extern impostor_##name##_t impostor_##name;
IMPOSTOR_GL_FUNCTIONS(IMPOSTOR_GL_DECLARE)
#undef IMPOSTOR_GL_DECLARE

namespace libpreview {
// Loads every pointer above through `getProc`: empty on success, else the first name it did not find.
std::string loadGlFunctions(void* (*getProc)(const char*));
}  // namespace libpreview

// Calls go through the loaded pointers.
#define glActiveTexture impostor_glActiveTexture
#define glAttachShader impostor_glAttachShader
#define glBeginQuery impostor_glBeginQuery
#define glBindBuffer impostor_glBindBuffer
#define glBindBufferBase impostor_glBindBufferBase
#define glBindFramebuffer impostor_glBindFramebuffer
#define glBindImageTexture impostor_glBindImageTexture
#define glBindSampler impostor_glBindSampler
#define glBindTexture impostor_glBindTexture
#define glBindVertexArray impostor_glBindVertexArray
#define glBufferData impostor_glBufferData
#define glBufferSubData impostor_glBufferSubData
#define glCheckFramebufferStatus impostor_glCheckFramebufferStatus
#define glClearBufferfv impostor_glClearBufferfv
#define glClearTexImage impostor_glClearTexImage
#define glCompileShader impostor_glCompileShader
#define glCompressedTexSubImage3D impostor_glCompressedTexSubImage3D
#define glCreateProgram impostor_glCreateProgram
#define glCreateShader impostor_glCreateShader
#define glDeleteBuffers impostor_glDeleteBuffers
#define glDeleteFramebuffers impostor_glDeleteFramebuffers
#define glDeleteProgram impostor_glDeleteProgram
#define glDeleteQueries impostor_glDeleteQueries
#define glDeleteSamplers impostor_glDeleteSamplers
#define glDeleteShader impostor_glDeleteShader
#define glDeleteTextures impostor_glDeleteTextures
#define glDeleteVertexArrays impostor_glDeleteVertexArrays
#define glDepthFunc impostor_glDepthFunc
#define glDisable impostor_glDisable
#define glDrawArrays impostor_glDrawArrays
#define glDrawArraysInstanced impostor_glDrawArraysInstanced
#define glDrawArraysInstancedBaseInstance impostor_glDrawArraysInstancedBaseInstance
#define glDrawBuffer impostor_glDrawBuffer
#define glDrawBuffers impostor_glDrawBuffers
#define glDrawElementsInstanced impostor_glDrawElementsInstanced
#define glEnable impostor_glEnable
#define glEnableVertexAttribArray impostor_glEnableVertexAttribArray
#define glEndQuery impostor_glEndQuery
#define glFinish impostor_glFinish
#define glFramebufferTexture2D impostor_glFramebufferTexture2D
#define glGenBuffers impostor_glGenBuffers
#define glGenFramebuffers impostor_glGenFramebuffers
#define glGenQueries impostor_glGenQueries
#define glGenSamplers impostor_glGenSamplers
#define glGenTextures impostor_glGenTextures
#define glGenVertexArrays impostor_glGenVertexArrays
#define glGetActiveUniformBlockiv impostor_glGetActiveUniformBlockiv
#define glGetActiveUniformsiv impostor_glGetActiveUniformsiv
#define glGetError impostor_glGetError
#define glGetIntegerv impostor_glGetIntegerv
#define glGetProgramInfoLog impostor_glGetProgramInfoLog
#define glGetProgramiv impostor_glGetProgramiv
#define glGetQueryObjectui64v impostor_glGetQueryObjectui64v
#define glGetShaderInfoLog impostor_glGetShaderInfoLog
#define glGetShaderiv impostor_glGetShaderiv
#define glGetString impostor_glGetString
#define glGetTexImage impostor_glGetTexImage
#define glGetTexLevelParameteriv impostor_glGetTexLevelParameteriv
#define glGetUniformBlockIndex impostor_glGetUniformBlockIndex
#define glGetUniformIndices impostor_glGetUniformIndices
#define glGetUniformLocation impostor_glGetUniformLocation
#define glGetUniformiv impostor_glGetUniformiv
#define glLinkProgram impostor_glLinkProgram
#define glMemoryBarrier impostor_glMemoryBarrier
#define glPixelStorei impostor_glPixelStorei
#define glReadBuffer impostor_glReadBuffer
#define glReadPixels impostor_glReadPixels
#define glSamplerParameteri impostor_glSamplerParameteri
#define glShaderSource impostor_glShaderSource
#define glTexImage2D impostor_glTexImage2D
#define glTexParameteri impostor_glTexParameteri
#define glTexStorage2D impostor_glTexStorage2D
#define glTexStorage3D impostor_glTexStorage3D
#define glTexSubImage2D impostor_glTexSubImage2D
#define glTexSubImage3D impostor_glTexSubImage3D
#define glUniform1f impostor_glUniform1f
#define glUniform1i impostor_glUniform1i
#define glUniform3fv impostor_glUniform3fv
#define glUniformMatrix4fv impostor_glUniformMatrix4fv
#define glUseProgram impostor_glUseProgram
#define glVertexAttribDivisor impostor_glVertexAttribDivisor
#define glVertexAttribPointer impostor_glVertexAttribPointer
#define glViewport impostor_glViewport
