# Writes the shader sources into a header as raw string literals.
file(READ ${VERT} vert)
file(READ ${FRAG} frag)
file(WRITE ${OUT} "// Generated from libpreview/shaders by embed_shaders.cmake: edit the .vert/.frag files.\n#pragma once\n")
file(APPEND ${OUT} "static const char* const kImpostorVert = R\"GLSL(${vert})GLSL\";\n")
file(APPEND ${OUT} "static const char* const kImpostorFrag = R\"GLSL(${frag})GLSL\";\n")
