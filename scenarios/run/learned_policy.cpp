#include "scenarios/run/learned_policy.h"

#include <algorithm>

#include "core/error.h"

namespace exo::scenarios {

GainLayout parseGainLayout(const std::string& name) {
  if (name == "shared") return GainLayout::kShared;
  if (name == "per_joint") return GainLayout::kPerJoint;
  EXO_THROW("unknown gain layout '{}'; expected shared or per_joint", name);
}

const char* toString(GainLayout layout) {
  return layout == GainLayout::kShared ? "shared" : "per_joint";
}

int actionDim(GainLayout layout) { return layout == GainLayout::kShared ? 3 : 15; }

void writeFrame(const control::PolicyFrame& f, Eigen::Ref<Eigen::VectorXd> out) {
  EXO_DEMAND(out.size() == kPolicyFrameDim, "frame size {}", out.size());
  out.segment<5>(0) = f.E;
  out.segment<5>(5) = f.s;
  out.segment<5>(10) = f.q;
  out.segment<5>(15) = f.qdot;
}

Eigen::VectorXd frameVector(const control::PolicyFrame& f) {
  Eigen::VectorXd v(kPolicyFrameDim);
  writeFrame(f, v);
  return v;
}

namespace {
/// K_j / mean_j K_j (all ones for a zero mean, which gainActionBounds rejects anyway).
ExoVector profile(const ExoVector& v) {
  const double m = v.mean();
  return m > 0 ? ExoVector(v / m) : ExoVector(ExoVector::Ones(v.size()));
}

std::string numberList(const double* v, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) {
    if (i > 0) out.push_back(',');
    out.append(fmt::format("{:.17g}", v[i]));
  }
  return out;
}
}  // namespace

std::vector<learning::ActionBound> gainActionBounds(const control::ItsmcParams& p, GainLayout layout) {
  using learning::ActionBound;
  using learning::BoundKind;
  const bool shared = layout == GainLayout::kShared;
  const int n = shared ? 1 : static_cast<int>(p.k1.size());
  std::vector<ActionBound> b;
  auto add = [&](const char* name, const ExoVector& v, double lo, double max) {
    for (int j = 0; j < n; ++j) {
      const double c = shared ? v.mean() : v[j];
      EXO_THROW_UNLESS(c > lo && c < max,
                       "aitsmc's fixed {} = {} must lie strictly inside ({}, {}) (its valid range and safety bound) "
                       "to centre the policy's action range on it", name, c, lo, max);
      double loEff = lo, maxEff = max;
      if (shared) {  // every joint's a r_j inside (lo, max)
        const ExoVector r = profile(v);
        loEff = lo / r.minCoeff();
        maxEff = max / r.maxCoeff();
        EXO_THROW_UNLESS(c > loEff && c < maxEff,
                         "aitsmc's fixed {} = [{}] puts a joint at or beyond ({}, {}) (its valid range and safety "
                         "bound)", name, numberList(v.data(), static_cast<int>(v.size())), lo, max);
      }
      b.push_back({BoundKind::kSigmoid, std::max(loEff, 2.0 * c - maxEff), std::min(2.0 * c - loEff, maxEff)});
    }
  };
  add("k1", p.k1, 0.0, p.k1Max);
  add("k2", p.k2, 0.0, p.k2Max);
  add("k3", p.k3, 1.0, p.k3Max);
  return b;
}

control::Gains actionToGains(const Eigen::Ref<const Eigen::VectorXd>& a, GainLayout layout,
                             const control::Gains& fixed) {
  control::Gains g;
  if (layout == GainLayout::kShared) {
    EXO_DEMAND(a.size() == 3, "action size {}", a.size());
    g.k1 = a[0] * profile(fixed.k1);
    g.k2 = a[1] * profile(fixed.k2);
    g.k3 = a[2] * profile(fixed.k3);
  } else {
    EXO_DEMAND(a.size() == 15, "action size {}", a.size());
    g.k1 = a.segment<5>(0);
    g.k2 = a.segment<5>(5);
    g.k3 = a.segment<5>(10);
  }
  return g;
}

