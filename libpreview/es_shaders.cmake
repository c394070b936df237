# Writes the GLSL ES 3.00 variants of the shaders a port needs into OUT_DIR, includes resolved (es_source in
# shader_includes.cmake): impostor.vert, impostor.frag, and the occlusion pre-pass's occluder.vert and
# occluder.frag. SOURCES lists the files (separated by |), INCLUDE_DIRS where `// @include` finds its files.
include(${CMAKE_CURRENT_LIST_DIR}/shader_includes.cmake)
string(REPLACE "|" ";" INCLUDE_DIRS "${INCLUDE_DIRS}")
string(REPLACE "|" ";" SOURCES "${SOURCES}")
file(MAKE_DIRECTORY ${OUT_DIR})
foreach(path ${SOURCES})
    file(READ "${path}" text)
    resolve_includes(text)
    es_source(text ${CMAKE_CURRENT_LIST_DIR}/shaders/es_header.glsl)
    get_filename_component(name "${path}" NAME)
    file(WRITE ${OUT_DIR}/${name}.tmp "${text}")
    file(RENAME ${OUT_DIR}/${name}.tmp ${OUT_DIR}/${name})
endforeach()
