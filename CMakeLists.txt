cmake_minimum_required(VERSION 3.25)
project(twip VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_compile_options(-Wall -Wextra -Wpedantic)

# The library: one folder per concern under src/twip.
add_library(twip_lib
  src/twip/model/params.cpp
  src/twip/model/dynamics.cpp
  src/twip/sim/input.cpp
  src/twip/scenario/scenario.cpp
  src/twip/sim/simulate.cpp
  src/twip/analysis/path.cpp
  src/twip/analysis/compare.cpp
  src/twip/io/output.cpp
  src/twip/io/linear_output.cpp
  src/twip/linear/state_space.cpp
  src/twip/linear/transfer_function.cpp
  src/twip/linear/responses.cpp
  src/twip/linear/minimal.cpp
  src/twip/drive/dc_motor.cpp
  src/twip/linear/linearize.cpp
  src/twip/control/lqr.cpp
)
target_include_directories(twip_lib PUBLIC src)
target_link_libraries(twip_lib PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_link_libraries(twip_lib PRIVATE tomlplusplus::tomlplusplus)
set_target_properties(twip_lib PROPERTIES OUTPUT_NAME twip)

# The command line: a thin layer over the library.
add_executable(twip src/twip/cli/main.cpp)
target_link_libraries(twip PRIVATE twip_lib CLI11::CLI11)

# Benchmarks (Google Benchmark), built on request: cmake --build build --target twip_bench
add_subdirectory(bench EXCLUDE_FROM_ALL)

option(TWIP_BUILD_TESTS "Build the test suite" ON)
if(TWIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
