cmake_minimum_required(VERSION 3.18)
# The one version source: this line (pyproject.toml reads it, seaic.__version__ from the installed metadata).
project(seaic VERSION 0.2.0 DESCRIPTION "Safety- and Energy-Aware Impedance Controller" LANGUAGES CXX)

if(PROJECT_IS_TOP_LEVEL OR CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(SEAIC_TOP_LEVEL ON)
else()
  set(SEAIC_TOP_LEVEL OFF)  # add_subdirectory(seaic): the parent project decides the build type
endif()
if(SEAIC_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SEAIC_BUILD_TESTS "Build the C++ unit tests (gtest, run through ctest)" ${SEAIC_TOP_LEVEL})
option(SEAIC_BUILD_PYTHON "Build the pybind11 extension seaic._core" OFF)
option(SEAIC_BUILD_BENCHMARKS "Build the Google Benchmark suite under bench/" OFF)
if(SKBUILD)
  set(SEAIC_BUILD_PYTHON ON)
  set(SEAIC_BUILD_TESTS OFF)
endif()


# orocos_kdl's Debian config exports no target, only a library name and include directories: an imported target
# made here, and made again by seaicConfig.cmake on the consumer's side (so that no path is baked into the export).
include(cmake/seaicDependencies.cmake)

# ---------------------------------------------------------------- the core library
add_library(seaic STATIC
  cpp/src/robot_model.cpp
  cpp/src/robot_data.cpp
  cpp/src/kdl_dynamics.cpp
  cpp/src/algorithms.cpp
  cpp/src/spatial_spring.cpp
  cpp/src/safety_layer.cpp
  cpp/src/safety_functions.cpp
  cpp/src/controller_params.cpp
  cpp/src/campaign.cpp
  cpp/src/contact.cpp
  cpp/src/energy_tanks.cpp
  cpp/src/controller.cpp
  cpp/src/energy_monitor.cpp
  cpp/src/iso15066.cpp
  cpp/src/exact_plant.cpp
  cpp/src/one_dof_controller.cpp
)
add_library(seaic::seaic ALIAS seaic)
set_target_properties(seaic PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME seaic)
target_compile_features(seaic PUBLIC cxx_std_17)
set_target_properties(seaic PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_include_directories(seaic PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(seaic PUBLIC Eigen3::Eigen seaic::orocos_kdl
                            PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge seaic::tinyxml)
target_compile_options(seaic PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
# seaic never reads errno: the square roots of the step compile to one instruction instead of a call path.
target_compile_options(seaic PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)

# ---------------------------------------------------------------- install + find_package(seaic)
if(NOT SKBUILD AND SEAIC_TOP_LEVEL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS seaic EXPORT seaicTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY cpp/include/seaic DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES urdf/kuka_lwr4plus.urdf urdf/kuka_iiwa14.urdf urdf/franka_panda.urdf DESTINATION ${CMAKE_INSTALL_DATADIR}/seaic/urdf)
  install(EXPORT seaicTargets NAMESPACE seaic:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seaic)
  install(FILES cmake/seaicDependencies.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seaic)
  configure_package_config_file(cmake/seaicConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/seaicConfig.cmake
                                INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seaic)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/seaicConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/seaicConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/seaicConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seaic)
endif()

# ---------------------------------------------------------------- Python extension
if(SEAIC_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE cpp/bindings/module.cpp cpp/bindings/conversions.cpp
                      cpp/bindings/robot_model.cpp cpp/bindings/params.cpp cpp/bindings/controller.cpp
                      cpp/bindings/monitor.cpp cpp/bindings/iso15066.cpp cpp/bindings/campaign.cpp)
  target_link_libraries(_core PRIVATE seaic::seaic)
  set_target_properties(_core PROPERTIES CXX_STANDARD 17 CXX_EXTENSIONS OFF)
  install(TARGETS _core LIBRARY DESTINATION seaic)
  install(FILES urdf/kuka_lwr4plus.urdf urdf/kuka_iiwa14.urdf urdf/franka_panda.urdf DESTINATION seaic/urdf)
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
    tests/cpp/test_plant_mismatch.cpp
    tests/cpp/test_safety_functions.cpp
    tests/cpp/test_iso15066.cpp
    tests/cpp/test_contact.cpp
    tests/cpp/test_campaign.cpp
  )
  find_package(Threads REQUIRED)
  target_link_libraries(seaic_tests PRIVATE seaic::seaic GTest::gtest GTest::gtest_main Threads::Threads)
  set_target_properties(seaic_tests PROPERTIES CXX_STANDARD 17 CXX_EXTENSIONS OFF)
  target_compile_definitions(seaic_tests PRIVATE
    SEAIC_LWR4_URDF="${CMAKE_CURRENT_SOURCE_DIR}/urdf/kuka_lwr4plus.urdf"
    SEAIC_PANDA_URDF="${CMAKE_CURRENT_SOURCE_DIR}/urdf/franka_panda.urdf")
  include(GoogleTest)
  gtest_discover_tests(seaic_tests DISCOVERY_TIMEOUT 60)
endif()

# ---------------------------------------------------------------- benchmarks (bench/README.md)
if(SEAIC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
