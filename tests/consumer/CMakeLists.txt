# A project of someone else's that uses the installed package: find_package(impostor), one target.
cmake_minimum_required(VERSION 3.22)
project(impostor_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(impostor 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE impostor::bake)
