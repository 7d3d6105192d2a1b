# meshes: mesh import (assimp), validation and repair, exact mass properties, parametric asset
# generation, glTF export. Depends on core, Eigen and assimp.
find_package(assimp REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(exozero_meshes
  triangle_mesh.cpp
  mass_properties.cpp
  mesh_generator.cpp
  mesh_validation.cpp
  mesh_io.cpp
  mesh_inertia.cpp
  assets.cpp
  gltf_export.cpp
  mesh_yaml.cpp)
target_link_libraries(exozero_meshes PUBLIC exozero_core Eigen3::Eigen
                      PRIVATE assimp::assimp nlohmann_json::nlohmann_json)
