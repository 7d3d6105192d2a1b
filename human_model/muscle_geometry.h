#pragma once
/// Musculotendon paths of the six arm26 muscles: origin, via and insertion points fixed to
/// ground (scapula), upper arm or forearm, plus arm26's elbow wrapping cylinder "TRI" for the
/// triceps heads and brachialis. arm26's shoulder wrap objects (humeral-head ellipsoids and the
/// glenoid cylinder) are not modelled: its shoulder via points alone route BIClong, BICshort and
/// TRIlong (a via-point approximation, see human_model/README.md).
///
/// Points are arm26's, mapped into our segment frames (docs/conventions.md) and scaled with the
/// subject's segment lengths; arm26 credit: OpenSim arm26.osim, CC BY 3.0.
#include "core/simbody.h"

#include <array>
#include <optional>
#include <vector>

#include "human_model/human_params.h"

namespace exo::human {

/// Bodies a path point can be fixed to.
enum PathBody : int { kGround = 0, kUpperArm = 1, kForearm = 2 };
inline constexpr int kNumPathBodies = 3;

struct PathPoint {
  int body{kGround};
  SimTK::Vec3 p_B{0, 0, 0};  ///< location in the body frame [m]
};

/// A cylinder fixed to the upper arm with its axis along the upper arm's z (the elbow axis).
/// The path between points `segment` and `segment + 1` wraps over it whenever that straight
/// segment would cut the cylinder, winding counter-clockwise about +z (wind = +1) or clockwise
/// (wind = -1) when going from origin to insertion.
struct WrapCylinder {
  SimTK::Vec3 centre_U{0, 0, 0};  ///< [m]
  double radius{0.016};           ///< [m]
  int wind{1};
  int segment{0};
};

struct MusclePathSpec {
  std::vector<PathPoint> points;  ///< origin first, insertion last
  std::optional<WrapCylinder> wrap;
};

/// A node of the computed path: a point fixed (at this configuration) to a body.
struct PathNode {
  int body{kGround};
  SimTK::Vec3 p_G{0, 0, 0};
  bool straightToNext{true};  ///< false for the arc from the first to the second tangent point
};

struct PathGeometry {
  double length{0};                ///< musculotendon length [m]
  std::vector<PathNode> nodes;
  bool wrapping{false};
};

/// Poses of ground (identity), upper arm and forearm in G.
using BodyPoses = std::array<SimTK::Transform, kNumPathBodies>;

class MuscleGeometry {
 public:

  /// reference length 0.23559 m (elbow centre to the radial styloid marker).
  static MuscleGeometry arm26Reference();
  /// Geometry scaled to a subject with these upper-arm and forearm lengths [m].
  static MuscleGeometry scaled(double upperArmLength, double forearmLength);

  const MusclePathSpec& path(int muscle) const { return m_paths[static_cast<std::size_t>(muscle)]; }
  double upperArmLength() const { return m_upperArmLength; }

  /// Path at the given body poses.
  PathGeometry calcPath(int muscle, const BodyPoses& X_GB) const;
  /// The same into `out`, reusing its node storage (no allocation once it has grown).
  void calcPath(int muscle, const BodyPoses& X_GB, PathGeometry& out) const;
  /// Musculotendon length at the zero posture (arm hanging, elbow extended) [m].
  double lengthAtZeroPosture(int muscle) const;
  /// Body poses of a planar test configuration: shoulder flexion q0 about G's z, elbow flexion
  /// q3 about the upper arm's z (used by the zero-posture lengths and the tests).
  BodyPoses posesForFlexion(double shoulderFlexion, double elbowFlexion) const;

  static constexpr double kArm26HumerusLength = 0.2904;
  static constexpr double kArm26ForearmLength = 0.25376;

 private:
  std::array<MusclePathSpec, kNumMuscles> m_paths;
  double m_upperArmLength{kArm26HumerusLength};
};

/// A path point as arm26.osim gives it: body (kGround = arm26's scapula "base", kUpperArm =
/// r_humerus, kForearm = r_ulna_radius_hand) and location in that arm26 body frame [m].
struct Arm26PathPoint {
  int body;
  double x, y, z;
};
/// arm26's path points of one muscle (origin first), before mapping into our frames.
const std::vector<Arm26PathPoint>& arm26PathPoints(int muscle);

/// Musculotendon shortening velocity dL/dt from the nodes and body spatial velocities (in G,
/// about each body's origin, as Simbody's MobilizedBody::getBodyVelocity) [m/s].
double calcPathLengtheningSpeed(const PathGeometry& path, const BodyPoses& X_GB,
                                const std::array<SimTK::SpatialVec, kNumPathBodies>& V_GB);

}  // namespace exo::human
