#include "meshes/assets.h"

#include <cmath>

#include "core/atomic_file.h"
#include "core/error.h"
#include "meshes/mass_properties.h"
#include "meshes/mesh_generator.h"
#include "meshes/mesh_io.h"

namespace exo::meshes {

void validate(const DefaultAssetParams& p) {
  const std::pair<const char*, double> positive[] = {
      {"exoUpperArmLength", p.exoUpperArmLength}, {"exoForearmLength", p.exoForearmLength},
      {"tubeRadius", p.tubeRadius}, {"tubeWall", p.tubeWall}, {"motorRadius", p.motorRadius},
      {"motorLength", p.motorLength}, {"upperArmCuffRadius", p.upperArmCuffRadius},
      {"forearmCuffRadius", p.forearmCuffRadius}, {"cuffWall", p.cuffWall},
      {"cuffWidth", p.cuffWidth}, {"upperArmLength", p.upperArmLength},
      {"upperArmRadius", p.upperArmRadius}, {"forearmLength", p.forearmLength},
      {"forearmRadius", p.forearmRadius}, {"handLength", p.handLength},
      {"handWidth", p.handWidth}, {"handThickness", p.handThickness}};
  for (const auto& [name, v] : positive)
    EXO_THROW_UNLESS(std::isfinite(v) && v > 0, "mesh-gen {} must be > 0 m, got {}", name, v);
  EXO_THROW_UNLESS(p.upperArmLength >= 2 * p.upperArmRadius,
                   "mesh-gen upperArmLength ({} m) must be >= 2 * upperArmRadius ({} m)",
                   p.upperArmLength, 2 * p.upperArmRadius);
  EXO_THROW_UNLESS(p.forearmLength >= 2 * p.forearmRadius,
                   "mesh-gen forearmLength ({} m) must be >= 2 * forearmRadius ({} m)",
                   p.forearmLength, 2 * p.forearmRadius);
  EXO_THROW_UNLESS(p.segments >= 8, "mesh-gen segments must be >= 8, got {}", p.segments);
}

std::vector<NamedMesh> makeDefaultAssets(const DefaultAssetParams& p) {
  validate(p);
  const Matrix3 I = Matrix3::Identity();
  // A segment of length L from its origin along -y: the y-centred shape moved down by L/2.
  const auto along = [&](const TriangleMesh& m, double L) {
    return transformed(m, I, Vector3(0, -0.5 * L, 0));
  };
  // Axis y -> z for the motor housings (joint axes are +z at the zero posture).
  const Matrix3 yToZ = Eigen::AngleAxisd(0.5 * EIGEN_PI, Vector3::UnitX()).toRotationMatrix();
  const int tubeSegments = p.segments * 3 / 2;
  std::vector<NamedMesh> out;
  out.push_back({"exo_upper_arm_link",
                 fmt::format("exo upper-arm link tube r {} m x {} m", p.tubeRadius, p.exoUpperArmLength),
                 along(makeTube({p.tubeRadius, p.tubeWall, p.exoUpperArmLength, tubeSegments}),
                       p.exoUpperArmLength)});
  out.push_back({"exo_forearm_link",
                 fmt::format("exo forearm link tube r {} m x {} m", p.tubeRadius, p.exoForearmLength),
                 along(makeTube({p.tubeRadius, p.tubeWall, p.exoForearmLength, tubeSegments}),
                       p.exoForearmLength)});
  out.push_back({"exo_motor_housing",
                 fmt::format("exo motor housing r {} m x {} m, axis z", p.motorRadius, p.motorLength),
                 transformed(makeCylinder({p.motorRadius, p.motorLength, tubeSegments}), yToZ,
                             Vector3::Zero())});
  out.push_back({"exo_upper_arm_cuff",
                 fmt::format("exo upper-arm cuff ring r {} m x {} m", p.upperArmCuffRadius, p.cuffWidth),
                 makeTube({p.upperArmCuffRadius, p.cuffWall, p.cuffWidth, tubeSegments})});
  out.push_back({"exo_forearm_cuff",
                 fmt::format("exo forearm cuff ring r {} m x {} m", p.forearmCuffRadius, p.cuffWidth),
                 makeTube({p.forearmCuffRadius, p.cuffWall, p.cuffWidth, tubeSegments})});
  out.push_back({"human_upper_arm",
                 fmt::format("human upper arm capsule r {} m x {} m", p.upperArmRadius, p.upperArmLength),
                 along(makeCapsule({p.upperArmRadius, p.upperArmLength, p.segments, p.segments / 4}),
                       p.upperArmLength)});
  out.push_back({"human_forearm",
                 fmt::format("human forearm capsule r {} m x {} m", p.forearmRadius, p.forearmLength),
                 along(makeCapsule({p.forearmRadius, p.forearmLength, p.segments, p.segments / 4}),
                       p.forearmLength)});
  out.push_back({"human_hand",
                 fmt::format("human hand ellipsoid {} x {} x {} m", p.handWidth, p.handLength,
                             p.handThickness),
                 along(makeEllipsoid({Vector3(0.5 * p.handWidth, 0.5 * p.handLength,
                                              0.5 * p.handThickness),
                                      p.segments, p.segments / 2}),
                       p.handLength)});
  return out;
}

std::string writeAssets(const std::filesystem::path& dir, const std::vector<NamedMesh>& meshes) {
  std::string summary;
  std::size_t total = 0;
  for (const auto& m : meshes) {
    const std::string bytes = encodeBinaryStl(m.mesh, "exozero mesh-gen: " + m.description);
    writeFileAtomically(dir / (m.name + ".stl"), bytes);
    total += bytes.size();
    summary += fmt::format("wrote {} ({} triangles, {} bytes, volume {:.6g} m^3)\n",
                           (dir / (m.name + ".stl")).string(), m.mesh.numTriangles(), bytes.size(),
                           calcMassProperties(m.mesh, MassSpec::density(1.0), m.name).volume);
  }
  summary += fmt::format("{} files, {} bytes\n", meshes.size(), total);
  return summary;
}

}  // namespace exo::meshes
