find_package(benchmark REQUIRED)
add_executable(seaic_bench bench_seaic.cpp)
target_link_libraries(seaic_bench PRIVATE seaic::seaic benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(seaic_bench PRIVATE SEAIC_LWR4_URDF="${PROJECT_SOURCE_DIR}/urdf/kuka_lwr4plus.urdf")
target_compile_options(seaic_bench PRIVATE -O3)

# Pinocchio, the optional baseline, from PyPI's `pin` wheel (its cmeel.prefix has the headers and libraries).
# Its CMake package drags in its own urdfdom and console_bridge, which would clash with Debian's that
# seaic links, so only its headers (and Boost's, from the same prefix) are used: the algorithms are templates.
set(SEAIC_PINOCCHIO_PREFIX "" CACHE PATH "cmeel.prefix of the pip package 'pin' (empty: no Pinocchio baseline)")
if(SEAIC_PINOCCHIO_PREFIX AND EXISTS "${SEAIC_PINOCCHIO_PREFIX}/include/pinocchio/multibody.hpp")
  message(STATUS "seaic benchmarks: Pinocchio headers in ${SEAIC_PINOCCHIO_PREFIX}: building the baseline")
  add_executable(seaic_bench_pinocchio bench_pinocchio.cpp)
  target_include_directories(seaic_bench_pinocchio SYSTEM PRIVATE "${SEAIC_PINOCCHIO_PREFIX}/include")
  target_compile_definitions(seaic_bench_pinocchio PRIVATE
    SEAIC_LWR4_URDF="${PROJECT_SOURCE_DIR}/urdf/kuka_lwr4plus.urdf"
    BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    BOOST_FUSION_INVOKE_MAX_ARITY=12)
  target_link_libraries(seaic_bench_pinocchio PRIVATE seaic::seaic benchmark::benchmark benchmark::benchmark_main)
  target_compile_options(seaic_bench_pinocchio PRIVATE -O3 -Wno-deprecated-declarations)
else()
  message(STATUS "seaic benchmarks: no Pinocchio (set SEAIC_PINOCCHIO_PREFIX; bench/README.md): baseline skipped")
endif()

# The C++ step callable from Python (bench_python.py pairs it with the step through the bindings); needs
# pybind11's CMake package (bench/run.sh passes the one in the venv).
find_package(Python 3.9 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python_FOUND AND pybind11_FOUND)
  pybind11_add_module(seaic_step_loop MODULE bench_step_loop.cpp)
  target_link_libraries(seaic_step_loop PRIVATE seaic::seaic)
  target_compile_definitions(seaic_step_loop PRIVATE SEAIC_LWR4_URDF="${PROJECT_SOURCE_DIR}/urdf/kuka_lwr4plus.urdf")
  target_compile_options(seaic_step_loop PRIVATE -O3)
else()
  message(STATUS "seaic benchmarks: no Python development files or pybind11: the paired Python overhead is skipped")
endif()
