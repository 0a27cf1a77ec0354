# The command line: a thin layer over the library.
add_executable(twip main.cpp sweep_commands.cpp)
target_include_directories(twip PRIVATE ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(twip PRIVATE twip_reproduce twip::report CLI11::CLI11)
# build/twip, as the README runs it.
set_target_properties(twip PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The same sweeps across MPI ranks (OpenMPI from Debian: libopenmpi-dev, openmpi-bin), built only
# when MPI is found. docs/sweeps.md.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_executable(twip_mpi_sweep mpi_sweep_main.cpp)
  target_include_directories(twip_mpi_sweep PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  target_link_libraries(twip_mpi_sweep PRIVATE twip::sweep CLI11::CLI11 MPI::MPI_CXX)
  set_target_properties(twip_mpi_sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
else()
  message(STATUS "MPI not found: twip_mpi_sweep is not built")
endif()
