# The command line: a library of subcommands (tests run it in-process) and the executable around it.
add_library(impostor_cli STATIC
    impostor/cli.cpp
    impostor/progress.cpp
    impostor/bake_options.cpp
    impostor/cmd_bake.cpp
    impostor/cmd_info.cpp
    impostor/cmd_preview.cpp
    impostor/cmd_verify.cpp
    impostor/cmd_batch.cpp
    impostor/cmd_lod.cpp
    impostor/view_options.cpp
)
target_include_directories(impostor_cli PUBLIC impostor)
target_link_libraries(impostor_cli PUBLIC libbake libpreview CLI11::CLI11)
target_compile_options(impostor_cli PRIVATE ${IMPOSTOR_WARNINGS})

add_executable(impostor impostor/main.cpp)
target_link_libraries(impostor PRIVATE impostor_cli)
target_compile_options(impostor PRIVATE ${IMPOSTOR_WARNINGS})
