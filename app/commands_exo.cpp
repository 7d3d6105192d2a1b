#include <Eigen/Core>
#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands.h"
#include "control/safety.h"
#include "core/error.h"
#include "core/version.h"
#include "exo_model/actuator_model.h"
#include "exo_model/exo_builder.h"
#include "exo_model/exo_params_io.h"
#include "exo_model/nominal_model.h"
#include "exo_model/urdf_export.h"
#include "exo_model/urdf_import.h"
#include "human_model/subject_io.h"
#include "scenarios/run/episode.h"
#include "scenarios/run/plan.h"

namespace exo::app {

using nlohmann::json;

std::vector<double> parseNumbers(const std::string& text, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    EXO_THROW_UNLESS(!item.empty() && end == item.c_str() + item.size() && std::isfinite(x),
                     "{}: expected comma-separated numbers, got '{}'", what, text);
    v.push_back(x);
  }
  return v;
}

Vector5 parseVector5(const std::string& text, const std::string& what) {
  const std::vector<double> v = parseNumbers(text, what);
  EXO_THROW_UNLESS(v.size() == 5, "{}: expected 5 comma-separated numbers, got {} in '{}'", what,
                   v.size(), text);
  return Vector5(v.data());
}

namespace {

json toJson(const Vector3& v) { return json::array({v[0], v[1], v[2]}); }
json toJson(const Vector5& v) { return json::array({v[0], v[1], v[2], v[3], v[4]}); }

double totalMass(const ExoParams& p) {
  double m = 0;
  for (const auto& l : p.links) m += l.mass;
  return m;
}

}  // namespace

