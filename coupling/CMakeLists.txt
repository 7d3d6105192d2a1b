# coupling: straps, sensor models, integrators, the co-simulation World (exo + human + cuffs in
# one Simbody system) and its fixed-rate loop.
find_package(SUNDIALS REQUIRED CONFIG)
add_library(exozero_coupling strap.cpp sensors.cpp stepper.cpp world.cpp)
target_include_directories(exozero_coupling PUBLIC ${PROJECT_SOURCE_DIR})
# libSimTKmath exports its own old copy of SUNDIALS symbols (DESIGN.md section 9): link CVODE
# statically, ahead of Simbody, and keep its symbols out of every executable's dynamic table.
target_link_libraries(exozero_coupling PUBLIC SUNDIALS::cvode_static exozero_exo_model
                      exozero_human_model)
target_link_options(exozero_coupling INTERFACE LINKER:--exclude-libs,ALL)
target_precompile_headers(exozero_coupling REUSE_FROM exozero_exo_model)
