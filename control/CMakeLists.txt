# control: controllers, gain policies, safety layer, registry. Depends on exo_model only: the
# controllers never link coupling/ or human_model/ (tests/control checks this at build level).
add_library(exozero_control basic_controllers.cpp gain_policy.cpp passivity.cpp registry.cpp
            safety.cpp sliding_mode.cpp)
target_include_directories(exozero_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_control PUBLIC exozero_exo_model)
target_precompile_headers(exozero_control REUSE_FROM exozero_exo_model)
