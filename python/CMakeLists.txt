# The Python package `twip`: the extension module twip._twip (pybind11) over the library, and the
# package's Python files. Both go to build/python/twip, so that PYTHONPATH=build/python imports the
# package of this build; `pip install .` (setup.py) builds the same target and installs it.
file(GLOB binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_twip ${binding_sources})
target_link_libraries(_twip PRIVATE twip::report)
target_include_directories(_twip PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set(package_dir ${PROJECT_BINARY_DIR}/python/twip)
set_target_properties(_twip PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/twip/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/twip/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/twip/py.typed)
set(copied)
foreach(f ${package_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f}
                     ${package_dir}/${name} DEPENDS ${f} VERBATIM)
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(twip_python_files ALL DEPENDS ${copied})
add_dependencies(_twip twip_python_files)
