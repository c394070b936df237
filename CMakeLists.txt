cmake_minimum_required(VERSION 3.22)
project(true_impostors VERSION 0.1.0 LANGUAGES CXX)

# True Impostors atlas baker (Risser, "True Impostors", GPU Gems 3 ch. 21 / 2007).
# libtrace: Embree rays through a mesh. libbake: hits -> layered atlases + manifest. apps/: the CLI.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# ccache when installed (.ci/setup installs it): a rebuild of unchanged sources, or a fresh clone on the
# same machine, compiles from the cache.
# The test sources compile with a precompiled header (tests/CMakeLists.txt), which ccache caches only when
# told that its defines and time macros do not matter.
find_program(IMPOSTOR_CCACHE ccache)
if(IMPOSTOR_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros ${IMPOSTOR_CCACHE})
endif()
# Unity builds (CMake joins a target's sources into a few translation units): the libraries, the CLI, the
# benchmarks and the fuzz targets; the tests compile one source at a time (their helpers share names) with
# a precompiled header instead. Together, on 2 cores without ccache: the sanitized build of the fuzz
# targets and the unit and gl tests 298 s -> 105 s (unity alone 254 s). Off: -DIMPOSTOR_UNITY_BUILD=OFF.
option(IMPOSTOR_UNITY_BUILD "Unity builds for the libraries and programs (tests: a precompiled header)" ON)
set(CMAKE_UNITY_BUILD ${IMPOSTOR_UNITY_BUILD})
include(GNUInstallDirs)

option(IMPOSTOR_BUILD_TESTS "Build the tests" ON)
option(IMPOSTOR_BUILD_BENCH "Build the benchmarks" ON)
option(IMPOSTOR_FUZZ "Build the libFuzzer targets with AddressSanitizer and UBSan (clang; tests/fuzz)" OFF)
if(IMPOSTOR_FUZZ)
    # Every library instrumented for coverage and sanitized; the fuzz targets add libFuzzer's main. Every UB
    # check aborts, float-cast-overflow included (it was left out while OpenMesh's readers were used).
    add_compile_options(-fsanitize=address,undefined,float-cast-overflow,fuzzer-no-link
                        -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()

find_package(embree 3.13 CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)  # the half-edge structure: topology (libbake/include/libbake/topology.h)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # KTX2 supercompression (libbake/include/libbake/ktx2.h)
# BC1-BC5 block compression (libbake/include/libbake/block_compression.h): Debian's libsquish-dev, whose
# libsquish.pc has an empty prefix (its include path reads "/include"), so found by name.
find_path(SQUISH_INCLUDE_DIR squish.h REQUIRED)
find_library(SQUISH_LIBRARY squish REQUIRED)
add_library(Squish::squish UNKNOWN IMPORTED)
set_target_properties(Squish::squish PROPERTIES IMPORTED_LOCATION ${SQUISH_LIBRARY} INTERFACE_INCLUDE_DIRECTORIES ${SQUISH_INCLUDE_DIR})
# ASTC 4x4 (--textures astc, the same header): Arm's astcenc, Debian's libastcenc-dev.
find_package(astcenc CONFIG REQUIRED)
# The preview's GL: OSMesa and EGL are opened at run time (libpreview/src/gl/gl_context.cpp), so only their
# headers are needed here; the binaries run where either library is installed.
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
find_path(EGL_INCLUDE_DIR EGL/egl.h REQUIRED)

# Debian's OpenImageIO target names /usr/include/opencv4, which does not exist without OpenCV.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
    if(dirs)
        list(FILTER dirs EXCLUDE REGEX "opencv4")
        set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
    endif()
endforeach()

set(IMPOSTOR_MODELS_DIR "${PROJECT_SOURCE_DIR}/../shared/models" CACHE PATH "Shared test models (tests skip without them)")
set(IMPOSTOR_WARNINGS -Wall -Wextra -Wshadow -Wno-missing-field-initializers)

add_subdirectory(libtrace)
add_subdirectory(libbake)
add_subdirectory(libpreview)
add_subdirectory(apps)

# Installable: the three libraries with their headers as the CMake package `impostor` (namespaced targets
# impostor::trace, impostor::bake, impostor::preview), the executable, and the reference shaders to port.
include(CMakePackageConfigHelpers)
install(TARGETS libtrace libbake libpreview EXPORT impostorTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS impostor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(lib libtrace libbake libpreview)
    install(DIRECTORY ${lib}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(DIRECTORY libpreview/shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/impostor/shaders)
set(IMPOSTOR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/impostor)
install(EXPORT impostorTargets NAMESPACE impostor:: FILE impostorTargets.cmake DESTINATION ${IMPOSTOR_CMAKE_DIR})
configure_package_config_file(libbake/cmake/impostorConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/impostorConfig.cmake
                              INSTALL_DESTINATION ${IMPOSTOR_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/impostorConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/impostorConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/impostorConfigVersion.cmake
        DESTINATION ${IMPOSTOR_CMAKE_DIR})

# The benchmarks first: the tests also check the octahedral baseline they define.
if(IMPOSTOR_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(IMPOSTOR_BUILD_TESTS)
    enable_testing()
    find_package(GTest CONFIG REQUIRED)
    add_subdirectory(tests)
endif()
if(IMPOSTOR_FUZZ)
    add_subdirectory(tests/fuzz)
endif()
