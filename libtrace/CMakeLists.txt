add_library(libtrace
    src/mesh.cpp
    src/texture.cpp
    src/scene.cpp
    src/tiles.cpp
    src/camera.cpp
    src/reference_render.cpp
)
set_target_properties(libtrace PROPERTIES OUTPUT_NAME trace)
target_include_directories(libtrace PUBLIC include)
target_link_libraries(libtrace PUBLIC glm::glm embree TBB::tbb)
target_compile_options(libtrace PRIVATE ${IMPOSTOR_WARNINGS})
