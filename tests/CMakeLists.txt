find_package(GTest REQUIRED)
include(GoogleTest)

# The helpers that the test files share (support/*.hpp, namespace twip::test): expectations on
# errors and text, relative errors, the source tree's examples and test data, the robots the tests
# are built on, reading scenarios. support/allocation_counter.cpp is not part of it: it replaces
# the global allocation functions of the executable that it is compiled into.
add_library(twip_test_support STATIC
            support/files.cpp support/numbers.cpp support/robots.cpp support/scenario.cpp
            support/sensors.cpp)
target_include_directories(twip_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(twip_test_support PUBLIC twip_lib GTest::gtest)
target_compile_definitions(twip_test_support PRIVATE TWIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# twip_test(NAME SOURCE... [PREFIX prefix] [FIXTURES fixture...] [LIBRARIES library...]
#           [DEFINITIONS definition...])
# One GoogleTest executable NAME of the sources, linked with the library and the test support;
# gtest_discover_tests registers each of its tests with CTest, under PREFIX + the test's name and
# requiring the CTest FIXTURES. LIBRARIES are linked besides, DEFINITIONS compiled in.
function(twip_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "PREFIX" "FIXTURES;LIBRARIES;DEFINITIONS")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${arg_LIBRARIES} twip_test_support twip_lib GTest::gtest
                        GTest::gtest_main)
  if(arg_DEFINITIONS)
    target_compile_definitions(${name} PRIVATE ${arg_DEFINITIONS})
  endif()
  set(discover_options DISCOVERY_TIMEOUT 60)
  if(arg_PREFIX)
    list(APPEND discover_options TEST_PREFIX ${arg_PREFIX})
  endif()
  if(arg_FIXTURES)
    list(APPEND discover_options PROPERTIES FIXTURES_REQUIRED "${arg_FIXTURES}")
  endif()
  gtest_discover_tests(${name} ${discover_options})
endfunction()

# One executable per source folder (per concern within the larger ones), its test files named
# after what they test there.

# src/model
twip_test(test_model model_test.cpp)

# Cross-check against an independent SymPy/Kane derivation (needs Debian's /usr/bin/python3 with
# python3-sympy and python3-numpy). The test kane_reference writes the CSV that the tests of
# test_kane (fixture "kane", names prefixed "kane.") read; the CSV path is compiled in as
# TWIP_KANE_CSV and the environment variable of the same name overrides it.
add_test(NAME kane_reference
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/kane/kane_reference.py
                 --out ${CMAKE_CURRENT_BINARY_DIR}/kane_reference.csv)
set_tests_properties(kane_reference PROPERTIES FIXTURES_SETUP kane TIMEOUT 300)
twip_test(test_kane kane_crosscheck_test.cpp PREFIX "kane." FIXTURES kane
          DEFINITIONS TWIP_KANE_CSV="${CMAKE_CURRENT_BINARY_DIR}/kane_reference.csv")

# src/numerics
twip_test(test_ode ode_test.cpp)
# No allocation inside a step, subnormals flushed, the inline sin/cos. The allocation counter
# counts every allocation of its executable, so every no-allocation test is here and only here.
twip_test(test_perf perf_test.cpp support/allocation_counter.cpp)

# src/drive
twip_test(test_drive drive_test.cpp)

# src/linear
twip_test(test_linear linear_test.cpp linearize_test.cpp appendix_a_transfer_test.cpp)
twip_test(test_lqr lqr_test.cpp)
twip_test(test_minimal minimal_test.cpp)

# src/estimation
twip_test(test_estimation sensors_test.cpp estimators_test.cpp)

# src/sim
twip_test(test_simulate simulate_test.cpp input_signal_test.cpp spec_test.cpp)
twip_test(test_closed_loop closed_loop_test.cpp tick_stepper_test.cpp)
twip_test(test_batch batch_test.cpp)
# Lanes<8> values in baseline code (the reference side of the comparison): GCC notes that their
# calling convention would differ from AVX-512 code; they never cross into it (all inline).
set_source_files_properties(batch_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")

# src/scenario: reading and defaults, overrides and templates, errors, the canonical round trip.
twip_test(test_scenario scenario_read_test.cpp scenario_override_test.cpp
          scenario_errors_test.cpp scenario_round_trip_test.cpp scenario_reference_test.cpp)

# src/sweep: sampler, sweep-file errors, ordered writer, RoA against independent expectations.
twip_test(test_sweep sweep_test.cpp)

# src/report: the CSV reader and the page (names prefixed "report.").
twip_test(test_report report_unit_test.cpp PREFIX "report.")

# apps/reproduce: the figures and the claims (names prefixed "figures.").
twip_test(test_figures figures_unit_test.cpp PREFIX "figures."
          LIBRARIES twip_reproduce PkgConfig::RSVG)

# The command line end to end: outputs, exit codes, nothing written on bad input.
add_test(NAME cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_linear COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_linear_test.sh
                                 $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_closed_loop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_closed_loop_test.sh
                                      $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR})
# Sweeps and the region of attraction from the command line: thread-count and --runs
# invariance, SIGINT, MPI when built.
add_test(NAME cli_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep_test.sh
                                $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR}
                                "$<$<TARGET_EXISTS:twip_mpi_sweep>:$<TARGET_FILE:twip_mpi_sweep>>")
set_tests_properties(cli_sweep PROPERTIES TIMEOUT 600)

# The HTML report: runs and reports built with twip, bad input at the command line, then every
# page opened in Debian's headless Chromium (playwright-core from src/report/web/node_modules).
# Runs, reports, screenshots and the measured load times stay in build/tests/report_out.
add_test(NAME report
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:twip>
                 ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/report_out)
set_tests_properties(report PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# twip reproduce: both reproductions, the measured values against independent expectations, the
# reports and the SVG figures in headless Chromium. Output and screenshots in
# build/tests/reproduce_out.
add_test(NAME reproduce
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.sh $<TARGET_FILE:twip>
                 ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/reproduce_out)
set_tests_properties(reproduce PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# The installed library: cmake --install, then examples/cpp built against it with
# find_package(twip) and run (the C++ quick start of the README).
add_test(NAME install
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_out)
set_tests_properties(install PROPERTIES TIMEOUT 900)

# The source's formatting (.clang-format), when clang-format and git are there to check it.
find_program(CLANG_FORMAT clang-format)
find_package(Git QUIET)
if(CLANG_FORMAT AND GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_test.sh ${PROJECT_SOURCE_DIR})
endif()

# The Python package (python/tests, pytest from Debian's /usr/bin/python3 or the interpreter it
# was built for): one CTest test per test file, against build/python and this build's CLI. The
# notebooks are executed by python.test_notebooks.
if(TARGET _twip)
  file(GLOB python_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/tests/test_*.py)
  foreach(file ${python_tests})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.${name} PROPERTIES TIMEOUT 900 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TWIP_CLI=$<TARGET_FILE:twip>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
  # `pip install .` of the checkout into a virtual environment, offline, building the module in
  # this build folder; then the package imported and run from elsewhere.
  add_test(NAME python.pip_install
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python_pip_test.sh ${Python3_EXECUTABLE}
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip_out)
  set_tests_properties(python.pip_install PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
endif()
