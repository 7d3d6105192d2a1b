#pragma once
/// Writing the built-in exo as URDF (issue 26, item 5; docs/urdf.md "Exporting the built-in exo").
/// The inverse of urdf_import.h for the anatomical preset: readUrdfChain() of the written text gives
/// the same link poses, frames, Jacobians, mass properties, limits and friction as ExoBuilder.
///
/// Frames. Every URDF link frame IS exozero's body frame B_i of that link, so mass properties and
/// frames are copied without transformation. ExoBuilder's Pin i gives X_PB(q) = X_PF Rz(q) X_MB;
/// when X_MB is a pure rotation (every link of the anatomical preset) this is
/// (X_PF X_MB) Rot(R_MB^T z, q): the joint's <origin> is X_PF X_MB and its <axis> is R_MB^T z.
/// A link whose frame is off its joint axis (p_MB != 0: the seed-dh preset) is refused.
/// Names: root link "base" (the exo's base frame, identity = shoulder centre on the ground
/// origin); joint i is jointNames[i] and carries link "<jointNames[i]>_link"; every
/// ExoParams::frames entry F is a massless link "F" on a fixed joint "F_mount" at its point p_L
/// (identity rotation), so readUrdfChain() keeps F as a named frame.
#include <filesystem>
#include <string>

#include "exo_model/exo_params.h"

namespace exo {

struct UrdfExportOptions {
  std::string robotName{"exozero_anatomical"};
  /// <limit velocity> of every joint [rad/s]. URDF requires one and exozero's actuators have none;
  /// the joint-speed stop of the safety layer (control::SafetyParams::velocityLimit, 6 rad/s) is
  /// the fastest a joint is ever meant to move, and `exozero export-urdf` passes it.
  double jointVelocityLimit{6.0};
  /// An extra sentence for the header comment (e.g. which subject the lengths were fitted to).
  std::string note;
};

/// Name of the URDF link that the joint `jointName` carries.
std::string urdfLinkName(const std::string& jointName);

/// The exo as a URDF document. Numbers within 1e-15 of 0, +1 or -1 in origins, axes and COMs
/// are written as exactly those values; every number is written in the shortest form that reads
/// back to the same double. Throws exo::Error (one line) for invalid params, a link frame off its
/// joint axis, or names that collide.
std::string formatExoUrdf(const ExoParams& p, const UrdfExportOptions& opt = {});

/// formatExoUrdf() written atomically to `file` (writeFileAtomically).
void writeExoUrdf(const std::filesystem::path& file, const ExoParams& p, const UrdfExportOptions& opt = {});

}  // namespace exo
