cmake_minimum_required(VERSION 3.25)
project(twip VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# What to build. The numerical core (src/common ... src/analysis) needs Eigen alone; the file
# formats (scenario: toml++, io and sweep: nlohmann-json) come next; the report (Node.js and
# esbuild for its front end, librsvg, Python for embedding) and the applications last.
option(TWIP_CORE_ONLY "Build only the numerical core (needs Eigen alone)" OFF)
option(TWIP_BUILD_APPS "Build the report, the paper reproductions and the command line" ON)
option(TWIP_BUILD_TESTS "Build the test suite (needs the applications)" ON)
# The Python package (python/, pybind11): built when pybind11 is found, with the applications.
set(TWIP_BUILD_PYTHON AUTO CACHE STRING "Build the Python package: ON, OFF or AUTO (if pybind11 is found)")
if(TWIP_CORE_ONLY)
  set(TWIP_BUILD_APPS OFF)
endif()
if(NOT TWIP_BUILD_APPS)
  set(TWIP_BUILD_TESTS OFF)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(NOT TWIP_CORE_ONLY)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(Threads REQUIRED)
endif()
if(TWIP_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  # Debian's interpreter when there is one, not the first python3 on the PATH: the Python package
  # is built for it (python3-numpy and python3-pybind11 belong to it). -DPython3_EXECUTABLE=...
  # chooses another (setup.py passes the interpreter that runs pip).
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter")
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# The field lists (twip/common/fields.hpp) name only the members they set, with designated
# initializers; GCC 12 warns about the others, which keep their defaults by design (GCC 13 no
# longer warns for designated initializers).
add_compile_options(-Wno-missing-field-initializers)
# Never fuse a*b + c into one rounding: the SIMD lanes of sim/batch.cpp, compiled for AVX2 and
# AVX-512 (which have FMA), must round exactly as the scalar code does. No effect on the x86-64
# baseline, which has no FMA.
add_compile_options(-ffp-contract=off)

if(TWIP_BUILD_APPS AND NOT TWIP_BUILD_PYTHON STREQUAL "OFF")
  # pybind11 on CMake's FindPython (Python3, found above); its headers and module suffix.
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(TWIP_BUILD_PYTHON STREQUAL "ON")
    find_package(pybind11 2.10 CONFIG REQUIRED)
  else()
    find_package(pybind11 2.10 CONFIG QUIET)
  endif()
  if(pybind11_FOUND AND Python3_Development.Module_FOUND)
    set(TWIP_PYTHON ON)
  endif()
endif()
if(TWIP_PYTHON)
  # The layers' static libraries go into the extension module, a shared object. No semantic
  # interposition: a call inside the library may still be inlined, as in the executables.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

include(cmake/TwipLayer.cmake)
add_subdirectory(src)

# Everything of the library at once, for the tests and benchmarks.
add_library(twip_lib INTERFACE)
if(TWIP_BUILD_APPS)
  target_link_libraries(twip_lib INTERFACE twip::report)
elseif(NOT TWIP_CORE_ONLY)
  target_link_libraries(twip_lib INTERFACE twip::sweep)
else()
  target_link_libraries(twip_lib INTERFACE twip::analysis)
endif()

if(TWIP_BUILD_APPS)
  add_subdirectory(apps)
  # Benchmarks (Google Benchmark), built on request: cmake --build build --target twip_bench
  add_subdirectory(bench EXCLUDE_FROM_ALL)
endif()

if(TWIP_PYTHON)
  add_subdirectory(python)
endif()

if(TWIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(cmake/TwipInstall.cmake)
