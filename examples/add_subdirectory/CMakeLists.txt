# seaic as a subproject of another CMake project (add_subdirectory), rather than installed (find_package):
# the parent decides the build type, seaic's tests and install rules stay out of the parent's build.
cmake_minimum_required(VERSION 3.18)
project(seaic_as_subproject LANGUAGES CXX)
add_subdirectory(../.. seaic)
add_executable(print_dynamics ../print_dynamics/main.cpp)
target_link_libraries(print_dynamics PRIVATE seaic::core)
target_compile_definitions(print_dynamics PRIVATE SEAIC_URDF_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../urdf")
