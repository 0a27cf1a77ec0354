# The C++ quick start, built against an installed twip:
#   cmake --install build --prefix /tmp/twip
#   cmake -S examples/cpp -B /tmp/quickstart -DCMAKE_PREFIX_PATH=/tmp/twip
#   cmake --build /tmp/quickstart && /tmp/quickstart/table6 && /tmp/quickstart/own_controller
cmake_minimum_required(VERSION 3.25)
project(twip_quickstart LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The numerical core needs Eigen alone; the component `files` (scenario files, run folders) also
# needs toml++ and nlohmann-json.
find_package(twip 0.1 REQUIRED OPTIONAL_COMPONENTS files)

add_executable(table6 table6.cpp)
target_link_libraries(table6 PRIVATE twip::sim)
add_executable(own_controller own_controller.cpp)
target_link_libraries(own_controller PRIVATE twip::sim)
if(twip_files_FOUND)
  add_executable(run_scenario run_scenario.cpp)
  target_link_libraries(run_scenario PRIVATE twip::io)
endif()
