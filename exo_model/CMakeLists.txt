# exo_model: parameters, Simbody builder, kinematics, nominal model, actuator dynamics, URDF import and export.
add_library(exozero_exo_model exo_params.cpp exo_params_io.cpp exo_builder.cpp nominal_model.cpp
            actuator_model.cpp urdf_import.cpp urdf_export.cpp urdf_exo.cpp)
target_include_directories(exozero_exo_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_exo_model PUBLIC exozero_core exozero_meshes exozero_simbody)
# urdfdom and tinyxml2 stay private: urdf_import.h exposes neither. tinyxml2's imported target
# defines TINYXML2_IMPORT (a Windows dllimport switch, empty elsewhere); on this library it would
# change the precompiled header that other targets reuse (-Winvalid-pch), so only its file is linked
# (its header is in /usr/include).
target_link_libraries(exozero_exo_model PRIVATE urdfdom::urdfdom_model $<TARGET_FILE:tinyxml2::tinyxml2>)
target_precompile_headers(exozero_exo_model PUBLIC "${PROJECT_SOURCE_DIR}/core/simbody.h")
