add_executable(impostor
    impostor/main.cpp
    impostor/progress.cpp
    impostor/cmd_bake.cpp
    impostor/cmd_info.cpp
)
target_link_libraries(impostor PRIVATE libbake CLI11::CLI11)
target_compile_options(impostor PRIVATE ${IMPOSTOR_WARNINGS})
