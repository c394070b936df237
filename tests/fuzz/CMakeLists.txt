# libFuzzer targets (clang, -DIMPOSTOR_FUZZ=ON): the importers, the atlas reader, the option parser, batch
# job files, KTX2 textures. Built
# and run by tests/fuzz/run.cmake (the ctest Fuzz.Targets) for a fixed number of runs with a fixed seed.
foreach(target fuzz_mesh fuzz_atlas fuzz_options fuzz_batch fuzz_ktx2)
    add_executable(${target} ${target}.cpp)
    target_link_libraries(${target} PRIVATE impostor_cli libbake libtrace)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
