include(GoogleTest)


add_executable(impostor_tests
    test_winding.cpp
    test_trace.cpp
    test_encoding.cpp
    test_layer_filters.cpp
    test_atlas.cpp
    test_bake_analytic.cpp
    test_models.cpp
    test_cli.cpp
    test_preview.cpp
    test_verify_models.cpp
    test_animation.cpp
    test_frames.cpp
    test_translucent.cpp
    test_shading.cpp
    test_batch.cpp
    test_axes.cpp
    test_march.cpp
    test_budget.cpp
    test_simple_formats.cpp
)
target_link_libraries(impostor_tests PRIVATE impostor_cli libbake libtrace libpreview GTest::gtest_main OpenImageIO::OpenImageIO TBB::tbb
                                             OSMesa::OSMesa)
target_compile_options(impostor_tests PRIVATE ${IMPOSTOR_WARNINGS})
target_compile_definitions(impostor_tests PRIVATE
    IMPOSTOR_MODELS_DIR="${IMPOSTOR_MODELS_DIR}"
    IMPOSTOR_EXE="$<TARGET_FILE:impostor>"
    IMPOSTOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(impostor_tests impostor)
# The octahedral baseline the benchmarks compare with (bench/octahedral.h), when they are built.
if(TARGET octahedral_baseline)
    target_sources(impostor_tests PRIVATE test_octahedral.cpp)
    target_link_libraries(impostor_tests PRIVATE octahedral_baseline)
endif()
# Labels, so `ctest -L unit` runs the fast core in seconds: unit (no GL, no shared models), gl (the preview
# renderer on generated shapes), models (the shared models), cli (the command line, mostly in-process).
function(impostor_label label filter)
    gtest_discover_tests(impostor_tests TEST_FILTER "${filter}" DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600 LABELS ${label})
endfunction()
set(IMPOSTOR_UNIT_FILTER "AxesBake.*:Atlas.*:Bake*.*:Encoding.*:FitIntervals.*:LayerFilters.*:Trace.*:Winding.*:Sampler.*:SimpleFormats.*")
impostor_label(unit "${IMPOSTOR_UNIT_FILTER}")
set(IMPOSTOR_GL_FILTER "Preview.*:Translucent.*:Shading.*:Axes.*:March.*:Octahedral.*")
impostor_label(gl "${IMPOSTOR_GL_FILTER}")
impostor_label(models "*SharedModel*.*:*VerifyModel*.*:*VerifyTranslucent*.*:VerifyLevel.*:Pose.*:Frames.*")
impostor_label(cli "Cli.*:CliBudget.*:Batch.*")

# The installed package, used by a project of its own (tests/consumer): find_package(impostor) and a bake.
add_test(NAME Package.ConsumerBakesThroughTheInstalledLibrary
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(Package.ConsumerBakesThroughTheInstalledLibrary PROPERTIES LABELS package TIMEOUT 600)

# The fuzz targets, built with clang and sanitizers, run over their seeds and a bounded seeded campaign,
# then the unit and gl labels built in the same sanitized tree (tests/fuzz/run.sh).
add_test(NAME Fuzz.TargetsFindNothing
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${IMPOSTOR_MODELS_DIR}
                 "${IMPOSTOR_UNIT_FILTER}:${IMPOSTOR_GL_FILTER}")
# The longest test (the sanitized build first): COST starts it first, so `ctest -j2` runs it beside the others
# instead of alone at the end.
# FUZZ_RUNS: each target also runs 10 000 mutated inputs from a fixed seed (about a minute in all here).
set_tests_properties(Fuzz.TargetsFindNothing PROPERTIES LABELS fuzz TIMEOUT 1500 SKIP_RETURN_CODE 77 COST 10000
                                                       ENVIRONMENT "FUZZ_RUNS=10000")
