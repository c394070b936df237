# Sources by concern, data flowing down the list (docs/library.md draws it): import (files -> meshes and
# frames), bake (rays -> layer stacks), atlas (manifest and images, both ways; the encodings and what a
# renderer derives at load), job (one bake from a file, batches, the option table), pictures, verify,
# export (meshes written for engines: glTF), system (atomic writes, input files, memory).
file(GLOB_RECURSE IMPOSTOR_BAKE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(SORT IMPOSTOR_BAKE_SOURCES)
add_library(libbake ${IMPOSTOR_BAKE_SOURCES})
add_library(impostor::bake ALIAS libbake)
set_target_properties(libbake PROPERTIES OUTPUT_NAME impostor_bake EXPORT_NAME bake)
target_include_directories(libbake PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(libbake PUBLIC libtrace nlohmann_json::nlohmann_json
    PRIVATE TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO TBB::tbb OpenMeshCore OpenMeshTools PkgConfig::ZSTD Squish::squish astcenc::astcenc)
target_include_directories(libbake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(libbake PRIVATE ${IMPOSTOR_WARNINGS})
target_compile_definitions(libbake PRIVATE IMPOSTOR_VERSION="${PROJECT_VERSION}")