int runInfo(bool asJson) {
  int smaj = 0, smin = 0, sbuild = 0;
  SimTK_version_simbody(&smaj, &smin, &sbuild);
  json j;
  j["exozero"] = kVersion;
  j["libraries"] = {
      {"simbody", fmt::format("{}.{}.{}", smaj, smin, sbuild)},
      {"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100)},
      {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR,
                                    NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)},
  };
  for (KinematicPreset preset : {KinematicPreset::kAnatomical, KinematicPreset::kSeedDh}) {
    const ExoParams p = makeExoParams(preset);
    json links = json::array();
    for (int i = 0; i < kNumJoints; ++i) {
      const auto& a = p.actuators[static_cast<std::size_t>(i)];
      links.push_back({{"joint", kJointNames[static_cast<std::size_t>(i)]},
                       {"mass", p.links[static_cast<std::size_t>(i)].mass},
                       {"range", {p.limits[static_cast<std::size_t>(i)].lower, p.limits[static_cast<std::size_t>(i)].upper}},
                       {"reflected_inertia", a.reflectedInertia()},
                       {"torque_limit", a.torqueLimit}});
    }
    j["exo_presets"][toString(preset)] = {{"total_mass", totalMass(p)}, {"joints", links}};
  }
  if (asJson) {
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("exozero {}\n", kVersion);
  for (const auto& [name, ver] : j["libraries"].items())
    fmt::print("  {:<14} {}\n", name, ver.get<std::string>());
  for (const auto& [name, preset] : j["exo_presets"].items()) {
    fmt::print("exo preset {}: total link mass {:.2f} kg\n", name, preset["total_mass"].get<double>());
    fmt::print("  {:<20} {:>8} {:>18} {:>14} {:>10}\n", "joint", "mass kg", "range rad",
               "refl. kg m^2", "limit N m");
    for (const auto& l : preset["joints"])
      fmt::print("  {:<20} {:>8.2f} [{:>6.2f}, {:>6.2f}] {:>14.4f} {:>10.1f}\n",
                 l["joint"].get<std::string>(), l["mass"].get<double>(),
                 l["range"][0].get<double>(), l["range"][1].get<double>(),
                 l["reflected_inertia"].get<double>(), l["torque_limit"].get<double>());
  }
  return 0;
}

int runUrdfInfo(const std::string& file, bool asJson) {
  const ExoChainDescription d = readUrdfChain(file);
  json joints = json::array(), links = json::array(), frames = json::array();
  for (const UrdfJoint& j : d.joints) {
    json lim = nullptr;
    if (j.limit) lim = {{"lower", j.limit->lower}, {"upper", j.limit->upper}, {"effort", j.limit->effort},
                        {"velocity", j.limit->velocity}};
    joints.push_back({{"name", j.name}, {"type", toString(j.type)}, {"axis", toJson(j.axis)},
                      {"origin", toJson(Vector3(j.X_PJ.p))}, {"limit", lim}, {"damping", j.damping},
                      {"friction", j.friction}});
  }
  for (const UrdfLink& l : d.links) {
    json mass = nullptr;
    if (l.inertia) mass = {{"mass", l.inertia->mass}, {"com", toJson(l.inertia->com)}};
    json meshes = json::array();
    for (const UrdfMesh& m : l.meshes)
      meshes.push_back({{"kind", m.kind == UrdfMesh::Kind::kVisual ? "visual" : "collision"}, {"link", m.link},
                        {"path", m.path.string()}, {"exists", m.exists}});
    links.push_back({{"name", l.name}, {"mass_properties", mass}, {"without_inertial", l.withoutInertial},
                     {"meshes", meshes}});
  }
  for (const UrdfFrame& f : d.frames)
    frames.push_back({{"name", f.name}, {"link", f.link == UrdfFrame::kRoot ? json(d.rootLink) : json(d.links[static_cast<std::size_t>(f.link)].name)},
                      {"origin", toJson(Vector3(f.X_LF.p))}});
  const json j = {{"exo", file}, {"robot", d.robotName}, {"root", d.rootLink}, {"joints", joints},
                  {"links", links}, {"frames", frames}};
  if (asJson) {
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("{}: robot '{}', root link '{}', {} movable joints\n", file, d.robotName, d.rootLink, d.numJoints());
  for (std::size_t i = 0; i < d.joints.size(); ++i) {
    const UrdfJoint& jt = d.joints[i];
    const UrdfLink& l = d.links[i];
    fmt::print("  {} {:<24} {:<10} axis [{:.3g}, {:.3g}, {:.3g}]", i, jt.name, toString(jt.type), jt.axis[0],
               jt.axis[1], jt.axis[2]);
    if (jt.limit) fmt::print("  range [{:.4g}, {:.4g}]  effort {:.4g}", jt.limit->lower, jt.limit->upper, jt.limit->effort);
    fmt::print("  -> link {}", l.name);
    if (l.inertia) fmt::print(" ({:.4g} kg)", l.inertia->mass);
    else fmt::print(" (no <inertial>)");
    fmt::print("\n");
  }
  fmt::print("frames (link: frame origin in that link [m]):\n");
  for (const auto& f : frames)
    fmt::print("  {:<28} on {:<24} [{:.4g}, {:.4g}, {:.4g}]\n", f["name"].get<std::string>(), f["link"].get<std::string>(),
               f["origin"][0].get<double>(), f["origin"][1].get<double>(), f["origin"][2].get<double>());
  return 0;
}

namespace {

/// `kinematics --exo FILE.urdf`: every frame of the chain read from the file, by link name.
int runUrdfKinematics(const KinematicsOptions& opt) {
  const ExoChainDescription d = readUrdfChain(opt.preset);
  const std::vector<double> qv = parseNumbers(opt.qText, "--q");
  EXO_THROW_UNLESS(static_cast<int>(qv.size()) == d.numJoints(),
                   "--q: {} has {} movable joints ({}), got {} numbers", opt.preset, d.numJoints(),
                   [&] {
                     std::string names;
                     for (const UrdfJoint& j : d.joints) names += (names.empty() ? "" : ", ") + j.name;
                     return names;
                   }(),
                   qv.size());
  const ExoVector q = Eigen::Map<const Eigen::VectorXd>(qv.data(), d.numJoints());
  PerExoJoint<ChainPose> X_RL;
  calcLinkPoses(d, q, X_RL);
  json frames = json::object();
  for (std::size_t f = 0; f < d.frames.size(); ++f)
    frames[d.frames[f].name] = toJson(Vector3(calcFramePose(d, X_RL, static_cast<int>(f)).p));
  const std::string tip = d.links.back().name;
  const int tipFrame = *d.findFrame(tip);
  const ExoJacobian J = calcFrameJacobian(d, q, tipFrame);
  auto rows = [&](int first, int count) {
    json out = json::array();
    for (int r = first; r < first + count; ++r) {
      json row = json::array();
      for (int c = 0; c < J.cols(); ++c) row.push_back(J(r, c));
      out.push_back(row);
    }
    return out;
  };
  json joints = json::array();
  for (const UrdfJoint& j : d.joints) joints.push_back({{"name", j.name}, {"type", toString(j.type)}});
  const Vector3 pe = calcFramePose(d, X_RL, tipFrame).p;
  if (opt.json) {
    const json j = {{"exo", opt.preset}, {"root", d.rootLink}, {"joints", joints}, {"q", qv}, {"frames", frames},
                    {"end_effector", {{"frame", tip}, {"origin", toJson(pe)}}},
                    {"jacobian", rows(3, 3)}, {"spatial_jacobian", rows(0, 6)}};
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print("{} (robot '{}', root link '{}'): {} movable joints\n", opt.preset, d.robotName, d.rootLink,
             d.numJoints());
  for (int i = 0; i < d.numJoints(); ++i)
    fmt::print("  {} {:<24} {:<10} q = {:.6g}\n", i, d.joints[static_cast<std::size_t>(i)].name,
               toString(d.joints[static_cast<std::size_t>(i)].type), qv[static_cast<std::size_t>(i)]);
  fmt::print("frame origins in the root frame [m]:\n");
  for (std::size_t f = 0; f < d.frames.size(); ++f) {  // chain order
    const Vector3 o = calcFramePose(d, X_RL, static_cast<int>(f)).p;
    fmt::print("  {:<28} {:>10.6f} {:>10.6f} {:>10.6f}\n", d.frames[f].name, o[0], o[1], o[2]);
  }
  fmt::print("end effector '{}' Jacobian d p / d q [m/rad or m/m] (rows x, y, z):\n", tip);
  for (int r = 3; r < 6; ++r) {
    fmt::print(" ");
    for (int c = 0; c < J.cols(); ++c) fmt::print(" {:>10.6f}", J(r, c));
    fmt::print("\n");
  }
  return 0;
}

}  // namespace

int runKinematics(const KinematicsOptions& opt) {
  if (std::filesystem::path(opt.preset).extension() == ".urdf") return runUrdfKinematics(opt);
  EXO_THROW_UNLESS(opt.preset == "anatomical" || opt.preset == "seed-dh",
                   "--exo: expected anatomical, seed-dh or a FILE.urdf, got '{}'", opt.preset);
  const Vector5 qPreset = parseVector5(opt.qText, "--q");
  const ExoParams p = makeExoParams(parseKinematicPreset(opt.preset));
  ExoSystem sys(p);
  SimTK::State s = sys.defaultState();
  sys.exo().setQ(s, qPreset);
  sys.system().realize(s, SimTK::Stage::Position);
  json frames = json::array();
  for (int i = 0; i < kNumJoints; ++i) frames.push_back(toJson(toVector3(sys.exo().getLinkPose(s, i).p())));
  const ExoFrameSpec& ee = p.frames[static_cast<std::size_t>(p.findFrame("end_effector"))];
  const Vector3 pe = sys.exo().findStationInGround(s, ee.link, ee.p_L);
  const Matrix35 J = sys.exo().calcStationJacobian(s, ee.link, ee.p_L);
  json jac = json::array();
  for (int r = 0; r < 3; ++r) jac.push_back(toJson(Vector5(J.row(r).transpose())));
  if (opt.json) {
    json j = {{"preset", opt.preset}, {"q", toJson(qPreset)}, {"frames", frames},
              {"end_effector", toJson(pe)}, {"jacobian", jac}};
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print("preset {}  q = [{:.6g}] rad\n", opt.preset, fmt::join(qPreset.data(), qPreset.data() + 5, ", "));
  fmt::print("joint frame origins in the base frame [m]:\n");
  for (int i = 0; i < kNumJoints; ++i) {
    const Vector3 o = toVector3(sys.exo().getLinkPose(s, i).p());
    fmt::print("  link {} ({:<18}) {:>10.6f} {:>10.6f} {:>10.6f}\n", i,
               kJointNames[static_cast<std::size_t>(i)], o[0], o[1], o[2]);
  }
  fmt::print("end effector [m]:            {:>10.6f} {:>10.6f} {:>10.6f}\n", pe[0], pe[1], pe[2]);
  fmt::print("end-effector Jacobian d p / d q [m/rad] (rows x, y, z):\n");
  for (int r = 0; r < 3; ++r)
    fmt::print("  {:>10.6f} {:>10.6f} {:>10.6f} {:>10.6f} {:>10.6f}\n", J(r, 0), J(r, 1), J(r, 2),
               J(r, 3), J(r, 4));
  return 0;
}

int runExportUrdf(const ExportUrdfOptions& opt) {
  EXO_THROW_UNLESS(opt.preset == "anatomical",
                   "--exo: expected anatomical (the built-in exo; seed-dh's link frames are off its joint axes), got '{}'",
                   opt.preset);
  EXO_THROW_UNLESS(!opt.out.empty(), "--out: expected a FILE.urdf");
  // Lengths as a scenario fits the exo to its subject (scenarios/format/scenario.cpp
  // resolveExoParams): the subject's upper-arm and forearm segment lengths unless given.
  const ExoParams preset = makeExoParams(KinematicPreset::kAnatomical);
  double Lu = preset.upperArmLength, Lf = preset.forearmLength;
  UrdfExportOptions uo;
  uo.jointVelocityLimit = control::SafetyParams{}.velocityLimit;
  if (!opt.subject.empty()) {
    const human::HumanParams s = human::resolveSubject(opt.subject);
    Lu = s.upper_arm.length;
    Lf = s.forearm.length;
    uo.note = fmt::format("Lengths fitted to subject '{}' as a scenario fits them (its upper arm and forearm segment "
                          "lengths{}).", s.name, opt.upperArmLength || opt.forearmLength ? ", unless given on the command line" : "");
  } else if (opt.upperArmLength || opt.forearmLength) {
    uo.note = "Lengths given on the command line.";
  }
  Lu = opt.upperArmLength.value_or(Lu);
  Lf = opt.forearmLength.value_or(Lf);
  const ExoParams p = makeExoParams(KinematicPreset::kAnatomical, Lu, Lf);
  writeExoUrdf(opt.out, p, uo);
  fmt::print("wrote {}: the anatomical exo, {} joints, upper arm {} m, forearm {} m\n", opt.out, p.numJoints(), Lu, Lf);
  return 0;
}

int runExoSim(const ExoSimOptions& opt) {
  EXO_THROW_UNLESS(opt.duration > 0 && opt.duration <= 3600, "--duration must be in (0, 3600] s, got {}",
                   opt.duration);
  EXO_THROW_UNLESS(opt.controller == "none" || opt.controller == "gravity",
                   "--controller must be none or gravity, got '{}'", opt.controller);
  // The exo alone as an exo-only scenario through the run path (plan + loop), no loads.
  scenarios::Scenario sc;
  sc.name = "exo-sim";
  sc.mode = scenarios::RunMode::kExoOnly;
  sc.duration = opt.duration;
  sc.controlPeriod = opt.controlPeriod;
  sc.policyPeriod = std::max(sc.policyPeriod, opt.controlPeriod);
  sc.integrator = "rk-merson";
  sc.accuracy = 1e-6;
  sc.exoPreset = parseKinematicPreset(opt.preset);
  if (sc.exoPreset == KinematicPreset::kAnatomical) {  // the preset's own lengths, not a subject's
    const ExoParams d = makeExoParams(KinematicPreset::kAnatomical);
    sc.exoUpperArmLength = d.upperArmLength;
    sc.exoForearmLength = d.forearmLength;
  }
  scenarios::PlanOptions po;
  // No protective stop: exo-sim shows the exo under the bare law (a free fall is the point).
  po.controller = scenarios::ControllerSpec{opt.controller, {}, {{"enabled", {0.0}}}, {}};
  scenarios::RunPlan plan = scenarios::compilePlan(sc, std::move(po));
  if (!opt.exoFile.empty()) {
    plan.world.exo = loadExoParams(opt.exoFile);
    plan.controller->belief = plan.world.exo;
  }
  scenarios::setInitialState(plan, opt.q, opt.qdot);  // as given (not clipped into the joint ranges: the stops act)
  plan.record = false;
  const ExoParams p = plan.world.exo;
  scenarios::Episode run(std::move(plan));

  const auto wall0 = std::chrono::steady_clock::now();
  Vector5 peakSpeed = Vector5::Zero(), peakTorque = Vector5::Zero();
  double peakKe = 0;
  while (!run.finished()) {
    run.advance();
    const coupling::TruthSnapshot& tr = run.truth();
    peakTorque = peakTorque.cwiseMax(run.world().appliedExoTorque().cwiseAbs());
    peakSpeed = peakSpeed.cwiseMax(tr.exoQDot.cwiseAbs());
    peakKe = std::max(peakKe, tr.kineticEnergy);
  }
  const scenarios::RunResult result = run.takeResult();
  EXO_THROW_UNLESS(result.status == "ok" || result.status == "safety_stop", "exo-sim: {}", result.message);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const Vector5 qf = run.truth().exoQ, qdf = run.truth().exoQDot;
  const auto steps = run.world().integratorSteps();
  if (opt.json) {
    json j = {{"preset", toString(p.preset)}, {"controller", opt.controller},
              {"duration", opt.duration}, {"q0", toJson(opt.q)}, {"qdot0", toJson(opt.qdot)},
              {"q_final", toJson(qf)}, {"qdot_final", toJson(qdf)},
              {"peak_speed", toJson(peakSpeed)}, {"peak_torque", toJson(peakTorque)},
              {"peak_kinetic_energy", peakKe}, {"integrator_steps", steps},
              {"realtime_factor", opt.duration / wall}};
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  auto row = [](const char* label, const Vector5& v) {
    fmt::print("  {:<22} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f}\n", label, v[0], v[1], v[2],
               v[3], v[4]);
  };
  fmt::print("exo alone, preset {}, controller {}, {:.3g} s at a {:.3g} ms control period\n",
             toString(p.preset), opt.controller, opt.duration, 1e3 * opt.controlPeriod);
  row("q(0) [rad]", opt.q);
  row("q'(0) [rad/s]", opt.qdot);
  row("q(T) [rad]", qf);
  row("q'(T) [rad/s]", qdf);
  row("peak |q'| [rad/s]", peakSpeed);
  row("peak |u| [N m]", peakTorque);
  fmt::print("  peak kinetic energy {:.4f} J; {} integrator steps; {:.1f}x real time\n", peakKe, steps,
             opt.duration / wall);
  return 0;
}

}  // namespace exo::app
