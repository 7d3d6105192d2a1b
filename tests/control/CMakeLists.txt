exozero_add_test(NAME test_control
  SOURCES test_laws.cpp test_closed_loop.cpp test_registry.cpp test_tuned_defaults.cpp test_parameter_docs.cpp test_passivity_law.cpp
  LIBS exozero_control nlohmann_json::nlohmann_json)
target_precompile_headers(test_control REUSE_FROM exozero_exo_model)

# Build-level check of docs/architecture.md "The libraries": the controllers never see the truth, so the control
# library neither links coupling/ or human_model/ nor includes their headers.
get_target_property(_control_links exozero_control LINK_LIBRARIES)
foreach(_lib IN LISTS _control_links)
  if(_lib MATCHES "coupling|human_model")
    message(FATAL_ERROR "exozero_control must not link ${_lib}")
  endif()
endforeach()
add_test(NAME Control.DoesNotIncludeCouplingOrHumanModelHeaders
  COMMAND sh -c "! grep -rnE '#include +\"(coupling|human_model)/' ${PROJECT_SOURCE_DIR}/control")
