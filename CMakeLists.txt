cmake_minimum_required(VERSION 3.18)
project(seaic VERSION 0.1.0 DESCRIPTION "Safety- and Energy-Aware Impedance Controller" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SEAIC_BUILD_TESTS "Build the C++ unit tests (gtest, run through ctest)" ON)
option(SEAIC_BUILD_PYTHON "Build the pybind11 extension seaic._core" OFF)
option(SEAIC_BUILD_BENCHMARKS "Build the Google Benchmark suite under bench/" OFF)
if(SKBUILD)
  set(SEAIC_BUILD_PYTHON ON)
  set(SEAIC_BUILD_TESTS OFF)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)

# orocos_kdl's Debian config exports no target, only a library name and include directories.
if(NOT TARGET seaic_orocos_kdl)
  add_library(seaic_orocos_kdl INTERFACE)
  target_include_directories(seaic_orocos_kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(seaic_orocos_kdl INTERFACE ${orocos_kdl_LIBRARIES})
endif()

# ---------------------------------------------------------------- the core library
add_library(seaic STATIC
  cpp/src/robot_model.cpp
  cpp/src/robot_data.cpp
  cpp/src/kdl_dynamics.cpp
  cpp/src/algorithms.cpp
  cpp/src/spatial_spring.cpp
  cpp/src/safety_layer.cpp
  cpp/src/controller_params.cpp
  cpp/src/energy_tanks.cpp
  cpp/src/controller.cpp
  cpp/src/energy_monitor.cpp
  cpp/src/one_dof_controller.cpp
)
add_library(seaic::seaic ALIAS seaic)
set_target_properties(seaic PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME seaic)
target_include_directories(seaic PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(seaic PUBLIC Eigen3::Eigen seaic_orocos_kdl urdfdom::urdfdom_model)
target_compile_options(seaic PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

# ---------------------------------------------------------------- install + find_package(seaic)
if(NOT SKBUILD)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS seaic seaic_orocos_kdl EXPORT seaicTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY cpp/include/seaic DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES urdf/kuka_lwr4plus.urdf DESTINATION ${CMAKE_INSTALL_DATADIR}/seaic/urdf)
  install(EXPORT seaicTargets NAMESPACE seaic:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seaic)
  configure_package_config_file(cmake/seaicConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/seaicConfig.cmake
                                INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seaic)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/seaicConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/seaicConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/seaicConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seaic)
endif()

# ---------------------------------------------------------------- Python extension
if(SEAIC_BUILD_PYTHON)
  find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE cpp/bindings/module.cpp cpp/bindings/conversions.cpp
                      cpp/bindings/robot_model.cpp cpp/bindings/params.cpp cpp/bindings/controller.cpp
                      cpp/bindings/monitor.cpp)
  target_link_libraries(_core PRIVATE seaic::seaic)
  install(TARGETS _core LIBRARY DESTINATION seaic)
  install(FILES urdf/kuka_lwr4plus.urdf DESTINATION seaic/urdf)
endif()

# ---------------------------------------------------------------- tests
if(SEAIC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_executable(seaic_tests
    tests/cpp/alloc_counter.cpp
    tests/cpp/test_robot_model.cpp
    tests/cpp/test_model_errors.cpp
    tests/cpp/test_spatial_spring.cpp
    tests/cpp/test_controller.cpp
    tests/cpp/test_params_tanks_onedof.cpp
    tests/cpp/test_invariants.cpp
    tests/cpp/test_safety_layer.cpp
    tests/cpp/test_safety.cpp
  )
  find_package(Threads REQUIRED)
  target_link_libraries(seaic_tests PRIVATE seaic::seaic GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(seaic_tests PRIVATE
    SEAIC_LWR4_URDF="${CMAKE_CURRENT_SOURCE_DIR}/urdf/kuka_lwr4plus.urdf")
  include(GoogleTest)
  gtest_discover_tests(seaic_tests DISCOVERY_TIMEOUT 60)
endif()

# ---------------------------------------------------------------- benchmarks (bench/README.md)
if(SEAIC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