learning::Pins gainPolicyPins(const control::ItsmcParams& p, double controlPeriod, double policyPeriod,
                              GainLayout layout, const ExoVector& torqueLimit) {
  auto num = [](double x) { return fmt::format("{:.17g}", x); };
  auto vec = [](const ExoVector& v) { return numberList(v.data(), static_cast<int>(v.size())); };
  learning::Pins pins = {{"controller", "aitsmc"},
          {"alpha1", num(p.alpha1)},
          {"alpha2", num(p.alpha2)},
          {"gamma", num(p.gamma)},
          {"s0", vec(p.s0)},
          {"boundary_layer", vec(p.boundaryLayer)},
          {"kappa", num(p.kappa)},
          {"accel_cutoff_hz", num(p.accelCutoffHz)},
          {"k1_max", num(p.k1Max)},
          {"k2_max", num(p.k2Max)},
          {"k3_max", num(p.k3Max)},
          {"torque_limit", vec(torqueLimit)},
          {"control_period", num(controlPeriod)},
          {"policy_period", num(policyPeriod)},
          {"observation", "E,s,q,qdot"},
          {"action_layout", toString(layout)}};
  if (layout == GainLayout::kShared)
    pins["gain_profile"] = vec(profile(p.k1)) + "," + vec(profile(p.k2)) + "," + vec(profile(p.k3));
  return pins;
}

ExoVector actuatorTorqueLimits(const ExoParams& params) {
  ExoVector l(params.numJoints());
  for (int i = 0; i < params.numJoints(); ++i) l[i] = params.actuators[static_cast<std::size_t>(i)].torqueLimit;
  return l;
}

GainLayout policyLayout(const learning::Policy& policy) {
  const auto it = policy.pins().find("action_layout");
  EXO_THROW_UNLESS(it != policy.pins().end(), "the policy has no action_layout pin: not an aitsmc gain policy");
  return parseGainLayout(it->second);
}

LearnedGainPolicy::LearnedGainPolicy(std::shared_ptr<const learning::Policy> policy, std::string source,
                                     control::Gains fixed)
    : m_policy(std::move(policy)), m_source(std::move(source)), m_layout(policyLayout(*m_policy)),
      m_fixed(std::move(fixed)),
      m_window(m_policy->inputDim(), m_policy->window()), m_frame(kPolicyFrameDim),
      m_action(m_policy->actionDim()) {
  EXO_THROW_UNLESS(m_policy->inputDim() == kPolicyFrameDim && m_policy->actionDim() == actionDim(m_layout),
                   "policy has input {} / action {}, expected {} / {} for the {} layout", m_policy->inputDim(),
                   m_policy->actionDim(), kPolicyFrameDim, actionDim(m_layout), toString(m_layout));
}

void LearnedGainPolicy::reset() { m_window.reset(); }

control::Gains LearnedGainPolicy::decide(const control::PolicyFrame& frame) {
  writeFrame(frame, m_frame);
  m_window.push(m_frame);
  m_policy->act(m_window, m_ws, m_action);
  return actionToGains(m_action, m_layout, m_fixed);
}

void requireGainPolicyPins(const learning::Policy& policy, const std::filesystem::path& path,
                           const control::ItsmcParams& p, double controlPeriod, double policyPeriod,
                           const ExoVector& torqueLimit) {
  EXO_THROW_UNLESS(torqueLimit.size() == kNumJoints,
                   "{}: a learned gain policy observes the anatomical exo's {} joints; this exo has {}", path.string(),
                   kNumJoints, torqueLimit.size());
  try {
    const GainLayout layout = policyLayout(policy);
    policy.requirePins(gainPolicyPins(p, controlPeriod, policyPeriod, layout, torqueLimit), "this aitsmc controller");
  } catch (const Error& e) {
    EXO_THROW("{}: {}", path.string(), e.what());
  }
}

std::shared_ptr<const learning::Policy> loadGainPolicy(const std::filesystem::path& path,
                                                       const control::ItsmcParams& p,
                                                       double controlPeriod, double policyPeriod,
                                                       const ExoVector& torqueLimit) {
  EXO_THROW_UNLESS(torqueLimit.size() == kNumJoints,
                   "{}: a learned gain policy observes the anatomical exo's {} joints; this exo has {}", path.string(),
                   kNumJoints, torqueLimit.size());
  auto policy = std::make_shared<const learning::Policy>(learning::Policy::load(path));
  requireGainPolicyPins(*policy, path, p, controlPeriod, policyPeriod, torqueLimit);
  return policy;
}

std::filesystem::path defaultPolicyPath() {
  if (const char* env = std::getenv("EXOZERO_POLICY")) return env;
  return std::filesystem::path(EXOZERO_POLICY_DIR) / "aitsmc_default.policy";
}

}  // namespace exo::scenarios
