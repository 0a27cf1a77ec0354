# The paper reproductions of `twip reproduce`. The example scenarios they run and the papers'
# data files (printed numbers, claims, tolerances) are embedded, so the binary works from any
# directory and judges by what it ships.
set(embedded
    kGhaffari2015Table6=${PROJECT_SOURCE_DIR}/examples/ghaffari2015_table6.toml
    kGhaffari2015Smc=${PROJECT_SOURCE_DIR}/examples/ghaffari2015_smc.toml
    kGhaffari2015Data=${CMAKE_CURRENT_SOURCE_DIR}/data/ghaffari2015.toml
    kAppendixAData=${CMAKE_CURRENT_SOURCE_DIR}/data/appendix_a.toml)
set(embedded_files ${embedded})
list(TRANSFORM embedded_files REPLACE "^[^=]*=" "")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded.cpp
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/embed_text.py text
          ${CMAKE_CURRENT_BINARY_DIR}/embedded.cpp twip::reproduce::embedded ${embedded}
  DEPENDS ${embedded_files} ${PROJECT_SOURCE_DIR}/cmake/embed_text.py
  COMMENT "Embedding the scenarios and the paper data of twip reproduce")
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(twip_reproduce STATIC ${sources} ${CMAKE_CURRENT_BINARY_DIR}/embedded.cpp)
target_include_directories(twip_reproduce PUBLIC ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(twip_reproduce PUBLIC twip::report PRIVATE tomlplusplus::tomlplusplus)
