#include "scenarios/run/plan.h"

#include <cmath>
#include <filesystem>
#include <memory>

#include "core/error.h"
#include "core/hash.h"
#include "scenarios/run/learned_policy.h"

namespace exo::scenarios {

namespace {

human::IntendedMotion makeMotion(const Scenario& s, const Vector5& q0, double duration) {
  human::IntendedMotion m(q0);
  for (const TaskSegment& seg : s.task) {
    if (seg.kind == TaskSegment::Kind::kHold) m.hold(seg.duration);
    else if (seg.kind == TaskSegment::Kind::kReach) m.reach(seg.target, seg.duration);
    else if (seg.kind == TaskSegment::Kind::kRecorded)
      m.recorded(std::make_shared<const human::RecordedTrajectory>(seg.recorded->time, seg.recorded->q,
                                                                   seg.recorded->driven));
    else m.sinusoid(seg.joint, seg.amplitude, seg.frequency, seg.duration);
  }
  if (s.task.empty()) m.hold(duration);  // after the last segment the final posture is held
  return m;
}

/// aitsmc's gain policy: a policy file (checked against this controller's pins), the shipped
/// default where it exists and fits, or the fixed gains (ControllerSpec::policy). A policy file
/// that cannot be read (truncated, corrupt, a wrong checksum) is an error, the default's too.
void resolvePolicy(const Scenario& s, const ControllerSpec& spec, ControllerPlan& c, std::string& gainSource) {
  if (spec.policy == "fixed") return;
  const control::ItsmcParams p = itsmcParams(spec);
  const ExoVector limits = actuatorTorqueLimits(c.belief);
  if (!spec.policy.empty()) {
    try {
      c.policy = std::make_shared<LearnedGainPolicy>(loadGainPolicy(spec.policy, p, s.controlPeriod, s.policyPeriod, limits),
                                                     "PPO policy " + spec.policy, p.gains());
    } catch (const Error& e) {  // named by the scenario key that chose the file
      if (spec.policyKey.empty()) throw;
      EXO_THROW("{}: {}", spec.policyKey, e.what());
    }
    return;
  }
  const std::filesystem::path def = defaultPolicyPath();
  if (!std::filesystem::exists(def)) {
    gainSource = fmt::format("fixed gains k1, k2, k3: no policy file {}", def.string());
    return;
  }
  std::shared_ptr<const learning::Policy> policy;
  try {
    policy = std::make_shared<const learning::Policy>(learning::Policy::load(def));
  } catch (const Error& e) {
    EXO_THROW("scenario {}: aitsmc without a policy key uses the default gain policy, which cannot be read: {} "
              "(policy: fixed runs the fixed gains)", s.name, e.what());
  }
  try {
    requireGainPolicyPins(*policy, def, p, s.controlPeriod, s.policyPeriod, limits);
    c.policy = std::make_shared<LearnedGainPolicy>(policy, "PPO policy " + def.filename().string(), p.gains());
  } catch (const Error& e) {  // the default only applies where its pins match
    gainSource = fmt::format("fixed gains k1, k2, k3: the default policy does not fit ({})", e.what());
  }
}

}  // namespace

control::ItsmcParams itsmcParams(const ControllerSpec& spec) {
  // The registry's defaults of this controller (its tuned data file) under the overrides, as
  // buildController binds them.
  control::bindParams(control::ItsmcParams::table(), spec.params, spec.name);
  return control::bindParams(control::ItsmcParams::table(),
                             control::effectiveParams(control::findControllerInfo(spec.name).fields, spec.params),
                             spec.name);
}

coupling::WorldParams resolveWorldParams(const Scenario& s, bool withExo, bool withHuman) {
  coupling::WorldParams wp;
  wp.exo = resolveExoParams(s);  // with the cuffs where resolveCuffPlacement puts them
  // The sensor layer maps the load cells to tau_int with the controller's belief, as a real
  // exo's software does.
  if (withExo) wp.sensorKinematics = resolveNominalParams(s, wp.exo);
  wp.human = resolveSubject(s);
  if (s.humanMotorNoise) wp.human.motor_noise = *s.humanMotorNoise;
  if (s.humanTendon) wp.human.tendon = *s.humanTendon;
  wp.withExo = withExo;
  wp.withHuman = withHuman;
  wp.straps = s.straps;
  if (withExo && withHuman) coupling::checkCuffMounts(wp.exo, wp.straps);  // before the posture's checks
  wp.sensors = s.sensors;
  wp.strapPosture = resolveInitialState(s).q;
  wp.exoShoulderOffset = s.exoBaseXyz + s.exoShoulderOffset;
  wp.exoBaseRotation = rotationFromRpy(s.exoBaseRpy);
  wp.integrator.kind = coupling::parseIntegratorKind(s.integrator);
  wp.integrator.accuracy = s.accuracy;
  if (!s.dynamics.empty()) wp.integrator.dynamics = coupling::parseDynamics(s.dynamics);
  coupling::resolveDynamics(wp.integrator);  // validated here, once (a set-override may combine them)
  wp.controlPeriod = s.controlPeriod;
  wp.seed = s.seed;
  return wp;
}

RunPlan compilePlan(const Scenario& s, PlanOptions opt) {
  const double duration = opt.duration.value_or(s.duration);
  EXO_THROW_UNLESS(duration > 0 && std::isfinite(duration), "duration must be > 0 s, got {}", duration);
  const bool withExo = opt.controller.has_value();
  const bool withHuman = s.mode == RunMode::kCoSimulation;
  EXO_THROW_UNLESS(withExo || withHuman, "scenario {}: an exo-only run needs a controller", s.name);
  const InitialState init = resolveInitialState(s);

  RunPlan p;
  p.scenario = s.name;
  p.policyPeriod = s.policyPeriod;
  p.periods = std::lround(duration / s.controlPeriod);
  p.record = opt.record;
  p.recording = std::move(opt.recording);

  p.world = resolveWorldParams(s, withExo, withHuman);
  setInitialState(p, init.q, init.qdot);
  coupling::WorldParams& wp = p.world;
  wp.maxEvaluations = static_cast<std::uint64_t>(std::llround(s.maxEvaluationsPerPeriod * static_cast<double>(p.periods)));
  p.comfort = s.comfort;
  p.humanDeviationLimit = s.humanDeviationLimit;

  // Loads: bodies resolved once; exo-only replays read them through a virtual load cell.
  for (const DisturbanceSpec& d : s.disturbances) {
    coupling::ExternalLoadSite site = coupling::resolveLoadSite(wp.exo, d.body, d.point);
    site.sensed = !withHuman && site.body == coupling::LoadBody::kExoLink;
    wp.loads.push_back(site);
    p.loads.push_back({site, {TimeFunction(d.force[0]), TimeFunction(d.force[1]), TimeFunction(d.force[2])}});
  }

  if (withHuman) {
    const int every = static_cast<int>(std::lround(s.humanCommandPeriod / s.controlPeriod));
    HumanPlan h{makeMotion(s, init.q, duration), {}, true, every, {}, {}};
    h.motorControl.control_period = s.controlPeriod;
    h.motorControl.noise_seed = s.trial == 0 ? s.seed : fnv1a64(fmt::format("{}:{}", s.seed, s.trial));
    if (s.humanCocontraction) {
      // human.cocontraction: a constant or a time function (checked in [0, 1] when loaded).
      auto f = std::make_shared<const TimeFunction>(*s.humanCocontraction);
      h.motorControl.cocontraction = [f](double t) { return (*f)(t); };
    }
    // Muscles and torque actuators start at the activations that hold q(0) (both: starting the
    // torque actuators at zero kicked the arm for the first ~10 ms of every run).
    human::MotorController mc(wp.human, h.motion, h.motorControl);
    const human::StaticOptimizationResult hold = mc.holdingSolution(init.q);
    h.activations0 = hold.muscle_activation;
    h.torqueActivations0 = hold.torque_activation;
    p.human = std::move(h);
  }

  if (withExo) {
    const ControllerSpec& spec = *opt.controller;
    ControllerPlan c;
    c.config.name = spec.name;
    c.config.values = spec.params;
    c.config.safety = spec.safety;
    // A noiseless load cell repeats its reading whenever the load is steady: the frozen-reading
    // check needs the transducer's noise (docs/faults.md), so it is off unless asked for.
    const LoadCellParams& lc = s.sensors.loadCell;
    if (lc.forceNoiseSd == 0 && lc.torqueNoiseSd == 0 && !c.config.safety.count("freeze_samples"))
      c.config.safety["freeze_samples"] = {0.0};
    wp.faults = s.faults;
    c.belief = resolveNominalParams(s, wp.exo);
    c.policy = opt.policy;
    if (spec.name == "aitsmc") {
      std::string source = opt.gainSource;
      if (!c.policy) resolvePolicy(s, spec, c, source);
      c.gainSource = !source.empty() ? source : c.policy ? c.policy->name() : "fixed gains k1, k2, k3 (policy: fixed)";
    }
    p.controller = std::move(c);
  }
  validate(p);
  return p;
}

void validate(const RunPlan& p) {
  EXO_THROW_UNLESS(p.periods >= 1, "scenario {}: the run has no control period (duration < control period)",
                   p.scenario);
  EXO_THROW_UNLESS(p.loads.size() == p.world.loads.size(), "scenario {}: {} load functions for {} load sites",
                   p.scenario, p.loads.size(), p.world.loads.size());
  EXO_THROW_UNLESS(p.world.withHuman == p.human.has_value(), "scenario {}: the human plan must match withHuman",
                   p.scenario);
  EXO_THROW_UNLESS(p.world.withExo == p.controller.has_value(), "scenario {}: the controller plan must match withExo",
                   p.scenario);
  EXO_THROW_UNLESS(p.policyPeriod >= p.world.controlPeriod, "scenario {}: policy_period must be >= control_period",
                   p.scenario);
  if (p.human)
    EXO_THROW_UNLESS(p.human->commandEvery >= 1 && p.human->commandEvery <= 100,
                     "scenario {}: the motor command must be refreshed every 1..100 control periods, got {}",
                     p.scenario, p.human->commandEvery);
  EXO_THROW_UNLESS(p.q0.allFinite() && p.qdot0.allFinite() && p.exoQ0.allFinite() && p.exoQdot0.allFinite(),
                   "scenario {}: non-finite initial state", p.scenario);
  EXO_THROW_UNLESS((p.exoQ0.size() == p.world.exo.numJoints() && p.exoQdot0.size() == p.world.exo.numJoints()) ||
                       (p.exoQ0.size() == 0 && p.exoQdot0.size() == 0),
                   "scenario {}: the exo's initial state has {} values for {} joints", p.scenario, p.exoQ0.size(),
                   p.world.exo.numJoints());
  EXO_THROW_UNLESS(p.humanDeviationLimit > 0, "scenario {}: human.deviation_limit must be > 0 rad", p.scenario);
}

bool solvesExoPosture(const coupling::WorldParams& wp) {
  if (!wp.withExo || !wp.withHuman) return false;
  for (const auto& st : wp.straps)
    if (st.segmentDistance) return true;
  return false;
}

void setInitialState(RunPlan& plan, const Vector5& q, const Vector5& qdot) {
  plan.q0 = q;
  plan.qdot0 = qdot;
  if (!plan.world.withExo) {  // no exo in the world: its state is never used
    plan.exoQ0 = plan.exoQdot0 = ExoVector::Zero(plan.world.exo.numJoints());
    return;
  }
  if (solvesExoPosture(plan.world)) {  // the world fits the exo to the human (World::fitExoPosture)
    plan.exoQ0.resize(0);
    plan.exoQdot0.resize(0);
    return;
  }
  EXO_THROW_UNLESS(plan.world.exo.numJoints() == kNumJoints,
                   "scenario {}: the initial posture of an exo of {} joints cannot be copied from the human's: place "
                   "its cuffs on the human (cuffs.NAME.segment and distance) so that it is solved",
                   plan.scenario, plan.world.exo.numJoints());
  plan.exoQ0 = q;
  plan.exoQdot0 = qdot;
}

}  // namespace exo::scenarios
