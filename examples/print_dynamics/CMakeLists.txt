# A C++ host that uses an installed seaic through find_package (built by scripts/test.sh).
cmake_minimum_required(VERSION 3.18)
project(seaic_print_dynamics LANGUAGES CXX)
find_package(seaic 0.2 REQUIRED)
add_executable(print_dynamics main.cpp)
target_link_libraries(print_dynamics PRIVATE seaic::core)
target_compile_definitions(print_dynamics PRIVATE SEAIC_URDF_DIR="${seaic_URDF_DIR}")
