# ctest: install the build into a scratch prefix, configure and build tests/consumer against it with
# find_package(impostor), and run it on the shipped duck.
set(prefix ${BUILD}/consumer-test/install)
set(work ${BUILD}/consumer-test/build)
file(REMOVE_RECURSE ${BUILD}/consumer-test)
foreach(step
        "${CMAKE_COMMAND};--install;${BUILD};--prefix;${prefix}"
        "${CMAKE_COMMAND};-S;${SOURCE}/tests/consumer;-B;${work};-DCMAKE_PREFIX_PATH=${prefix};-DCMAKE_BUILD_TYPE=Release"
        "${CMAKE_COMMAND};--build;${work}"
        "${work}/consumer;${SOURCE}/examples/duck/Duck.glb;${BUILD}/consumer-test/atlas")
    execute_process(COMMAND ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "${step} failed (${rc}):\n${out}\n${err}")
    endif()
endforeach()
message(STATUS "${out}")
file(REMOVE_RECURSE ${BUILD}/consumer-test)
