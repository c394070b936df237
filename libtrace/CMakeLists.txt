add_library(libtrace
    src/mesh.cpp
    src/texture.cpp
    src/scene.cpp
    src/tiles.cpp
    src/camera.cpp
    src/reference_render.cpp
)
add_library(impostor::trace ALIAS libtrace)
set_target_properties(libtrace PROPERTIES OUTPUT_NAME impostor_trace EXPORT_NAME trace)
target_include_directories(libtrace PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(libtrace PUBLIC glm::glm embree TBB::tbb)
target_compile_options(libtrace PRIVATE ${IMPOSTOR_WARNINGS})
