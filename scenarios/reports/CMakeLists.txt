# scenarios/reports: what is made of runs: metrics, CSV tables, figures, strap-force analysis,
# glTF export of a run's motion, and the report page (report.html).

# The report page's JavaScript: scenarios/reports/page/report.js with the npm packages pinned in
# page/package-lock.json (three.js, uPlot; esbuild bundles them), installed by scripts/setup.sh
# into page/node_modules. The bundle is compiled into the library and inlined into every page.
set(_page ${CMAKE_CURRENT_SOURCE_DIR}/page)
set(_esbuild ${_page}/node_modules/.bin/esbuild)
foreach(_f ${_esbuild} ${_page}/node_modules/three/package.json ${_page}/node_modules/uplot/package.json)
  if(NOT EXISTS ${_f})
    message(FATAL_ERROR "report page: ${_f} is missing (the pinned npm packages of "
                        "scenarios/reports/page/package-lock.json); run `bash scripts/setup.sh`, or "
                        "`npm ci --prefix scenarios/reports/page`")
  endif()
endforeach()
set(_bundle ${CMAKE_CURRENT_BINARY_DIR}/page)
add_custom_command(
  OUTPUT ${_bundle}/report.js ${_bundle}/report.css
  COMMAND ${_esbuild} ${_page}/report.js --bundle --format=iife
          --minify --target=es2020 --charset=utf8 --log-level=warning --outdir=${_bundle}
  DEPENDS ${_page}/report.js ${_page}/report.css ${_page}/package-lock.json
  COMMENT "Bundling the report page (esbuild: report.js, three.js, uPlot)")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DJS=${_bundle}/report.js -DCSS=${_bundle}/report.css
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp -P ${PROJECT_SOURCE_DIR}/cmake/embed_report_assets.cmake
  DEPENDS ${_bundle}/report.js ${_bundle}/report.css ${PROJECT_SOURCE_DIR}/cmake/embed_report_assets.cmake
  COMMENT "Embedding the report page bundle")

add_library(exozero_reports metrics.cpp csv_table.cpp plots.cpp strap_analysis.cpp analyze.cpp export_gltf.cpp
            subject_features.cpp run_columns.cpp run_csv.cpp series_h5.cpp report_html.cpp fault_metrics.cpp ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
target_include_directories(exozero_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_reports PUBLIC exozero_run exozero_scenario_format exozero_coupling exozero_meshes
                      nlohmann_json::nlohmann_json)
target_link_libraries(exozero_reports PRIVATE PkgConfig::HDF5 ZLIB::ZLIB)
target_precompile_headers(exozero_reports REUSE_FROM exozero_exo_model)
