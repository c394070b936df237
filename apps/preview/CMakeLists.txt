# The OSMesa preview renderer. Shaders stay readable files (the reference users port to an engine) and
# are compiled into the executable at build time, so it runs from any folder.
set(SHADER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/shaders.h)
add_custom_command(
    OUTPUT ${SHADER_HEADER}
    COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_HEADER} -DVERT=${CMAKE_CURRENT_SOURCE_DIR}/shaders/impostor.vert
            -DFRAG=${CMAKE_CURRENT_SOURCE_DIR}/shaders/impostor.frag -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
    DEPENDS shaders/impostor.vert shaders/impostor.frag embed_shaders.cmake
    COMMENT "Embedding impostor shaders")

add_library(impostor_preview STATIC gl_context.cpp impostor_renderer.cpp ${SHADER_HEADER})
target_include_directories(impostor_preview PUBLIC . PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(impostor_preview PUBLIC libbake libtrace PRIVATE OSMesa::OSMesa)
target_compile_options(impostor_preview PRIVATE ${IMPOSTOR_WARNINGS})
