# Every benchmark: warnings on, the analytic meshes (tests/) and bench/ helpers in reach, the shared models
# and the source tree named.
function(impostor_bench name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(${name} PRIVATE ${IMPOSTOR_WARNINGS})
    target_compile_definitions(${name} PRIVATE IMPOSTOR_MODELS_DIR="${IMPOSTOR_MODELS_DIR}"
                                               IMPOSTOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

impostor_bench(bench_bake libbake libtrace embree TBB::tbb)
impostor_bench(bench_frames libbake libtrace)
impostor_bench(bench_preview libpreview libbake libtrace)
impostor_bench(bench_modes libpreview libbake libtrace)
impostor_bench(bench_normals libpreview libbake libtrace)
impostor_bench(bench_batch libbake libtrace embree TBB::tbb)
target_compile_definitions(bench_batch PRIVATE IMPOSTOR_EXE="$<TARGET_FILE:impostor>")
add_dependencies(bench_batch impostor)
impostor_bench(bench_axes libpreview libbake libtrace)
impostor_bench(bench_extremes libpreview libbake libtrace)
impostor_bench(bench_march libpreview libbake libtrace)
impostor_bench(bench_triangles libpreview libbake libtrace)
impostor_bench(bench_sweep libpreview libbake libtrace)
impostor_bench(bench_lod libpreview libbake libtrace)
impostor_bench(bench_sparse libbake libtrace)
impostor_bench(bench_textures libpreview libbake libtrace)

# The octahedral baseline (octahedral.h): the peer technique baked and drawn in the same harness, its
# shaders embedded as libpreview's are.
set(OCTA_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/octahedral_shaders.h)
add_custom_command(
    OUTPUT ${OCTA_HEADER}
    COMMAND ${CMAKE_COMMAND} -DOUT=${OCTA_HEADER}
            "-DSHADERS=kOctahedralVert=${CMAKE_CURRENT_SOURCE_DIR}/shaders/octahedral.vert|kOctahedralFrag=${CMAKE_CURRENT_SOURCE_DIR}/shaders/octahedral.frag"
            "-DINCLUDE_DIRS=${PROJECT_SOURCE_DIR}/libtrace/include/libtrace"
            -P ${PROJECT_SOURCE_DIR}/libpreview/embed_shaders.cmake
    DEPENDS shaders/octahedral.vert shaders/octahedral.frag ${PROJECT_SOURCE_DIR}/libtrace/include/libtrace/shading.glsl
            ${PROJECT_SOURCE_DIR}/libpreview/embed_shaders.cmake ${PROJECT_SOURCE_DIR}/libpreview/shader_includes.cmake
    COMMENT "Embedding the octahedral baseline's shaders" VERBATIM)
add_library(octahedral_baseline STATIC octahedral.cpp ${OCTA_HEADER})
target_include_directories(octahedral_baseline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${PROJECT_SOURCE_DIR}/libpreview/src)
target_link_libraries(octahedral_baseline PUBLIC libpreview libtrace)
target_compile_options(octahedral_baseline PRIVATE ${IMPOSTOR_WARNINGS})
impostor_bench(bench_octahedral octahedral_baseline libpreview libbake libtrace)
