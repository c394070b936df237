include(GoogleTest)


# One test executable per label, built from the sources in the folder of that name, so every test a source
# defines is registered under its folder's label (nothing goes unregistered, nothing needs a name filter):
#   unit/    no GL, no shared models: the core, in seconds (`ctest --test-dir build -L unit`)
#   gl/      the preview renderer (OSMesa) on generated shapes
#   models/  the shared models in ../shared/models (they skip with a message where it is absent)
#   cli/     the command line, mostly in-process (support/cli_run.h)
#   farm/    the batch recipes run for real: a one-node Slurm cluster (tests/farm/cluster.sh; skipped without
#            root or the Slurm packages), one cluster at a time
# Beside them: package (the installed CMake package), shaders (glslang on every variant), fuzz, and web (the
# WebGL2 port in headless chromium against the preview: web/test/, npm test).
# The fuzz test (tests/fuzz/run.sh) builds `unit` and `gl` again under the sanitizers.
set(IMPOSTOR_TEST_LABELS unit gl models cli farm)
foreach(label ${IMPOSTOR_TEST_LABELS})
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*.cpp)
    list(SORT sources)
    if(label STREQUAL "gl" AND NOT TARGET octahedral_baseline)  # benchmarks not built: no baseline to check
        list(FILTER sources EXCLUDE REGEX "test_octahedral[.]cpp$")
    endif()
    set(target impostor_${label}_tests)
    add_executable(${target} ${sources})
    # Each test source has its own anonymous-namespace helpers (Worst, readJson, ...): compiled one by one.
    set_target_properties(${target} PROPERTIES UNITY_BUILD OFF)
    target_precompile_headers(${target} PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <filesystem> <string> <vector>
                              <glm/glm.hpp> <libbake/atlas.h> <libbake/bake.h> <libbake/error.h>)
    # libpreview/src: gl/gl_api.h, the GL entry points a test that calls GL itself uses.
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/libpreview/src)
    target_link_libraries(${target} PRIVATE impostor_cli libbake libtrace libpreview GTest::gtest_main
                                            OpenImageIO::OpenImageIO TBB::tbb)
    target_compile_options(${target} PRIVATE ${IMPOSTOR_WARNINGS})
    target_compile_definitions(${target} PRIVATE
        IMPOSTOR_MODELS_DIR="${IMPOSTOR_MODELS_DIR}"
        IMPOSTOR_EXE="$<TARGET_FILE:impostor>"
        IMPOSTOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        IMPOSTOR_ES_SHADER_DIR="${PROJECT_BINARY_DIR}/libpreview/es")
    add_dependencies(${target} impostor es_shaders)
    set(properties TIMEOUT 600 LABELS ${label})
    if(label STREQUAL "farm")  # each test starts its own cluster: one at a time
        set(properties TIMEOUT 900 LABELS ${label} RESOURCE_LOCK slurm_cluster)
    endif()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endforeach()
# gl/test_octahedral.cpp checks the octahedral baseline the benchmarks compare with (bench/octahedral.h).
if(TARGET octahedral_baseline)
    target_link_libraries(impostor_gl_tests PRIVATE octahedral_baseline)
endif()

# The installed package, used by a project of its own (tests/consumer): find_package(impostor) and a bake.
add_test(NAME Package.ConsumerBakesThroughTheInstalledLibrary
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(Package.ConsumerBakesThroughTheInstalledLibrary PROPERTIES LABELS package TIMEOUT 600)

# Every shader variant through glslangValidator, the reference compiler (tests/shaders): the source a port
# compiles (IMPOSTOR_INSTRUMENT 0) included, which no Mesa test builds. About 5 s; skipped with one line
# where glslang-tools is missing.
add_test(NAME Shaders.EveryVariantCompilesWithGlslang
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/shaders-check
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/shaders/validate_shaders.cmake)
set_tests_properties(Shaders.EveryVariantCompilesWithGlslang PROPERTIES LABELS shaders TIMEOUT 300
                     SKIP_REGULAR_EXPRESSION "shaders: skipped")

# The sanitized half (tests/fuzz/run.sh): a build of the fuzz targets and the unit and gl executables with
# clang, ASan and UBSan, then, beside each other and the rest of the suite, the fuzz targets over their seeds
# and a bounded seeded campaign, and the unit and gl tests under the sanitizers. The build is the longest
# test: COST makes ctest start it first, so `ctest -j2` runs the rest beside it.
set(IMPOSTOR_FUZZ_ARGS ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${IMPOSTOR_MODELS_DIR})
add_test(NAME Fuzz.SanitizedBuild COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh build ${IMPOSTOR_FUZZ_ARGS})
set_tests_properties(Fuzz.SanitizedBuild PROPERTIES LABELS fuzz TIMEOUT 1500 SKIP_RETURN_CODE 77 COST 10000
                                                     FIXTURES_SETUP sanitized)
# FUZZ_RUNS: each target also runs 10 000 mutated inputs from a fixed seed (about a minute in all here).
add_test(NAME Fuzz.TargetsFindNothing COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh fuzz ${IMPOSTOR_FUZZ_ARGS})
set_tests_properties(Fuzz.TargetsFindNothing PROPERTIES LABELS fuzz TIMEOUT 900 SKIP_RETURN_CODE 77 COST 9000
                                                         FIXTURES_REQUIRED sanitized ENVIRONMENT "FUZZ_RUNS=10000")
add_test(NAME Fuzz.UnitAndGlUnderSanitizers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh tests ${IMPOSTOR_FUZZ_ARGS})
set_tests_properties(Fuzz.UnitAndGlUnderSanitizers PROPERTIES LABELS fuzz TIMEOUT 900 SKIP_RETURN_CODE 77 COST 9000
                                                               FIXTURES_REQUIRED sanitized)

# The WebGL2 port in headless chromium against the preview (web/test/: npm test), and ktx-parse reading the
# shader data's KTX2 files.
# One ctest test per file of web/test/ (npm test runs them all), started early (COST) so that a long one does
# not run alone at the end of `ctest -j2`.
file(GLOB web_tests CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/web/test ${PROJECT_SOURCE_DIR}/web/test/*.test.mjs)
foreach(file IN LISTS web_tests)
    string(REPLACE ".test.mjs" "" name "${file}")
    add_test(NAME Web.${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/run.sh $<TARGET_FILE:impostor> ${PROJECT_BINARY_DIR}/libpreview/es
                     ${IMPOSTOR_MODELS_DIR} ${file})
    set_tests_properties(Web.${name} PROPERTIES LABELS web TIMEOUT 600 COST 5000)
endforeach()
