#pragma once
/// Mass properties from a mesh named in a parameter file (exo links, human segments):
///
/// ```yaml
/// mesh: meshes/assets/exo_forearm_link.stl   # relative to the parameter file's folder
/// density: 2700        # kg/m^3, or instead
/// mass: 1.1            # kg
/// scale: 0.001         # optional: file units to metres
/// z_up: false          # optional: the file is z-up
/// ```
/// The mesh must be in the link/segment frame (docs/conventions.md). Errors name the file, line
/// and key; an open or inside-out mesh is refused (no repair here: fix it with mesh-inertia).
#include "core/yaml_reader.h"
#include "meshes/mass_properties.h"

namespace exo::meshes {

/// Keys a mesh specification may use, for the caller's requireKnownKeys.
const std::vector<std::string>& meshSpecKeys();

/// Reads the specification in `node` (which must have `mesh`) and computes the mass properties.
MassProperties massPropertiesFromYaml(const YamlView& node);

}  // namespace exo::meshes
