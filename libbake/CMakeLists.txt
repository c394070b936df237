add_library(libbake
    src/version.cpp
    src/load_gltf.cpp
    src/gltf_asset.cpp
    src/animation_sampler.cpp
    src/load_simple_formats.cpp
    src/load_mesh.cpp
    src/volume.cpp
    src/winding_intervals.cpp
    src/encoding.cpp
    src/bake.cpp
    src/bake_job.cpp
    src/batch.cpp
    src/layer_filters.cpp
    src/atlas_writer.cpp
    src/atlas_reader.cpp
    src/atlas_manifest.cpp
    src/verify.cpp
    src/frames.cpp
    src/manifest.cpp
    src/environment.cpp
    src/atomic_write.cpp
    src/pictures.cpp
)
add_library(impostor::bake ALIAS libbake)
set_target_properties(libbake PROPERTIES OUTPUT_NAME impostor_bake EXPORT_NAME bake)
target_include_directories(libbake PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(libbake PUBLIC libtrace nlohmann_json::nlohmann_json
    PRIVATE TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO TBB::tbb)
target_compile_options(libbake PRIVATE ${IMPOSTOR_WARNINGS})
target_compile_definitions(libbake PRIVATE IMPOSTOR_VERSION="${PROJECT_VERSION}")
