find_package(benchmark REQUIRED)
add_executable(twip_bench bench_plant.cpp)
target_link_libraries(twip_bench PRIVATE twip_lib benchmark::benchmark)
# cli/keep_freed_memory.hpp: the benchmarks keep freed memory as the sweep commands do.
target_include_directories(twip_bench PRIVATE ${PROJECT_SOURCE_DIR}/apps)
target_compile_definitions(twip_bench PRIVATE TWIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Instruction counts (bench/count_instructions.sh runs it under callgrind).
add_executable(twip_count count_ops.cpp)
target_link_libraries(twip_count PRIVATE twip_lib)

# Peer comparison (bench/compare_peers.sh): twip's side, and the same robot in MuJoCo when
# Debian's libmujoco-dev is installed.
add_executable(twip_peer peers/twip_peer.cpp)
target_link_libraries(twip_peer PRIVATE twip_lib)
# Header and library directly: Debian 12's mujocoConfig.cmake names /usr/include/libqhull_r/,
# which does not exist without libqhull-dev, and would fail the whole configure.
find_path(TWIP_MUJOCO_INCLUDE mujoco/mujoco.h)
find_library(TWIP_MUJOCO_LIBRARY mujoco)
if(TWIP_MUJOCO_INCLUDE AND TWIP_MUJOCO_LIBRARY)
  add_executable(twip_mujoco peers/twip_mujoco.cpp)
  target_include_directories(twip_mujoco PRIVATE ${TWIP_MUJOCO_INCLUDE})
  target_link_libraries(twip_mujoco PRIVATE twip_lib ${TWIP_MUJOCO_LIBRARY})
endif()
