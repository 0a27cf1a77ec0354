find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per concern; gtest_discover_tests registers each TEST with CTest.
function(twip_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE twip_lib GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TWIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

twip_test(test_model model_test.cpp)

# Cross-check against an independent SymPy/Kane derivation (needs Debian's /usr/bin/python3 with
# python3-sympy and python3-numpy). The test kane_reference writes the CSV that the tests of
# test_kane (fixture "kane", names prefixed "kane.") read; the CSV path is compiled in as
# TWIP_KANE_CSV and the environment variable of the same name overrides it.
add_test(NAME kane_reference
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/kane/kane_reference.py
                 --out ${CMAKE_CURRENT_BINARY_DIR}/kane_reference.csv)
set_tests_properties(kane_reference PROPERTIES FIXTURES_SETUP kane TIMEOUT 300)
add_executable(test_kane kane_crosscheck_test.cpp)
target_link_libraries(test_kane PRIVATE twip_lib GTest::gtest GTest::gtest_main)
target_compile_definitions(test_kane PRIVATE
                           TWIP_KANE_CSV="${CMAKE_CURRENT_BINARY_DIR}/kane_reference.csv")
gtest_discover_tests(test_kane TEST_PREFIX "kane." DISCOVERY_TIMEOUT 60
                     PROPERTIES FIXTURES_REQUIRED kane)
twip_test(test_scenario scenario_test.cpp)
twip_test(test_ode ode_test.cpp)
twip_test(test_batch batch_test.cpp)
# Lanes<8> values in baseline code (the reference side of the comparison): GCC notes that their
# calling convention would differ from AVX-512 code; they never cross into it (all inline).
set_source_files_properties(batch_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
twip_test(test_simulate simulate_test.cpp)

# The command line end to end: outputs, exit codes, nothing written on bad input.
add_test(NAME cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR})
twip_test(test_linear linear_test.cpp)
twip_test(test_drive drive_test.cpp)
twip_test(test_minimal minimal_test.cpp)
add_test(NAME cli_linear COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_linear_test.sh
                                 $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR})

# The HTML report: runs and reports built with twip, bad input at the command line, then every
# page opened in Debian's headless Chromium (playwright-core from src/report/web/node_modules).
# Runs, reports, screenshots and the measured load times stay in build/tests/report_out.
add_test(NAME report
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:twip>
                 ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/report_out)
set_tests_properties(report PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
add_executable(test_report report_unit_test.cpp)
target_link_libraries(test_report PRIVATE twip_lib GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_report TEST_PREFIX "report." DISCOVERY_TIMEOUT 60)
twip_test(test_sensors sensors_test.cpp)
twip_test(test_lqr lqr_test.cpp)
twip_test(test_closed_loop closed_loop_test.cpp)
add_test(NAME cli_closed_loop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_closed_loop_test.sh
                                      $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR})
# No allocation inside a step, subnormals flushed, the inline sin/cos (counts every allocation of
# its executable, so it stays a separate one).
twip_test(test_perf perf_test.cpp)
# twip reproduce: both reproductions, the measured values against independent expectations, the
# reports and the SVG figures in headless Chromium. Output and screenshots in
# build/tests/reproduce_out.
add_test(NAME reproduce
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.sh $<TARGET_FILE:twip>
                 ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/reproduce_out)
set_tests_properties(reproduce PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
add_executable(test_figures figures_unit_test.cpp)
target_link_libraries(test_figures PRIVATE twip_reproduce twip_lib GTest::gtest GTest::gtest_main
                      PkgConfig::RSVG)
gtest_discover_tests(test_figures TEST_PREFIX "figures." DISCOVERY_TIMEOUT 60)

# Sweeps and the region of attraction (src/twip/sweep): sampler, sweep-file errors, ordered
# writer, RoA against independent expectations; then the command line end to end (thread-count
# and --runs invariance, SIGINT, MPI when built).
twip_test(test_sweep sweep_test.cpp)
add_test(NAME cli_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep_test.sh
                                $<TARGET_FILE:twip> ${PROJECT_SOURCE_DIR}
                                "$<$<TARGET_EXISTS:twip_mpi_sweep>:$<TARGET_FILE:twip_mpi_sweep>>")
set_tests_properties(cli_sweep PROPERTIES TIMEOUT 600)
