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
)
target_link_libraries(impostor_tests PRIVATE libbake libtrace libpreview GTest::gtest_main OpenImageIO::OpenImageIO TBB::tbb)
target_compile_options(impostor_tests PRIVATE ${IMPOSTOR_WARNINGS})
target_compile_definitions(impostor_tests PRIVATE
    IMPOSTOR_MODELS_DIR="${IMPOSTOR_MODELS_DIR}"
    IMPOSTOR_EXE="$<TARGET_FILE:impostor>"
    IMPOSTOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(impostor_tests impostor)
gtest_discover_tests(impostor_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
