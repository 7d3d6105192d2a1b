#pragma once
/// A URDF exo as the world simulates it (issue 26; docs/urdf.md "Running a URDF exo"): the chain
/// that readUrdfChain() reads, plus what URDF does not carry, given per joint and per link by an
/// overlay (the scenario's `exo.joints` and `exo.links`).
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "exo_model/exo_params.h"
#include "exo_model/urdf_import.h"

namespace exo {

/// `exo.joints.NAME`: the drive of a joint (ActuatorParams' fields; unset = the URDF's value or
/// the default), its range, or that it is passive.
struct ExoJointOverlay {
  std::optional<double> gearRatio, rotorInertia, viscous, coulomb, coulombVelocity, bandwidthHz, delay, torqueLimit;
  std::optional<JointRange> range;
  std::optional<PassiveJointParams> passive;  ///< set: the joint has no actuator
};

/// `exo.links.NAME`: mass properties a link's <inertial> does not give, or replacing it.
struct ExoLinkOverlay {
  enum class Source { kUrdf, kMesh, kGiven };
  Source source{Source::kUrdf};
  /// kMesh: the link's meshes (its own and those of the links merged into it) as one uniform
  /// solid of this density [kg/m^3] or total mass [kg]; `collision` picks the collision meshes
  /// (default: the visual ones).
  std::optional<double> density, mass;
  bool collision{false};
  LinkInertia given;  ///< kGiven
};

/// Everything that makes a URDF exo.
struct UrdfExoSpec {
  std::filesystem::path file;
  UrdfChainOptions chain;
  std::map<std::string, ExoJointOverlay> joints;
  std::map<std::string, ExoLinkOverlay> links;
};

/// Reads the chain and applies the overlay. Joint names, kinds, frames, axes, ranges (continuous:
/// +-kContinuousRange), effort (the torque limit) and <dynamics> (damping -> viscous, friction ->
/// Coulomb, when either is non-zero) come from the file; the other drive fields are the
/// anatomical exo's for a joint of one of its names, else ActuatorParams' defaults (its shoulder
/// drive). Every URDF frame on a moving link becomes an ExoFrameSpec of its
/// name; "end_effector" is the last link's origin unless the file names a link so. Throws
/// exo::Error with one line naming the file and the element or overlay key.
ExoParams makeUrdfExoParams(const UrdfExoSpec& spec);

/// The range given to a continuous joint [rad] (no stop is ever reached).
inline constexpr double kContinuousRange = 100.0;

/// Mass properties of a link from its meshes (ExoLinkOverlay::kMesh), in the link frame.
LinkInertia calcMeshLinkInertia(const UrdfLink& link, const ExoLinkOverlay& overlay, const std::filesystem::path& file);

}  // namespace exo
