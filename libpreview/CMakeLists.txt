# libpreview: the OSMesa preview renderer (draws atlases as a game does), scene set-up and verifyAtlas.
# Shaders stay readable files (the reference users port to an engine) and are compiled into the library at
# build time, so it runs from any folder.
set(SHADER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/shaders.h)
set(SHADER_SOURCES shaders/impostor.vert shaders/impostor.frag shaders/impostor_sampling.glsl
                   shaders/impostor_traversal.glsl shaders/impostor_axes.glsl shaders/impostor_modes.glsl
                   shaders/impostor_pyramid.glsl shaders/mesh.vert shaders/mesh.frag
                   ${PROJECT_SOURCE_DIR}/libtrace/include/libtrace/shading.glsl)
set(SHADER_INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}/shaders|${PROJECT_SOURCE_DIR}/libtrace/include/libtrace")
add_custom_command(
    OUTPUT ${SHADER_HEADER}
    COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_HEADER}
            "-DSHADERS=kImpostorVert=${CMAKE_CURRENT_SOURCE_DIR}/shaders/impostor.vert|kImpostorFrag=${CMAKE_CURRENT_SOURCE_DIR}/shaders/impostor.frag|kMeshVert=${CMAKE_CURRENT_SOURCE_DIR}/shaders/mesh.vert|kMeshFrag=${CMAKE_CURRENT_SOURCE_DIR}/shaders/mesh.frag"
            "-DINCLUDE_DIRS=${SHADER_INCLUDE_DIRS}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
    DEPENDS ${SHADER_SOURCES} embed_shaders.cmake
    COMMENT "Embedding impostor shaders" VERBATIM)

add_library(libpreview src/budget.cpp src/gl_context.cpp src/impostor_renderer.cpp src/mesh_renderer.cpp src/scene.cpp src/verify_atlas.cpp ${SHADER_HEADER})
add_library(impostor::preview ALIAS libpreview)
set_target_properties(libpreview PROPERTIES OUTPUT_NAME impostor_preview EXPORT_NAME preview)
target_include_directories(libpreview PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                      PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(libpreview PUBLIC libbake libtrace PRIVATE OSMesa::OSMesa)
target_compile_options(libpreview PRIVATE ${IMPOSTOR_WARNINGS})
