# The report front end (web/: uPlot, three.js), bundled by esbuild into one JS and one CSS file
# and embedded in the library, so `twip report` needs no files at run time. The npm packages
# come from `npm ci` in web/ (scripts/setup.sh). PNG figures: librsvg renders the SVG figures.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_package(PkgConfig REQUIRED)
pkg_check_modules(RSVG REQUIRED IMPORTED_TARGET GLOBAL librsvg-2.0 cairo)
set(web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(esbuild ${web}/node_modules/.bin/esbuild)
if(NOT EXISTS ${esbuild})
  message(FATAL_ERROR "${esbuild} is missing: run scripts/setup.sh (it runs npm ci in "
                      "src/report/web), or configure with -DTWIP_BUILD_APPS=OFF")
endif()
file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS ${web}/src/*)
set(bundle ${CMAKE_CURRENT_BINARY_DIR})
add_custom_command(
  OUTPUT ${bundle}/bundle.js ${bundle}/bundle.css
  COMMAND ${esbuild} ${web}/src/main.js --bundle --minify --format=iife
          --target=es2020 --legal-comments=none --log-level=warning
          --outfile=${bundle}/bundle.js
  DEPENDS ${web_sources} ${web}/package-lock.json
  WORKING_DIRECTORY ${web}
  COMMENT "Bundling the report front end (esbuild)")
add_custom_command(
  OUTPUT ${bundle}/report_bundle.cpp
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/embed_text.py report
          ${bundle}/bundle.js ${bundle}/bundle.css ${bundle}/report_bundle.cpp
  DEPENDS ${bundle}/bundle.js ${bundle}/bundle.css ${PROJECT_SOURCE_DIR}/cmake/embed_text.py
  COMMENT "Embedding the report front end")
twip_add_layer(report DEPS twip::sweep SOURCES ${bundle}/report_bundle.cpp
               PRIVATE_DEPS PkgConfig::RSVG)
