#pragma once
/// The project's default meshes (meshes/assets/*.stl): exo links, motor housings and cuffs, and
/// the human segments, generated from dimensions by `exozero mesh-gen`. Each mesh is in its
/// link or segment frame (docs/conventions.md): origin at the proximal joint centre, the segment
/// extending along -y; motor housings and cuffs are centred on their own origin.
#include <filesystem>
#include <string>
#include <vector>

#include "meshes/triangle_mesh.h"

namespace exo::meshes {

struct DefaultAssetParams {
  // Exoskeleton [m].
  double exoUpperArmLength{0.28};  ///< shoulder to elbow joint, link 2 tube
  double exoForearmLength{0.25};   ///< elbow to wrist, link 3 tube
  double tubeRadius{0.02};
  double tubeWall{0.002};
  double motorRadius{0.04};        ///< motor housing cylinder, axis along z (the joint axis)
  double motorLength{0.06};
  double upperArmCuffRadius{0.06}; ///< outer radius of the cuff ring around the upper arm
  double forearmCuffRadius{0.05};
  double cuffWall{0.004};
  double cuffWidth{0.05};          ///< along the segment (y)
  // Human [m] (plausible adult male values; upper arm ~2 kg, forearm ~1.2 kg, hand ~0.5 kg at
  // 1060 kg/m^3).
  double upperArmLength{0.28};     ///< shoulder to elbow centre, capsule tip to tip
  double upperArmRadius{0.05};
  double forearmLength{0.26};      ///< elbow to wrist centre
  double forearmRadius{0.04};
  double handLength{0.19};         ///< wrist centre to fingertip, ellipsoid
  double handWidth{0.09};          ///< along x
  double handThickness{0.05};      ///< along z (the palm faces -z)
  int segments{32};                ///< around each axis (tubes use 48)
};

/// Throws exo::Error naming the bad field.
void validate(const DefaultAssetParams& p);

struct NamedMesh {
  std::string name;         ///< file stem, e.g. "exo_upper_arm_link"
  std::string description;  ///< one line, stored in the STL header
  TriangleMesh mesh;
};

/// The default asset set, in a fixed order.
std::vector<NamedMesh> makeDefaultAssets(const DefaultAssetParams& p = {});

/// Writes each mesh as DIR/<name>.stl (binary, atomically) and returns a summary, one line per
/// file: name, triangles, bytes, volume.
std::string writeAssets(const std::filesystem::path& dir, const std::vector<NamedMesh>& meshes);

}  // namespace exo::meshes
