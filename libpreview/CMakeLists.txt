# libpreview: the OSMesa preview renderer (draws atlases as a game does), scene set-up and verifyAtlas.
# Shaders stay readable files (the reference users port to an engine) and are compiled into the library at
# build time, so it runs from any folder.
set(SHADER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/shaders.h)
file(GLOB SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*)
list(APPEND SHADER_SOURCES ${PROJECT_SOURCE_DIR}/libtrace/include/libtrace/shading.glsl)
set(SHADER_INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}/shaders|${PROJECT_SOURCE_DIR}/libtrace/include/libtrace")
add_custom_command(
    OUTPUT ${SHADER_HEADER}
    COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_HEADER}
            "-DSHADERS=kImpostorVert=${CMAKE_CURRENT_SOURCE_DIR}/shaders/impostor.vert|kImpostorFrag=${CMAKE_CURRENT_SOURCE_DIR}/shaders/impostor.frag|kMeshVert=${CMAKE_CURRENT_SOURCE_DIR}/shaders/mesh.vert|kMeshFrag=${CMAKE_CURRENT_SOURCE_DIR}/shaders/mesh.frag|kOccluderVert=${CMAKE_CURRENT_SOURCE_DIR}/shaders/occluder.vert|kOccluderFrag=${CMAKE_CURRENT_SOURCE_DIR}/shaders/occluder.frag"
            "-DINCLUDE_DIRS=${SHADER_INCLUDE_DIRS}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
    DEPENDS ${SHADER_SOURCES} embed_shaders.cmake shader_includes.cmake
    COMMENT "Embedding impostor shaders" VERBATIM)

# The GLSL ES 3.00 variants a port (WebGL2, OpenGL ES) compiles, includes resolved: build/libpreview/es/,
# installed to share/impostor/shaders/es/ (es_shaders.cmake; tests/shaders compiles every variant).
set(ES_SHADER_NAMES impostor.vert impostor.frag occluder.vert occluder.frag)
set(ES_SHADER_OUTPUTS "")
set(ES_SHADER_INPUTS "")
foreach(name ${ES_SHADER_NAMES})
    list(APPEND ES_SHADER_OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/es/${name})
    list(APPEND ES_SHADER_INPUTS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/${name})
endforeach()
string(REPLACE ";" "|" ES_SHADER_LIST "${ES_SHADER_INPUTS}")
add_custom_command(
    OUTPUT ${ES_SHADER_OUTPUTS}
    COMMAND ${CMAKE_COMMAND} -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/es "-DSOURCES=${ES_SHADER_LIST}"
            "-DINCLUDE_DIRS=${SHADER_INCLUDE_DIRS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/es_shaders.cmake
    DEPENDS ${SHADER_SOURCES} es_shaders.cmake shader_includes.cmake
    COMMENT "Writing the GLSL ES 3.00 shaders" VERBATIM)
add_custom_target(es_shaders ALL DEPENDS ${ES_SHADER_OUTPUTS})
install(FILES ${ES_SHADER_OUTPUTS} DESTINATION ${CMAKE_INSTALL_DATADIR}/impostor/shaders/es)

# Sources by concern: gl/ (the context and program helpers), render/ (the impostor and triangle renderers,
# the shader contract, the atlas's textures), verify/ (cameras and scenes, verifyAtlas), budget/ (the
# --screen-size search).
file(GLOB_RECURSE IMPOSTOR_PREVIEW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(SORT IMPOSTOR_PREVIEW_SOURCES)
add_library(libpreview ${IMPOSTOR_PREVIEW_SOURCES} ${SHADER_HEADER})
add_library(impostor::preview ALIAS libpreview)
set_target_properties(libpreview PROPERTIES OUTPUT_NAME impostor_preview EXPORT_NAME preview)
target_include_directories(libpreview PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                      PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR}/src
                                              ${OSMESA_INCLUDE_DIR} ${EGL_INCLUDE_DIR})
target_link_libraries(libpreview PUBLIC libbake libtrace PRIVATE TBB::tbb ${CMAKE_DL_LIBS})
target_compile_options(libpreview PRIVATE ${IMPOSTOR_WARNINGS})
