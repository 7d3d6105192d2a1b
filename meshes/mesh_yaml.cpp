#include "meshes/mesh_yaml.h"

#include <filesystem>

#include "meshes/mesh_inertia.h"

namespace exo::meshes {

const std::vector<std::string>& meshSpecKeys() {
  static const std::vector<std::string> keys = {"mesh", "density", "mass", "scale", "z_up"};
  return keys;
}

MassProperties massPropertiesFromYaml(const YamlView& node) {
  const YamlView meshKey = node.at("mesh");
  std::filesystem::path file = meshKey.asString();
  if (file.is_relative()) file = std::filesystem::path(node.file()).parent_path() / file;
  MeshInertiaOptions o;
  const bool hasDensity = node.has("density"), hasMass = node.has("mass");
  if (hasDensity && hasMass) node.fail("give either density or mass with a mesh, not both");
  if (hasMass) o.mass = MassSpec::mass(node.at("mass").asDouble(1e-6, 1e3, "kg"));
  else if (hasDensity) o.mass = MassSpec::density(node.at("density").asDouble(1.0, 1e5, "kg/m^3"));
  else node.fail("a mesh needs a density [kg/m^3] or a mass [kg]");
  node.read("scale", o.import.scale, 1e-9, 1e3);
  bool zUp = false;
  node.read("z_up", zUp);
  if (zUp) o.import.R_MF = zUpToYUp();
  try {
    const MassProperties p = loadMassProperties(file, o);
    validate(p, file.string());  // positive definite, triangle inequality
    return p;
  } catch (const Error& e) {
    meshKey.fail(e.what());
  }
}

}  // namespace exo::meshes
