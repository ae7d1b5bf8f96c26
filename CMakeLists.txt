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
option(SEAIC_BUILD_FRI_HOST "Build seaic-fri-host (needs nlohmann/json: Debian's nlohmann-json3-dev)" ${SEAIC_TOP_LEVEL})
if(SKBUILD)
  set(SEAIC_BUILD_PYTHON ON)
  set(SEAIC_BUILD_TESTS OFF)
endif()


# orocos_kdl's Debian config exports no target, only a library name and include directories: an imported target
# made here, and made again by seaicConfig.cmake on the consumer's side (so that no path is baked into the export).
include(cmake/seaicDependencies.cmake)

# ---------------------------------------------------------------- the libraries
# seaic::core is what a robot's host links: the model (URDF, kinematics, dynamics), the control law (spring, safety
# layer, tanks, contact, safety functions, the 1-DOF and arm controllers) and the independent safety checks
# (monitor, ISO/TS 15066). seaic::sim adds what only simulations use: the exact plant and the episode runner.
# seaic::seaic is both (what find_package(seaic) users linked before the split).
function(seaic_library target export_name)
  add_library(${target} STATIC ${ARGN})
  add_library(seaic::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${export_name}
                                             CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
    $<INSTALL_INTERFACE:include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
  # seaic never reads errno: the square roots of the step compile to one instruction instead of a call path.
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
endfunction()

seaic_library(seaic_core core
  cpp/src/model/urdf.cpp
  cpp/src/model/robot_model.cpp
  cpp/src/model/robot_data.cpp
  cpp/src/model/kdl_dynamics.cpp
  cpp/src/model/algorithms.cpp
  cpp/src/model/reflected_mass.cpp
  cpp/src/control/spatial_spring.cpp
  cpp/src/control/safety_layer.cpp
  cpp/src/control/safety_functions.cpp
  cpp/src/control/controller_params.cpp
  cpp/src/control/contact.cpp
  cpp/src/control/energy_tanks.cpp
  cpp/src/control/controller.cpp
  cpp/src/control/one_dof_controller.cpp
  cpp/src/control/monitor_config.cpp
  cpp/src/safety/energy_monitor.cpp
  cpp/src/safety/iso15066.cpp
  cpp/src/safety/invariants.cpp
)
target_link_libraries(seaic_core PUBLIC Eigen3::Eigen seaic::orocos_kdl
                                 PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge seaic::tinyxml)

seaic_library(seaic_sim sim
  cpp/src/sim/exact_plant.cpp
  cpp/src/sim/campaign.cpp
)
target_link_libraries(seaic_sim PUBLIC seaic_core)

# seaic::hw talks to robots: KUKA FRI 1.0's datagrams and the remote's UDP link (POSIX sockets).
seaic_library(seaic_hw hw
  cpp/src/hw/fri.cpp
  cpp/src/hw/fri_remote.cpp
  cpp/src/hw/udp.cpp
  cpp/src/hw/fri_robot.cpp
  cpp/src/hw/latency.cpp
  cpp/src/hw/control_loop.cpp
  cpp/src/hw/realtime.cpp
)
target_link_libraries(seaic_hw PUBLIC seaic_core)

# seaic-fri-host: the controller on an LWR 4+ through FRI 1.0 (or on seaic fri-emulator). Installed with the C++
# package (bin/) and in the Python package (seaic/bin/, run by `seaic fri-host`).
if(SEAIC_BUILD_FRI_HOST)
  # --params FILE.json is read with nlohmann/json (Debian's nlohmann-json3-dev, header-only; the host's alone).
  find_package(nlohmann_json 3.2 REQUIRED)
  add_executable(seaic_fri_host cpp/apps/seaic_fri_host.cpp cpp/apps/params_json.cpp)
  set_target_properties(seaic_fri_host PROPERTIES OUTPUT_NAME seaic-fri-host CXX_STANDARD 17 CXX_EXTENSIONS OFF)
  target_link_libraries(seaic_fri_host PRIVATE seaic_hw nlohmann_json::nlohmann_json)
  target_compile_options(seaic_fri_host PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
  target_compile_definitions(seaic_fri_host PRIVATE SEAIC_SOURCE_URDF_DIR="${CMAKE_CURRENT_SOURCE_DIR}/urdf")
endif()

add_library(seaic INTERFACE)
add_library(seaic::seaic ALIAS seaic)
set_target_properties(seaic PROPERTIES EXPORT_NAME seaic)
target_link_libraries(seaic INTERFACE seaic_core seaic_sim)

# ---------------------------------------------------------------- install + find_package(seaic)
if(NOT SKBUILD AND SEAIC_TOP_LEVEL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS seaic_core seaic_sim seaic_hw seaic EXPORT seaicTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(SEAIC_BUILD_FRI_HOST)
    install(TARGETS seaic_fri_host RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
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
                      cpp/bindings/monitor.cpp cpp/bindings/iso15066.cpp cpp/bindings/campaign.cpp
                      cpp/bindings/invariants.cpp)
  target_link_libraries(_core PRIVATE seaic::seaic)
  set_target_properties(_core PROPERTIES CXX_STANDARD 17 CXX_EXTENSIONS OFF)
  install(TARGETS _core LIBRARY DESTINATION seaic)
  if(SEAIC_BUILD_FRI_HOST)
    install(TARGETS seaic_fri_host RUNTIME DESTINATION seaic/bin)
  endif()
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
    tests/cpp/test_invariant_functions.cpp
    tests/cpp/test_safety_layer.cpp
    tests/cpp/test_safety.cpp
    tests/cpp/test_plant_mismatch.cpp
    tests/cpp/test_safety_functions.cpp
    tests/cpp/test_iso15066.cpp
    tests/cpp/test_contact.cpp
    tests/cpp/test_campaign.cpp
    tests/cpp/test_fri.cpp
    tests/cpp/test_fri_remote.cpp
    tests/cpp/test_control_loop.cpp
  )
  find_package(Threads REQUIRED)
  # The loop's latency tails over FRI on loopback (bench/README.md): built with the tests, run by hand.
  add_executable(seaic_bench_fri_loop bench/bench_fri_loop.cpp)
  target_link_libraries(seaic_bench_fri_loop PRIVATE seaic::seaic seaic::hw Threads::Threads)
  set_target_properties(seaic_bench_fri_loop PROPERTIES CXX_STANDARD 17 CXX_EXTENSIONS OFF)
  target_compile_definitions(seaic_bench_fri_loop PRIVATE
    SEAIC_LWR4_URDF="${CMAKE_CURRENT_SOURCE_DIR}/urdf/kuka_lwr4plus.urdf")
  target_link_libraries(seaic_tests PRIVATE seaic::seaic seaic::hw GTest::gtest GTest::gtest_main Threads::Threads)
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
