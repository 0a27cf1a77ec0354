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
# PNG figures: librsvg renders the report's SVG figures with cairo.
find_package(PkgConfig REQUIRED)
pkg_check_modules(RSVG REQUIRED IMPORTED_TARGET librsvg-2.0 cairo)

add_compile_options(-Wall -Wextra -Wpedantic)
# The field lists (twip/common/fields.hpp) name only the members they set, with designated
# initializers; GCC 12 warns about the others, which keep their defaults by design (GCC 13 no
# longer warns for designated initializers).
add_compile_options(-Wno-missing-field-initializers)
# Never fuse a*b + c into one rounding: the SIMD lanes of sim/batch.cpp, compiled for AVX2 and
# AVX-512 (which have FMA), must round exactly as the scalar code does. No effect on the x86-64
# baseline, which has no FMA.
add_compile_options(-ffp-contract=off)

# The report front end (src/report/web: uPlot, three.js), bundled by esbuild into one JS and one
# CSS file and embedded in the library, so `twip report` needs no files at run time. The npm
# packages come from `npm ci` in src/report/web (scripts/setup.sh).
set(TWIP_REPORT_DIR ${PROJECT_SOURCE_DIR}/src/report/web)
set(TWIP_ESBUILD ${TWIP_REPORT_DIR}/node_modules/.bin/esbuild)
if(NOT EXISTS ${TWIP_ESBUILD})
  message(FATAL_ERROR
          "${TWIP_ESBUILD} is missing: run scripts/setup.sh (it runs npm ci in src/report/web)")
endif()
file(GLOB_RECURSE TWIP_REPORT_SOURCES CONFIGURE_DEPENDS ${TWIP_REPORT_DIR}/src/*)
set(TWIP_BUNDLE_DIR ${CMAKE_CURRENT_BINARY_DIR}/report)
add_custom_command(
  OUTPUT ${TWIP_BUNDLE_DIR}/bundle.js ${TWIP_BUNDLE_DIR}/bundle.css
  COMMAND ${TWIP_ESBUILD} ${TWIP_REPORT_DIR}/src/main.js --bundle --minify --format=iife
          --target=es2020 --legal-comments=none --log-level=warning
          --outfile=${TWIP_BUNDLE_DIR}/bundle.js
  DEPENDS ${TWIP_REPORT_SOURCES} ${TWIP_REPORT_DIR}/package-lock.json
  WORKING_DIRECTORY ${TWIP_REPORT_DIR}
  COMMENT "Bundling the report front end (esbuild)")
add_custom_command(
  OUTPUT ${TWIP_BUNDLE_DIR}/report_bundle.cpp
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/embed_text.py report
          ${TWIP_BUNDLE_DIR}/bundle.js ${TWIP_BUNDLE_DIR}/bundle.css
          ${TWIP_BUNDLE_DIR}/report_bundle.cpp
  DEPENDS ${TWIP_BUNDLE_DIR}/bundle.js ${TWIP_BUNDLE_DIR}/bundle.css
          ${PROJECT_SOURCE_DIR}/cmake/embed_text.py
  COMMENT "Embedding the report front end")

# The library (one folder per concern under src/, public headers in each folder's include/).
file(GLOB TWIP_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*/*.cpp)
add_library(twip_lib ${TWIP_LIB_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/report/report_bundle.cpp)
file(GLOB TWIP_INCLUDE_DIRS LIST_DIRECTORIES true ${PROJECT_SOURCE_DIR}/src/*/include)
target_include_directories(twip_lib PUBLIC ${TWIP_INCLUDE_DIRS}
                           PRIVATE ${PROJECT_SOURCE_DIR}/src/sim)
find_package(Threads REQUIRED)
target_link_libraries(twip_lib PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(twip_lib PRIVATE tomlplusplus::tomlplusplus PkgConfig::RSVG)
set_target_properties(twip_lib PROPERTIES OUTPUT_NAME twip)

# The paper reproductions of `twip reproduce` (apps/reproduce), an application of the library.
# The example scenarios they run and the papers' data files (printed numbers, claims,
# tolerances) are embedded, so the binary works from any directory and judges by what it ships.
set(TWIP_REPRODUCE_DIR ${PROJECT_SOURCE_DIR}/apps/reproduce)
set(TWIP_REPRODUCE_EMBEDDED
    kGhaffari2015Table6=${PROJECT_SOURCE_DIR}/examples/ghaffari2015_table6.toml
    kGhaffari2015Smc=${PROJECT_SOURCE_DIR}/examples/ghaffari2015_smc.toml
    kGhaffari2015Data=${TWIP_REPRODUCE_DIR}/data/ghaffari2015.toml
    kAppendixAData=${TWIP_REPRODUCE_DIR}/data/appendix_a.toml)
set(TWIP_REPRODUCE_EMBEDDED_FILES ${TWIP_REPRODUCE_EMBEDDED})
list(TRANSFORM TWIP_REPRODUCE_EMBEDDED_FILES REPLACE "^[^=]*=" "")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/reproduce/embedded.cpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/reproduce
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/embed_text.py text
          ${CMAKE_CURRENT_BINARY_DIR}/reproduce/embedded.cpp twip::report::embedded
          ${TWIP_REPRODUCE_EMBEDDED}
  DEPENDS ${TWIP_REPRODUCE_EMBEDDED_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_text.py
  COMMENT "Embedding the scenarios and the paper data of twip reproduce")
file(GLOB TWIP_REPRODUCE_SOURCES CONFIGURE_DEPENDS ${TWIP_REPRODUCE_DIR}/*.cpp)
add_library(twip_reproduce STATIC ${TWIP_REPRODUCE_SOURCES}
            ${CMAKE_CURRENT_BINARY_DIR}/reproduce/embedded.cpp)
target_include_directories(twip_reproduce PUBLIC ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(twip_reproduce PUBLIC twip_lib PRIVATE tomlplusplus::tomlplusplus)

# The command line: a thin layer over the library.
add_executable(twip apps/cli/main.cpp apps/cli/sweep_commands.cpp)
target_link_libraries(twip PRIVATE twip_reproduce twip_lib CLI11::CLI11)

# The same sweeps across MPI ranks (OpenMPI from Debian: libopenmpi-dev, openmpi-bin), built only
# when MPI is found. docs/sweeps.md.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_executable(twip_mpi_sweep apps/cli/mpi_sweep_main.cpp)
  target_link_libraries(twip_mpi_sweep PRIVATE twip_lib CLI11::CLI11 MPI::MPI_CXX)
else()
  message(STATUS "MPI not found: twip_mpi_sweep is not built")
endif()

# Benchmarks (Google Benchmark), built on request: cmake --build build --target twip_bench
add_subdirectory(bench EXCLUDE_FROM_ALL)

option(TWIP_BUILD_TESTS "Build the test suite" ON)
if(TWIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# GCC notes that 64-byte vectors change the calling convention between AVX-512 and other code;
# batch.cpp's kernels inline all they call (flatten) but libm's scalar sincos, so no vector
# crosses such a boundary.
set_source_files_properties(src/sim/batch.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
