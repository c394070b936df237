#version 300 es
// GLSL ES 3.00 (OpenGL ES 3.0, WebGL2): what a port's impostor shaders start with, in place of the GLSL
// 4.50 `#version 450 core` line (shader_includes.cmake's es_source() builds share/impostor/shaders/es/ from
// the same files; tests/shaders compiles every variant of both). A port's own IMPOSTOR_* defines go right
// after the precision statements; those it leaves out take the defaults at the end of this header (the
// preview's default variant for a multi-axis atlas). IMPOSTOR_INSTRUMENT stays 0: the preview's
// instrumentation needs image atomics and five colour outputs, which ES 3.00 lacks. GLSL ES has no binding qualifiers: bind the uniform blocks ImpostorView to
// 0 and ImpostorAtlas to 1 (glUniformBlockBinding) and set each sampler to the unit its IMPOSTOR_UNIT(n)
// names (glUniform1i). In WebGL2, u8/u16 depth and the pyramid as RGBA16 unorm need EXT_texture_norm16, and
// f16/f32 depth through uDepthLinear (the smooth filter's bilinear reads) OES_texture_float_linear.
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp sampler2DArray;
precision highp sampler3D;
precision highp usampler2D;
#ifndef IMPOSTOR_INSTRUMENT
#define IMPOSTOR_INSTRUMENT 0
#endif
#ifndef IMPOSTOR_MODE
#define IMPOSTOR_MODE 0     // 0 opaque, 1 reflective, 2 translucent
#endif
#ifndef IMPOSTOR_SHADOWS
#define IMPOSTOR_SHADOWS 0
#endif
#ifndef IMPOSTOR_SMOOTH
#define IMPOSTOR_SMOOTH 1   // the smooth filter (the default for several axes; 0 nearest, one axis's default)
#endif
#ifndef IMPOSTOR_AXES
#define IMPOSTOR_AXES 3     // the atlas's bake axes (manifest axes)
#endif
#ifndef IMPOSTOR_MARCH
#define IMPOSTOR_MARCH 1    // 1 the hierarchical march, 0 the paper's linear one
#endif
#ifndef IMPOSTOR_FAR
#define IMPOSTOR_FAR 0      // 1: the far variant (linear, for instances a few pixels across)
#endif
// Switches only a port defines: IMPOSTOR_DITHER (no value), the dithered fade to and from the mesh
// (impostor.vert's aFade at location 6, the instance's share); IMPOSTOR_DEPTH_ONLY (no value), the shadow-map
// pass, which writes depthColor(depth), a function the port appends after impostor.frag; IMPOSTOR_SCENE_LIGHTS
// (no value), the engine's light colours (uniforms uKeyLight, uAmbientLight) instead of the preview's Lambert;
// IMPOSTOR_OUTPUT 1 or 2, the colour output replaced by the hit's distance and normal (1) or its albedo (2),
// for verify.
