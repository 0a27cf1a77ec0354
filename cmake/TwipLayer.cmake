# twip_add_layer(NAME [DEPS target...] [PRIVATE_DEPS target...] [SOURCES file...])
#
# One library target per layer (folder) of src/: twip_NAME, alias twip::NAME, from the folder's
# *.cpp files (plus SOURCES), with the folder's include/ as its public headers and the folder
# itself for its internal ones. DEPS are the layers (and libraries) its public headers use; they
# are linked in one direction only, so a header of a higher layer is simply not on the include
# path: an upward include fails to build. A layer without sources is an INTERFACE target.
function(twip_add_layer name)
  cmake_parse_arguments(L "" "" "DEPS;PRIVATE_DEPS;SOURCES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  list(APPEND sources ${L_SOURCES})
  set(target twip_${name})
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target}
      PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${target} PUBLIC ${L_DEPS} PRIVATE ${L_PRIVATE_DEPS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target}
      INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} INTERFACE ${L_DEPS})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(twip::${name} ALIAS ${target})
  set_property(GLOBAL APPEND PROPERTY TWIP_LAYERS ${name})
endfunction()
