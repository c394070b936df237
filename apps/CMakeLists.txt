add_executable(impostor
    impostor/main.cpp
    impostor/progress.cpp
    impostor/cmd_bake.cpp
    impostor/cmd_info.cpp
    impostor/cmd_preview.cpp
    impostor/cmd_verify.cpp
    impostor/view_options.cpp
)
target_link_libraries(impostor PRIVATE libbake libpreview CLI11::CLI11)
target_compile_options(impostor PRIVATE ${IMPOSTOR_WARNINGS})
