#include "human_model/subject_io.h"

#include <algorithm>

#include "meshes/mesh_yaml.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cerrno>
#include <cstdlib>

#include "core/atomic_file.h"
#include "core/error.h"
#include "human_model/population.h"

namespace exo::human {

namespace {

std::string num(double x) { return fmt::format("{}", x); }  // shortest round-trip form
std::string vec(const Vector3& v) { return fmt::format("[{}, {}, {}]", v[0], v[1], v[2]); }
std::string vec(const Vector5& v) {
  return fmt::format("[{}, {}, {}, {}, {}]", v[0], v[1], v[2], v[3], v[4]);
}
std::string boolean(bool b) { return b ? "true" : "false"; }

void writeSegment(std::string& o, const char* name, const SegmentParams& s) {
  o += fmt::format("  {}: {{mass: {}, length: {}, com: {}, inertia: {}}}\n", name, num(s.mass),
                   num(s.length), vec(s.com), vec(s.inertia));
}

void readSegment(const YamlView& v, SegmentParams& s) {
  if (v.has("mesh")) {  // mass properties of a uniform solid mesh in the segment frame
    std::vector<std::string> keys = meshes::meshSpecKeys();
    keys.push_back("length");
    v.requireKnownKeys(keys);
    v.read("length", s.length, 0.02, 1.0, "m");
    const meshes::MassProperties m = meshes::massPropertiesFromYaml(v);
    // The arm model takes principal moments in the segment axes: refuse a mesh whose principal
    // axes are turned away from them.
    const double off = std::max({std::abs(m.inertiaCom(0, 1)), std::abs(m.inertiaCom(0, 2)),
                                 std::abs(m.inertiaCom(1, 2))});
    if (off > 1e-3 * m.inertiaCom.diagonal().maxCoeff())
      v.at("mesh").fail(fmt::format("the mesh's principal axes must be the segment axes (products of "
                                    "inertia up to {:.3g} kg m^2)", off));
    s.mass = m.mass;
    s.com = m.com;
    s.inertia = m.inertiaCom.diagonal();
    return;
  }
  v.requireKnownKeys({"mass", "length", "com", "inertia", "mesh"});
  v.read("mass", s.mass, 1e-3, 50, "kg");
  v.read("length", s.length, 0.02, 1.0, "m");
  v.read("com", s.com);
  v.read("inertia", s.inertia);
  for (int k = 0; k < 3; ++k) {
    if (auto c = v.find("inertia"); c && !(s.inertia[k] > 0 && s.inertia[k] < 10))
      c->fail(fmt::format("expected principal moments in (0, 10) kg m^2, got {}", s.inertia[k]));
    if (auto c = v.find("com"); c && !(std::abs(s.com[k]) < 1.0))
      c->fail(fmt::format("expected a centre of mass within 1 m of the joint, got {}", s.com[k]));
  }
}

std::vector<std::string> names(const char* const* begin, std::size_t n) {
  return std::vector<std::string>(begin, begin + n);
}

}  // namespace

std::string toYaml(const HumanParams& p) {
  std::string o;
  o += "# exozero subject (human_model/subject_io.h); SI units (kg, m, s, N, N m, rad)\n";
  o += fmt::format("name: \"{}\"\n", p.name);
  o += fmt::format("sex: {}\n", toString(p.sex));
  o += fmt::format("body_mass: {}\nheight: {}\nstrength_factor: {}\n", num(p.body_mass),
                   num(p.height), num(p.strength_factor));
  o += "segments:\n";
  writeSegment(o, "upper_arm", p.upper_arm);
  writeSegment(o, "forearm", p.forearm);
  writeSegment(o, "hand", p.hand);
  o += "joints:\n";
  for (int j = 0; j < kNumJoints; ++j) {
    const JointParams& x = p.joints[static_cast<std::size_t>(j)];
    o += fmt::format(
        "  {}: {{lower: {}, upper: {}, stiffness: {}, rest: {}, damping: {}, limit_stiffness: {}, "
        "limit_damping: {}}}\n",
        kJointNames[static_cast<std::size_t>(j)], num(x.lower), num(x.upper), num(x.stiffness),
        num(x.rest), num(x.damping), num(x.limit_stiffness), num(x.limit_damping));
  }
  o += "muscles:\n";
  for (int i = 0; i < kNumMuscles; ++i) {
    const MuscleParams& m = p.muscles[static_cast<std::size_t>(i)];
    o += fmt::format(
        "  {}: {{max_isometric_force: {}, optimal_fiber_length: {}, tendon_slack_length: {}, "
        "pennation_at_optimal: {}, max_contraction_velocity: {}, activation_time_constant: {}, "
        "deactivation_time_constant: {}}}\n",
        kMuscleNames[static_cast<std::size_t>(i)], num(m.max_isometric_force),
        num(m.optimal_fiber_length), num(m.tendon_slack_length), num(m.pennation_at_optimal),
        num(m.max_contraction_velocity), num(m.activation_time_constant),
        num(m.deactivation_time_constant));
  }
  const MuscleCurveParams& c = p.curves;
  o += fmt::format(
      "muscle_curves: {{kshape_active: {}, kshape_passive: {}, fmax_muscle_strain: {}, af: {}, "
      "flen: {}, fmax_tendon_strain: {}}}\n",
      num(c.kshape_active), num(c.kshape_passive), num(c.fmax_muscle_strain), num(c.af),
      num(c.flen), num(c.fmax_tendon_strain));
  o += "torque_actuators:\n";
  for (int k = 0; k < kNumTorqueActuators; ++k) {
    const auto& t = p.torque_actuators[static_cast<std::size_t>(k)];
    o += fmt::format("  {}: {{max_torque: {}, time_constant: {}}}\n",
                     kJointNames[static_cast<std::size_t>(kTorqueActuatorDofs[static_cast<std::size_t>(k)])],
                     num(t.max_torque), num(t.time_constant));
  }
  o += fmt::format("reserve_max_torque: {}\nsensory_delay: {}\n", num(p.reserve_max_torque),
                   num(p.sensory_delay));
  o += fmt::format("feedback: {{natural_frequency: {}, damping_ratio: {}}}\n",
                   vec(p.feedback.natural_frequency), num(p.feedback.damping_ratio));
  o += fmt::format("short_range_stiffness: {{enabled: {}, gamma: {}, elastic_range: {}, "
                   "lumped_moment_arm_ratio: {}}}\n",
                   boolean(p.short_range_stiffness.enabled), num(p.short_range_stiffness.gamma),
                   num(p.short_range_stiffness.elastic_range),
                   fmt::format("[{}]", fmt::join(p.short_range_stiffness.lumped_moment_arm_ratio, ", ")));
  std::vector<std::string> reflexMuscles;
  for (int i = 0; i < kNumMuscles; ++i)
    if (p.reflex.muscles[static_cast<std::size_t>(i)]) reflexMuscles.push_back(kMuscleNames[static_cast<std::size_t>(i)]);
  o += fmt::format("reflex: {{enabled: {}, gain: {}, velocity_threshold: {}, delay: {}, muscles: [{}]}}\n",
                   boolean(p.reflex.enabled), num(p.reflex.gain), num(p.reflex.velocity_threshold),
                   num(p.reflex.delay), fmt::join(reflexMuscles, ", "));
  o += fmt::format("tremor: {{enabled: {}, frequency: {}, bandwidth: {}, amplitude: {}, seed: \"{}\"}}\n",
                   boolean(p.tremor.enabled), num(p.tremor.frequency), num(p.tremor.bandwidth),
                   vec(p.tremor.amplitude), p.tremor.seed);
  // Written only when set, so that the files (and resolved scenarios) of subjects without them
  // stay as they were before these keys existed.
  if (p.cocontraction != 0.0) o += fmt::format("cocontraction: {}\n", num(p.cocontraction));
  if (p.motor_noise != 0.0) o += fmt::format("motor_noise: {}\n", num(p.motor_noise));
  if (p.tendon != TendonModel::kRigid) o += fmt::format("tendon: {}\n", toString(p.tendon));
  return o;
}

HumanParams subjectFromYaml(const YamlView& root) {
  root.requireMap();
  root.requireKnownKeys({"name", "sex", "body_mass", "height", "strength_factor", "segments",
                         "joints", "muscles", "muscle_curves", "torque_actuators",
                         "reserve_max_torque", "sensory_delay", "feedback", "short_range_stiffness",
                         "reflex", "tremor", "cocontraction", "motor_noise", "tendon"});
  const Sex sex = root.at("sex").asEnum({"male", "female"}) == "male" ? Sex::kMale : Sex::kFemale;
  const double mass = root.at("body_mass").asDouble(20, 250, "kg");
  const double height = root.at("height").asDouble(1.0, 2.5, "m");
  double strength = 1.0;
  root.read("strength_factor", strength, 0.05, 3.0);
  HumanParams p = makeSubjectFromAnthropometry(sex, mass, height, strength);
  p.name = "custom";
  root.read("name", p.name);
  if (auto s = root.find("segments")) {
    s->requireKnownKeys({"upper_arm", "forearm", "hand"});
    if (auto v = s->find("upper_arm")) readSegment(*v, p.upper_arm);
    if (auto v = s->find("forearm")) readSegment(*v, p.forearm);
    if (auto v = s->find("hand")) readSegment(*v, p.hand);
  }
  if (auto js = root.find("joints")) {
    js->requireKnownKeys(names(kJointNames.data(), kJointNames.size()));
    for (int j = 0; j < kNumJoints; ++j) {
      auto v = js->find(kJointNames[static_cast<std::size_t>(j)]);
      if (!v) continue;
      JointParams& x = p.joints[static_cast<std::size_t>(j)];
      v->requireKnownKeys({"lower", "upper", "stiffness", "rest", "damping", "limit_stiffness",
                           "limit_damping"});
      v->read("lower", x.lower, -3.2, 3.2, "rad");
      v->read("upper", x.upper, -3.2, 3.2, "rad");
      v->read("stiffness", x.stiffness, 0, 1e3, "N m/rad");
      v->read("rest", x.rest, -3.2, 3.2, "rad");
      v->read("damping", x.damping, 0, 1e2, "N m s/rad");
      v->read("limit_stiffness", x.limit_stiffness, 0, 1e5, "N m/rad");
      v->read("limit_damping", x.limit_damping, 0, 1e3, "N m s/rad");
      if (x.lower >= x.upper) v->fail(fmt::format("lower ({}) must be < upper ({}) rad", x.lower, x.upper));
    }
  }
  if (auto ms = root.find("muscles")) {
    ms->requireKnownKeys(names(kMuscleNames.data(), kMuscleNames.size()));
    for (int i = 0; i < kNumMuscles; ++i) {
      auto v = ms->find(kMuscleNames[static_cast<std::size_t>(i)]);
      if (!v) continue;
      MuscleParams& m = p.muscles[static_cast<std::size_t>(i)];
      v->requireKnownKeys({"max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
                           "pennation_at_optimal", "max_contraction_velocity",
                           "activation_time_constant", "deactivation_time_constant"});
      v->read("max_isometric_force", m.max_isometric_force, 1e-3, 1e4, "N");
      v->read("optimal_fiber_length", m.optimal_fiber_length, 0.01, 0.5, "m");
      v->read("tendon_slack_length", m.tendon_slack_length, 0, 0.6, "m");
      v->read("pennation_at_optimal", m.pennation_at_optimal, 0, 0.99, "rad");
      v->read("max_contraction_velocity", m.max_contraction_velocity, 0.1, 100, "l0/s");
      v->read("activation_time_constant", m.activation_time_constant, 1e-4, 1, "s");
      v->read("deactivation_time_constant", m.deactivation_time_constant, 1e-4, 1, "s");
    }
  }
  if (auto c = root.find("muscle_curves")) {
    c->requireKnownKeys({"kshape_active", "kshape_passive", "fmax_muscle_strain", "af", "flen",
                         "fmax_tendon_strain"});
    c->read("kshape_active", p.curves.kshape_active, 1e-3, 10);
    c->read("kshape_passive", p.curves.kshape_passive, 1e-3, 20);
    c->read("fmax_muscle_strain", p.curves.fmax_muscle_strain, 1e-3, 2);
    c->read("af", p.curves.af, 1e-3, 10);
    c->read("flen", p.curves.flen, 1.0001, 5);
    c->read("fmax_tendon_strain", p.curves.fmax_tendon_strain, 1e-3, 0.2);
  }
  if (auto ts = root.find("torque_actuators")) {
    std::vector<std::string> allowed;
    for (int dof : kTorqueActuatorDofs) allowed.push_back(kJointNames[static_cast<std::size_t>(dof)]);
    ts->requireKnownKeys(allowed);
    for (int k = 0; k < kNumTorqueActuators; ++k) {
      auto v = ts->find(allowed[static_cast<std::size_t>(k)]);
      if (!v) continue;
      v->requireKnownKeys({"max_torque", "time_constant"});
      auto& t = p.torque_actuators[static_cast<std::size_t>(k)];
      v->read("max_torque", t.max_torque, 1e-3, 1e3, "N m");
      v->read("time_constant", t.time_constant, 1e-4, 1, "s");
    }
  }
  root.read("reserve_max_torque", p.reserve_max_torque, 1e-3, 1e3, "N m");
  root.read("sensory_delay", p.sensory_delay, 0, 0.5, "s");
  if (auto f = root.find("feedback")) {
    f->requireKnownKeys({"natural_frequency", "damping_ratio"});
    f->read("natural_frequency", p.feedback.natural_frequency);
    if (auto w = f->find("natural_frequency");
        w && !((p.feedback.natural_frequency.array() >= 0).all() && (p.feedback.natural_frequency.array() <= 20).all()))
      w->fail("expected natural frequencies in [0, 20] Hz");
    f->read("damping_ratio", p.feedback.damping_ratio, 0, 10);
  }
  if (auto r = root.find("short_range_stiffness")) {
    r->requireKnownKeys({"enabled", "gamma", "elastic_range", "lumped_moment_arm_ratio"});
    r->read("enabled", p.short_range_stiffness.enabled);
    r->read("gamma", p.short_range_stiffness.gamma, 0, 100);
    r->read("elastic_range", p.short_range_stiffness.elastic_range, 1e-4, 0.2, "l0");
    if (auto rho = r->find("lumped_moment_arm_ratio")) {
      const std::vector<double> v = rho->asDoubles(kNumTorqueActuators);
      for (int k = 0; k < kNumTorqueActuators; ++k) {
        if (!(v[static_cast<std::size_t>(k)] >= 0 && v[static_cast<std::size_t>(k)] <= 2))
          rho->fail("expected 4 ratios in [0, 2] (shoulder flexion, abduction, rotation, pronation)");
        p.short_range_stiffness.lumped_moment_arm_ratio[static_cast<std::size_t>(k)] = v[static_cast<std::size_t>(k)];
      }
    }
  }
  if (auto r = root.find("reflex")) {
    r->requireKnownKeys({"enabled", "gain", "velocity_threshold", "delay", "muscles"});
    r->read("enabled", p.reflex.enabled);
    r->read("gain", p.reflex.gain, 0, 100);
    r->read("velocity_threshold", p.reflex.velocity_threshold, 0, 100, "l0/s");
    r->read("delay", p.reflex.delay, 0, 0.5, "s");
    if (auto m = r->find("muscles")) {
      m->requireSequence();
      p.reflex.muscles.fill(false);
      for (std::size_t k = 0; k < m->size(); ++k) {
        const std::string name = m->at(k).asString();
        const auto it = std::find(kMuscleNames.begin(), kMuscleNames.end(), name);
        if (it == kMuscleNames.end())
          m->at(k).fail(fmt::format("expected a muscle name ({}), got '{}'", fmt::join(kMuscleNames, ", "), name));
        p.reflex.muscles[static_cast<std::size_t>(it - kMuscleNames.begin())] = true;
      }
    }
  }
  if (auto t = root.find("tremor")) {
    t->requireKnownKeys({"enabled", "frequency", "bandwidth", "amplitude", "seed"});
    t->read("enabled", p.tremor.enabled);
    t->read("frequency", p.tremor.frequency, 0.1, 100, "Hz");
    t->read("bandwidth", p.tremor.bandwidth, 0.01, 100, "Hz");
    t->read("amplitude", p.tremor.amplitude);
    if (auto a = t->find("amplitude"); a && !(p.tremor.amplitude.array() >= 0).all())
      a->fail("expected tremor amplitudes >= 0 N m");
    if (auto s = t->find("seed")) {
      const std::string txt = s->asString();
      char* end = nullptr;
      errno = 0;
      const unsigned long long v = std::strtoull(txt.c_str(), &end, 10);
      if (txt.empty() || *end != '\0' || errno == ERANGE || txt[0] == '-')
        s->fail(fmt::format("expected an unsigned 64-bit integer, got '{}'", txt));
      p.tremor.seed = v;
    }
  }
  root.read("cocontraction", p.cocontraction, 0.0, 1.0);
  root.read("motor_noise", p.motor_noise, 0.0, 1.0);
  if (auto t = root.find("tendon"))
    p.tendon = t->asEnum({"rigid", "compliant"}) == "rigid" ? TendonModel::kRigid : TendonModel::kCompliant;
  try {
    validate(p);
  } catch (const Error& e) {
    root.fail(e.what());
  }
  return p;
}

HumanParams loadSubjectFile(const std::filesystem::path& path) {
  return subjectFromYaml(YamlView::loadFile(path));
}

void saveSubjectFile(const std::filesystem::path& path, const HumanParams& p) {
  validate(p);
  writeFileAtomically(path, toYaml(p));
}

HumanParams resolveSubject(const std::string& spec) {
  if (spec.rfind("sample:", 0) == 0) {
    const auto colon = spec.find(':', 7);
    auto parse = [&](const std::string& s) {
      char* end = nullptr;
      errno = 0;
      const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
      EXO_THROW_UNLESS(!s.empty() && *end == '\0' && errno != ERANGE && s[0] != '-',
                       "subject '{}': expected sample:SEED:INDEX with unsigned integers", spec);
      return static_cast<std::uint64_t>(v);
    };
    EXO_THROW_UNLESS(colon != std::string::npos,
                     "subject '{}': expected sample:SEED:INDEX with unsigned integers", spec);
    return PopulationSampler(parse(spec.substr(7, colon - 7))).sample(parse(spec.substr(colon + 1)));
  }
  const std::filesystem::path path(spec);
  if (path.extension() == ".yaml" || path.extension() == ".yml") return loadSubjectFile(path);
  return makeSubject(spec);
}

bool operator==(const HumanParams& a, const HumanParams& b) { return toYaml(a) == toYaml(b); }

}  // namespace exo::human
