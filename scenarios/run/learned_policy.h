#pragma once
/// The binding of a trained learning::Policy to the aitsmc controller's GainPolicy (eqs. 45-48):
/// the observation frame, the action layout and the pins that tie a policy file to the
/// controller settings its observations were computed with (docs/architecture.md "Learning").
///
/// Observation frame (20 numbers, the layout pinned as "E,s,q,qdot"):
///   o_k = [E (5, N·m), s (5, N·m), q (5, rad), q' (5, rad/s)], exo joint order.
/// Action layouts:
///   shared    3 numbers [K1, K2, K3], the same gains on every joint;
///   per_joint 15 numbers [K1 (5), K2 (5), K3 (5)].
/// Action bounds (sigmoid, so the bounds hold by construction and a zero network output gives
/// the centre): K1 in (0, 2 K1*), K2 in (0, 2 K2*), K3 in (1, 2 K3* - 1), where * are the fixed
/// gains of the aitsmc parameters at training time (the tuned itsmc gains by default): the
/// untrained policy is the tuned itsmc, and training learns when to deviate from it. The
/// controller still clamps to its safety bounds k1_max, k2_max, k3_max.
#include <filesystem>
#include <memory>
#include <string>

#include "control/gain_policy.h"
#include "control/sliding_mode.h"
#include "exo_model/exo_params.h"
#include "learning/policy.h"

namespace exo::scenarios {

enum class GainLayout { kShared, kPerJoint };
GainLayout parseGainLayout(const std::string& name);  ///< "shared" | "per_joint"
const char* toString(GainLayout layout);
int actionDim(GainLayout layout);

inline constexpr int kPolicyFrameDim = 20;
/// o_k = [E, s, q, q'] into `out` (size 20).
void writeFrame(const control::PolicyFrame& f, Eigen::Ref<Eigen::VectorXd> out);
Eigen::VectorXd frameVector(const control::PolicyFrame& f);

/// The sigmoid bounds of the layout around the fixed gains c of `p` (issue 16 item 1): each
/// gain's range is symmetric about c (the zero action gives the fixed gains) and as wide as it can
/// be inside the gain's valid range and its safety bound, (max(lo, 2c - max), min(2c - lo, max))
/// with lo = 0 for K1, K2 and 1 for K3 and max = k1_max, k2_max, k3_max, so the safety clamp
/// never cuts into what the policy can ask for. Throws when a fixed gain is not strictly inside.
/// In the shared layout an action is the gain of the mean joint, c = mean_j K_j, and joint j gets
/// a r_j with the fixed gains' profile r_j = K_j / c (per-joint gains scaled by the torque limits,
/// issue 15); lo and max then apply to the smallest and largest r_j.
std::vector<learning::ActionBound> gainActionBounds(const control::ItsmcParams& p, GainLayout layout);
/// Gains from an action (already through the action map); `fixed` gives the shared layout's
/// per-joint profile (see gainActionBounds).
control::Gains actionToGains(const Eigen::Ref<const Eigen::VectorXd>& a, GainLayout layout,
                             const control::Gains& fixed);

/// What a policy's observations and the effect of its actions depend on: alpha1, alpha2, gamma,
/// s0, the boundary layer, kappa, the acceleration cut-off, the safety bounds k1_max..k3_max, the
/// actuators' torque limits (the controller's saturation and anti-windup), the control and policy
/// periods, the observation and action layouts, and in the shared layout the gains' per-joint
/// profile (gain_profile: K1, K2, K3 over their means, 15 numbers).
learning::Pins gainPolicyPins(const control::ItsmcParams& p, double controlPeriod, double policyPeriod,
                              GainLayout layout, const ExoVector& torqueLimit);
/// The actuators' torque limits of an exo (what the controller saturates at).
ExoVector actuatorTorqueLimits(const ExoParams& params);
/// The layout a policy was trained with (its "action_layout" pin).
GainLayout policyLayout(const learning::Policy& policy);

/// A trained policy deciding the aitsmc gains from a window of the last W frames.
class LearnedGainPolicy final : public control::GainPolicy {
 public:
  /// `fixed`: the controller's fixed gains, whose per-joint profile the shared layout keeps.
  LearnedGainPolicy(std::shared_ptr<const learning::Policy> policy, std::string source, control::Gains fixed);
  std::string name() const override { return m_source; }
  void reset() override;
  control::Gains decide(const control::PolicyFrame& frame) override;

 private:
  std::shared_ptr<const learning::Policy> m_policy;
  std::string m_source;
  GainLayout m_layout;
  control::Gains m_fixed;
  learning::ObservationWindow m_window;
  learning::Policy::Workspace m_ws;
  Eigen::VectorXd m_frame, m_action;
};

/// Checks a read policy's pins against the aitsmc settings it will run with; a mismatch is one
/// line naming `path` and every differing pin.
void requireGainPolicyPins(const learning::Policy& policy, const std::filesystem::path& path,
                           const control::ItsmcParams& p, double controlPeriod, double policyPeriod,
                           const ExoVector& torqueLimit);

/// Loads a policy file (a truncated or corrupt file or a wrong checksum is one line naming the
/// file) and checks its pins (requireGainPolicyPins).
std::shared_ptr<const learning::Policy> loadGainPolicy(const std::filesystem::path& path,
                                                       const control::ItsmcParams& p,
                                                       double controlPeriod, double policyPeriod,
                                                       const ExoVector& torqueLimit);

/// The policy `compare` and `evaluate` use for aitsmc when none is given.
std::filesystem::path defaultPolicyPath();

}  // namespace exo::scenarios
