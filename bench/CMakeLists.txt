# Every benchmark: warnings on, the analytic meshes (tests/) and bench/ helpers in reach, the shared models
# and the source tree named.
function(impostor_bench name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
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
