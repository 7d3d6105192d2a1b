# control: controllers, gain policies, safety layer, registry. Depends on exo_model only: the
# controllers never link coupling/ or human_model/ (tests/control checks this at build level).
# The registry's tuned defaults are data (control/tuned/<name>.json, docs/controllers.md "Tuned baselines"),
# embedded as text into a generated source; a change to a file re-runs CMake.
set(EXOZERO_TUNED_CONTROLLERS smc itsmc aitsmc passivity)
set(EXOZERO_TUNED_ENTRIES "")
foreach(name IN LISTS EXOZERO_TUNED_CONTROLLERS)
  set(file ${CMAKE_CURRENT_SOURCE_DIR}/tuned/${name}.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  file(READ ${file} text)
  string(APPEND EXOZERO_TUNED_ENTRIES
         "      {\"${name}\", \"control/tuned/${name}.json\", R\"exozero_tuned(${text})exozero_tuned\"},\n")
endforeach()
configure_file(tuned_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/tuned_data.cpp @ONLY)

add_library(exozero_control basic_controllers.cpp gain_policy.cpp passivity.cpp registry.cpp
            safety.cpp sliding_mode.cpp ${CMAKE_CURRENT_BINARY_DIR}/tuned_data.cpp)
target_include_directories(exozero_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_control PUBLIC exozero_exo_model PRIVATE nlohmann_json::nlohmann_json)
target_precompile_headers(exozero_control REUSE_FROM exozero_exo_model)
