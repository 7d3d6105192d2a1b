#pragma once
/// File -> validated mesh -> mass properties: what `exozero mesh-inertia` prints and what the
/// exo and human models call when a link or segment takes its inertia from a mesh.
#include <filesystem>
#include <string>

#include "meshes/mass_properties.h"
#include "meshes/mesh_io.h"
#include "meshes/mesh_validation.h"

namespace exo::meshes {

struct MeshInertiaOptions {
  MeshImportParams import;
  ValidationParams validation;
  MassSpec mass;  ///< default: density 1000 kg/m^3
};

struct MeshInertiaReport {
  std::string file;
  std::size_t numSourceMeshes{0};
  std::size_t ignoredPrimitives{0};
  ValidationReport validation;
  MassProperties props;          ///< in the mesh frame M (after scale and R_MF)
  PrincipalInertia principal;    ///< of props.inertiaCom
};

/// Loads, validates (refusing or repairing per options.validation), integrates and checks the
/// inertia (validate(MassProperties)). Throws exo::Error with one line naming the file.
MeshInertiaReport calcMeshInertia(const std::filesystem::path& file,
                                  const MeshInertiaOptions& options = {});

/// Mass properties of a mesh file; the call models make.
MassProperties loadMassProperties(const std::filesystem::path& file,
                                  const MeshInertiaOptions& options = {});

/// Human-readable report (several lines, SI units).
std::string formatText(const MeshInertiaReport& report);

/// {"volume", "mass", "com": [3], "inertia_com": [[3],[3],[3]], "principal_moments": [3],
///  "principal_axes": [[3],[3],[3]] (principal_axes[k] is the unit axis of moment k, in M),
///  "watertight": bool, "repairs": [strings]}, one line plus a newline.
std::string formatJson(const MeshInertiaReport& report);

}  // namespace exo::meshes
