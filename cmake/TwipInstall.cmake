# `cmake --install` of the library: the numerical core as the package twip (find_package(twip)),
# the file formats as its component `files` (find_package(twip COMPONENTS files)). The report and
# the applications are not installed: they are twip's own tools.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(TWIP_CORE_LAYERS common numerics model drive linear estimation control sim analysis)
set(TWIP_FILE_LAYERS scenario io sweep)
set(TWIP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/twip)

function(twip_install_layers export)
  foreach(layer ${ARGN})
    install(TARGETS twip_${layer} EXPORT ${export}
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/${layer}/include/
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endforeach()
  install(EXPORT ${export} NAMESPACE twip:: DESTINATION ${TWIP_CMAKE_DIR})
endfunction()

twip_install_layers(twipTargets ${TWIP_CORE_LAYERS})
if(NOT TWIP_CORE_ONLY)
  twip_install_layers(twipFileTargets ${TWIP_FILE_LAYERS})
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/twipConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/twipConfig.cmake
                              INSTALL_DESTINATION ${TWIP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/twipConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/twipConfig.cmake ${PROJECT_BINARY_DIR}/twipConfigVersion.cmake
        DESTINATION ${TWIP_CMAKE_DIR})
