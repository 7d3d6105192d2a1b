#include "meshes/mesh_inertia.h"

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace exo::meshes {

MeshInertiaReport calcMeshInertia(const std::filesystem::path& file,
                                  const MeshInertiaOptions& options) {
  MeshInertiaReport r;
  r.file = file.string();
  const ImportedMesh imported = loadMesh(file, options.import);
  r.numSourceMeshes = imported.numSourceMeshes;
  r.ignoredPrimitives = imported.ignoredPrimitives;
  const TriangleMesh solid = prepareSolidMesh(imported.mesh, options.validation, r.file, &r.validation);
  r.props = calcMassProperties(solid, options.mass, r.file);
  validate(r.props, r.file);
  r.principal = calcPrincipalInertia(r.props.inertiaCom);
  return r;
}

MassProperties loadMassProperties(const std::filesystem::path& file,
                                  const MeshInertiaOptions& options) {
  return calcMeshInertia(file, options).props;
}

std::string formatText(const MeshInertiaReport& r) {
  const auto& p = r.props;
  const auto& v = r.validation;
  std::string s = fmt::format("file: {}\n", r.file);
  s += fmt::format("triangles: {} (vertices {}, components {}, meshes in file {})\n",
                   v.numTriangles, v.numVertices, v.numComponents, r.numSourceMeshes);
  if (r.ignoredPrimitives > 0)
    s += fmt::format("ignored: {} point or line primitives\n", r.ignoredPrimitives);
  s += fmt::format("watertight: {}\n", v.watertight ? "yes" : "no");
  if (v.repairs.empty()) s += "repairs: none\n";
  for (const auto& line : v.repairs) s += fmt::format("repaired: {}\n", line);
  s += fmt::format("volume: {:.9g} m^3\n", p.volume);
  s += fmt::format("mass: {:.9g} kg (density {:.6g} kg/m^3)\n", p.mass, p.mass / p.volume);
  s += fmt::format("com: {:.9g} {:.9g} {:.9g} m\n", p.com.x(), p.com.y(), p.com.z());
  s += "inertia about COM [kg m^2]:\n";
  for (int i = 0; i < 3; ++i)
    s += fmt::format("  {:16.9e} {:16.9e} {:16.9e}\n", p.inertiaCom(i, 0), p.inertiaCom(i, 1),
                     p.inertiaCom(i, 2));
  s += fmt::format("principal moments [kg m^2]: {:.9e} {:.9e} {:.9e}\n", r.principal.moments(0),
                   r.principal.moments(1), r.principal.moments(2));
  s += "principal axes (columns, in the mesh frame):\n";
  for (int i = 0; i < 3; ++i)
    s += fmt::format("  {:12.9f} {:12.9f} {:12.9f}\n", r.principal.axes(i, 0),
                     r.principal.axes(i, 1), r.principal.axes(i, 2));
  return s;
}

std::string formatJson(const MeshInertiaReport& r) {
  const auto vec = [](const Vector3& v) { return nlohmann::json::array({v(0), v(1), v(2)}); };
  const auto mat = [&](const Matrix3& m) {
    return nlohmann::json::array({vec(m.row(0)), vec(m.row(1)), vec(m.row(2))});
  };
  nlohmann::json j;
  j["volume"] = r.props.volume;
  j["mass"] = r.props.mass;
  j["com"] = vec(r.props.com);
  j["inertia_com"] = mat(r.props.inertiaCom);
  j["principal_moments"] = vec(r.principal.moments);
  j["principal_axes"] = mat(r.principal.axes.transpose());  // axes[k] goes with moments[k]
  j["watertight"] = r.validation.watertight;
  j["repairs"] = r.validation.repairs;
  return j.dump() + "\n";
}

}  // namespace exo::meshes
