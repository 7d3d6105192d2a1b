#include "scenarios/format/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "control/registry.h"
#include "core/atomic_file.h"
#include "core/hash.h"
#include "core/rng.h"
#include "core/yaml_reader.h"
#include "core/yaml_strict.h"
#include "exo_model/exo_params.h"
#include "human_model/human_params.h"
#include "human_model/population.h"
#include "human_model/subject_io.h"
#include "scenarios/format/time_function.h"

namespace exo::scenarios {

namespace {

int jointIndex(const YamlView& v) {
  const std::string n = v.asString();
  for (int i = 0; i < kNumJoints; ++i)
    if (n == kJointNames[static_cast<std::size_t>(i)]) return i;
  v.fail(fmt::format("expected a joint name ({}), got '{}'", fmt::join(kJointNames, ", "), n));
}

/// Reads a parameter map against the registry's field table: unknown keys, wrong sizes and
/// out-of-range values fail here, with the file and line.
control::ParamValues readParams(const YamlView& v, const std::vector<control::FieldSpec>& fields, int numJoints) {
  std::vector<std::string> keys;
  for (const auto& f : fields) keys.push_back(f.key);
  v.requireKnownKeys(keys);
  control::ParamValues out;
  for (const std::string& key : v.keys()) {
    const YamlView c = v.at(key);
    const auto& spec = *std::find_if(fields.begin(), fields.end(),
                                     [&](const control::FieldSpec& f) { return f.key == key; });
    std::vector<double> values;
    if (c.isSequence()) {
      if (spec.defaults.size() != 5) c.fail("expected one number");
      values = c.asDoubles(static_cast<std::size_t>(numJoints));  // one per exo joint
    } else {
      values = {c.asDouble()};
    }
    for (double x : values)
      if (x < spec.lo || x > spec.hi)
        c.fail(fmt::format("expected a number in [{}, {}] {}, got {}", spec.lo, spec.hi, spec.unit, x));
    out[key] = values;
  }
  return out;
}

}  // namespace

ControllerSpec readControllerSpec(const YamlView& v, int numJoints) {
  ControllerSpec spec;
  if (v.isScalar()) {
    spec.name = v.asString();
  } else {
    v.requireKnownKeys({"name", "params", "safety", "policy"});
    spec.name = v.at("name").asString();
  }
  const YamlView nameView = v.isScalar() ? v : v.at("name");
  bool known = false;
  for (const auto& i : control::controllerInfos()) known = known || i.name == spec.name;
  if (!known) {
    std::vector<std::string> names;
    for (const auto& i : control::controllerInfos()) names.push_back(i.name);
    nameView.fail(fmt::format("unknown controller '{}'; expected one of: {}", spec.name,
                              fmt::join(names, ", ")));
  }
  if (!v.isScalar()) {
    if (auto p = v.find("params")) spec.params = readParams(*p, control::findControllerInfo(spec.name).fields, numJoints);
    if (auto p = v.find("safety")) spec.safety = readParams(*p, control::safetyFields(), numJoints);
    if (auto p = v.find("policy")) {
      if (spec.name != "aitsmc") p->fail("only aitsmc takes a gain policy");
      spec.policy = p->asString();
      if (spec.policy != "fixed") {
        const std::filesystem::path file = std::filesystem::path(v.file()).parent_path() / spec.policy;
        if (!std::filesystem::exists(file)) p->fail(fmt::format("policy file '{}' does not exist", file.string()));
        spec.policy = file.lexically_normal().string();
        spec.policyKey = p->where();
      }
    }
  }
  return spec;
}

namespace {

/// `recorded: {file, columns, in_degrees, lowpass}` or the inline resolved form
/// `recorded: {time: [...], <joint>: [...], ...}`.
TaskSegment readRecorded(const YamlView& r) {
  TaskSegment seg;
  seg.kind = TaskSegment::Kind::kRecorded;
  RecordedMotion m;
  if (r.has("file")) {
    r.requireKnownKeys({"file", "columns", "in_degrees", "lowpass"});
    std::filesystem::path file = r.at("file").asString();
    if (file.is_relative()) file = std::filesystem::path(r.file()).parent_path() / file;
    if (!std::filesystem::exists(file)) r.at("file").fail(fmt::format("motion file '{}' does not exist", file.string()));
    MotionFileOptions o;
    if (auto c = r.find("columns")) {
      std::vector<std::string> joints(kJointNames.begin(), kJointNames.end());
      c->requireKnownKeys(joints);
      for (const std::string& k : c->keys()) o.columns[k] = c->at(k).asString();
    }
    r.read("in_degrees", o.csvInDegrees);
    r.read("lowpass", o.lowpassHz, 0.0, 1000.0, "Hz");
    try {
      m = loadMotionFile(file, o);
    } catch (const Error& e) {
      r.at("file").fail(e.what());
    }
    seg.source = file.lexically_normal().string();
  } else {
    std::vector<std::string> keys(kJointNames.begin(), kJointNames.end());
    keys.push_back("time");
    r.requireKnownKeys(keys);
    const YamlView tv = r.at("time");
    tv.requireSequence();
    for (std::size_t i = 0; i < tv.size(); ++i) m.time.push_back(tv.at(i).asDouble(-1e6, 1e6, "s"));
    for (int j = 0; j < kNumJoints; ++j) {
      const auto v = r.find(kJointNames[static_cast<std::size_t>(j)]);
      if (!v) continue;
      v->requireSequence();
      if (v->size() != m.time.size()) v->fail(fmt::format("expected {} angles (one per time), got {}", m.time.size(), v->size()));
      m.driven[static_cast<std::size_t>(j)] = true;
      m.q.resize(m.time.size(), Vector5::Zero());
      for (std::size_t i = 0; i < v->size(); ++i) m.q[i][j] = v->at(i).asDouble(-3.15, 3.15, "rad");
    }
    if (m.q.empty()) r.fail("expected at least one joint's angles beside 'time'");
    if (m.time.size() < 2) tv.fail("expected at least 2 samples");
    for (std::size_t i = 1; i < m.time.size(); ++i)
      if (!(m.time[i] > m.time[i - 1])) tv.at(i).fail("expected increasing times");
  }
  const double t0 = m.time.front();
  for (double& t : m.time) t -= t0;
  seg.duration = m.time.back();
  seg.recorded = std::make_shared<const RecordedMotion>(std::move(m));
  return seg;
}

TaskSegment readSegment(const YamlView& v) {
  v.requireKnownKeys({"hold", "reach", "sinusoid", "recorded"});
  EXO_THROW_UNLESS(v.size() == 1, "{}: a task segment has exactly one of hold, reach, sinusoid, recorded",
                   v.where());
  TaskSegment seg;
  if (auto rec = v.find("recorded")) return readRecorded(*rec);
  if (auto h = v.find("hold")) {
    seg.kind = TaskSegment::Kind::kHold;
    seg.duration = h->asDouble(0.0, 1e6, "s");
  } else if (auto r = v.find("reach")) {
    r->requireKnownKeys({"target", "duration"});
    seg.kind = TaskSegment::Kind::kReach;
    seg.target = r->at("target").asVector5();
    seg.duration = r->at("duration").asDouble(1e-3, 1e6, "s");
  } else {
    const YamlView s = v.at("sinusoid");
    s.requireKnownKeys({"joint", "amplitude", "frequency", "duration"});
    seg.kind = TaskSegment::Kind::kSinusoid;
    seg.joint = jointIndex(s.at("joint"));
    seg.amplitude = s.at("amplitude").asDouble(0.0, 1.5, "rad");
    seg.frequency = s.at("frequency").asDouble(1e-3, 20.0, "Hz");
    seg.duration = s.at("duration").asDouble(1e-3, 1e6, "s");
  }
  return seg;
}

DisturbanceSpec readDisturbance(const YamlView& v) {
  v.requireKnownKeys({"body", "point", "frame", "force"});
  DisturbanceSpec d;
  if (auto b = v.find("body"))
    d.body = b->asEnum({"human_hand", "human_forearm", "human_upper_arm", "exo_handle",
                        "exo_end_effector", "exo_link0", "exo_link1", "exo_link2", "exo_link3", "exo_link4"});
  v.read("point", d.point);
  if (auto f = v.find("frame")) f->asEnum({"ground"});  // the only frame so far
  const YamlView f = v.at("force");
  if (!f.isSequence() || f.size() != 3) f.fail("expected a list of 3 expressions in t [N]");
  for (std::size_t i = 0; i < 3; ++i) {
    const YamlView e = f.at(i);
    d.force[i] = e.asString();
    try {
      TimeFunction check(d.force[i]);
    } catch (const Error& err) {
      e.fail(err.what());
    }
  }
  return d;
}


PaperRow readPaperRow(const YamlView& v) {
  v.requireKnownKeys({"label", "ISE", "ITSE", "CE", "ACM"});
  PaperRow r;
  v.read("label", r.label);
  r.ise = v.at("ISE").asDouble(0, 1e12);
  r.itse = v.at("ITSE").asDouble(0, 1e12);
  r.ce = v.at("CE").asDouble(0, 1e12);
  r.acm = v.at("ACM").asDouble(0, 1e12);
  return r;
}

/// A number (the same on every axis) or a list of 3, each in [lo, hi].
Vector3 readAxes(const YamlView& v, double lo, double hi, const char* unit) {
  if (v.isScalar()) return Vector3::Constant(v.asDouble(lo, hi, unit));
  const Vector3 x = v.asVector3();
  for (int i = 0; i < 3; ++i)
    if (!(x[i] >= lo && x[i] <= hi))
      v.at(static_cast<std::size_t>(i)).fail(fmt::format("expected a number in [{}, {}] {}, got {}", lo, hi, unit, x[i]));
  return x;
}

/// `cuffs: {upper_arm: {...}, forearm: {...}, handle: {...}, NAME: {...}}`: a default cuff's keys
/// change it, `NAME: none` removes it, a new NAME adds a cuff (exo_link, segment and distance
/// required). 1 to 4 cuffs.
void readCuffs(const YamlView& v, std::vector<coupling::StrapParams>& straps) {
  v.requireMap();
  for (const std::string& key : v.keys()) {
    const YamlView c = v.at(key);
    auto it = std::find_if(straps.begin(), straps.end(), [&](const auto& x) { return x.name == key; });
    if (c.isScalar() && c.asString() == "none") {
      if (it == straps.end()) c.fail(fmt::format("there is no cuff '{}' to remove", key));
      straps.erase(it);
      continue;
    }
    c.requireKnownKeys({"stiffness", "damping", "rotational_stiffness", "rotational_damping", "model",
                        "exponential_scale", "free_play", "contact_width", "contact_diameter", "exo_link", "pose",
                        "segment", "distance"});
    if (it == straps.end()) {
      for (const char* k : {"exo_link", "segment", "distance"})
        if (!c.has(k)) c.fail(fmt::format("a new cuff needs exo_link, segment and distance (missing '{}')", k));
      coupling::StrapParams added;  // the default cuff design (Schiebl 2025, see StrapParams)
      added.name = key;
      added.exoFrame = key;
      straps.push_back(added);
      it = straps.end() - 1;
    }
    auto& st = *it;
    if (auto x = c.find("exo_link")) {
      st.exoLink = x->asString();
      st.exoFrame = key;  // the mount frame resolveExoParams adds
    }
    if (auto x = c.find("pose")) {
      if (!c.has("exo_link")) x->fail("a pose is relative to the exo_link it names: expected exo_link too");
      x->requireKnownKeys({"xyz", "rpy"});
      x->read("xyz", st.mountXyz);
      x->read("rpy", st.mountRpy);
      if (st.mountXyz.norm() > 1.0) x->at("xyz").fail("expected |xyz| <= 1 m");
    }
    if (auto x = c.find("segment")) st.humanSegment = x->asEnum({"upper_arm", "forearm", "hand"});
    if (auto x = c.find("distance")) st.segmentDistance = x->asDouble(0.0, 0.5, "m");
    if (c.has("segment") && !c.has("distance")) c.fail("a cuff placed on a segment needs its distance along it");
    if (auto x = c.find("stiffness")) st.stiffness = readAxes(*x, 1.0, 1e7, "N/m");
    if (auto x = c.find("damping")) st.damping = readAxes(*x, 0.0, 1e5, "N s/m");
    if (auto x = c.find("rotational_stiffness")) st.rotationalStiffness = readAxes(*x, 0.0, 1e4, "N m/rad");
    c.read("rotational_damping", st.rotationalDamping, 0.0, 1e3, "N m s/rad");
    if (auto x = c.find("model"))
      st.model = x->asEnum({"linear", "exponential"}) == "linear" ? coupling::StrapModel::kLinear
                                                                  : coupling::StrapModel::kExponential;
    c.read("exponential_scale", st.exponentialScale, 1e-4, 1.0, "m");
    c.read("free_play", st.freePlay, 0.0, 0.05, "m");
    c.read("contact_width", st.contactWidth, 0.01, 0.3, "m");
    c.read("contact_diameter", st.contactDiameter, 0.01, 0.3, "m");
  }
  if (straps.empty() || straps.size() > 4)
    v.fail(fmt::format("expected 1 to 4 cuffs, got {}", straps.size()));
}

/// A link overlay `exo.links.NAME`: `inertia: mesh` with density or mass (and `meshes:
/// collision`), or mass, com and inertia [ixx, iyy, izz, ixy, ixz, iyz] given.
ExoLinkOverlay readLinkOverlay(const YamlView& v) {
  v.requireKnownKeys({"inertia", "density", "mass", "com", "meshes"});
  ExoLinkOverlay o;
  const YamlView inertia = v.at("inertia");
  if (inertia.isScalar()) {
    if (inertia.asEnum({"mesh", "urdf"}) == "urdf") {
      for (const char* k : {"density", "mass", "com", "meshes"})
        if (v.has(k)) v.at(k).fail("expected no mass data with inertia: urdf (the file's <inertial>)");
      return o;
    }
    o.source = ExoLinkOverlay::Source::kMesh;
    if (v.has("density") == v.has("mass")) v.fail("inertia: mesh needs either density [kg/m^3] or mass [kg]");
    if (auto x = v.find("density")) o.density = x->asDouble(1.0, 1e5, "kg/m^3");
    if (auto x = v.find("mass")) o.mass = x->asDouble(1e-4, 100.0, "kg");
    if (v.has("com")) v.at("com").fail("expected no com with inertia: mesh (the meshes give it)");
    if (auto x = v.find("meshes")) o.collision = x->asEnum({"visual", "collision"}) == "collision";
    return o;
  }
  o.source = ExoLinkOverlay::Source::kGiven;
  const std::vector<double> I = inertia.asDoubles(6);
  if (!v.has("mass") || !v.has("com")) v.fail("a given inertia needs the link's mass and com too");
  o.given.mass = v.at("mass").asDouble(1e-4, 100.0, "kg");
  o.given.com = v.at("com").asVector3();
  o.given.inertiaCom << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
  if (v.has("density") || v.has("meshes")) v.fail("expected no density or meshes with a given inertia");
  return o;
}

/// A joint overlay `exo.joints.NAME`: the drive's fields, its range, or `passive`.
ExoJointOverlay readJointOverlay(const YamlView& v) {
  v.requireKnownKeys({"gear_ratio", "rotor_inertia", "viscous", "coulomb", "coulomb_velocity", "bandwidth_hz",
                      "delay", "torque_limit", "range", "passive"});
  ExoJointOverlay o;
  auto read = [&](const char* key, std::optional<double>& out, double lo, double hi, const char* unit) {
    if (auto x = v.find(key)) out = x->asDouble(lo, hi, unit);
  };
  read("gear_ratio", o.gearRatio, 1e-3, 1e4, "");
  read("rotor_inertia", o.rotorInertia, 0.0, 1.0, "kg m^2");
  read("viscous", o.viscous, 0.0, 1e4, "");
  read("coulomb", o.coulomb, 0.0, 1e4, "");
  read("coulomb_velocity", o.coulombVelocity, 1e-4, 10.0, "");
  read("bandwidth_hz", o.bandwidthHz, 0.0, 1e5, "Hz");
  read("delay", o.delay, 0.0, 0.1, "s");
  read("torque_limit", o.torqueLimit, 1e-3, 1e5, "");
  if (auto x = v.find("range")) {
    const std::vector<double> r = x->asDoubles(2);
    if (!(r[0] < r[1])) x->fail(fmt::format("expected [lower, upper] with lower < upper, got [{}, {}]", r[0], r[1]));
    o.range = JointRange{r[0], r[1]};
  }
  if (auto x = v.find("passive")) {
    PassiveJointParams p;
    p.passive = true;
    if (!(x->isScalar() && x->asBool())) {
      x->requireKnownKeys({"stiffness", "damping", "friction", "rest"});
      x->read("stiffness", p.stiffness, 0.0, 1e6, "");
      x->read("damping", p.damping, 0.0, 1e4, "");
      x->read("friction", p.friction, 0.0, 1e4, "");
      x->read("rest", p.rest, -1e3, 1e3, "");
    }
    for (const char* k : {"gear_ratio", "rotor_inertia", "bandwidth_hz", "delay", "torque_limit"})
      if (v.has(k)) v.at(k).fail("a passive joint has no drive: expected no drive keys");
    o.passive = p;
  }
  return o;
}

/// The realistic nominal-model errors for the scenario's exo: a URDF exo has no named segment
/// lengths (no length errors) and takes the preset's joint offsets in turn over its joints.
NominalModelErrors realisticErrorsFor(int numJoints, bool urdf) {
  NominalModelErrors e = defaultNominalModelErrors();
  if (!urdf) return e;
  e.upperArmLengthError = e.forearmLengthError = 0.0;
  const ExoVector offsets = e.jointOffset;
  e.jointOffset.resize(numJoints);
  for (int i = 0; i < numJoints; ++i) e.jointOffset[i] = offsets[i % offsets.size()];
  return e;
}

/// `exo: {urdf: FILE, tip, ignore, joints, links}`: the chain is read here so that a bad file or
/// an overlay naming no joint stops the load with the key's line.
void readUrdfExo(const YamlView& v, Scenario& s) {
  UrdfExoSpec spec;
  std::filesystem::path file = v.at("urdf").asString();
  if (file.is_relative()) file = std::filesystem::path(v.file()).parent_path() / file;
  if (!std::filesystem::exists(file)) v.at("urdf").fail(fmt::format("URDF file '{}' not found", file.string()));
  spec.file = file;
  if (auto x = v.find("tip")) spec.chain.tip = x->asString();
  if (auto x = v.find("ignore")) {
    x->requireSequence();
    for (std::size_t i = 0; i < x->size(); ++i) spec.chain.ignore.push_back(x->at(i).asString());
  }
  ExoChainDescription chain;
  try {
    chain = readUrdfChain(file, spec.chain);
  } catch (const Error& e) {
    v.at("urdf").fail(e.what());
  }
  if (auto j = v.find("joints")) {
    j->requireMap();
    for (const std::string& name : j->keys()) {
      if (!chain.findJoint(name)) {
        std::string names;
        for (const auto& x : chain.joints) names += (names.empty() ? "" : ", ") + x.name;
        j->at(name).fail(fmt::format("the URDF chain has no joint '{}' (its joints: {})", name, names));
      }
      spec.joints[name] = readJointOverlay(j->at(name));
    }
  }
  if (auto l = v.find("links")) {
    l->requireMap();
    for (const std::string& name : l->keys()) {
      bool found = false;
      for (const auto& x : chain.links) found = found || x.name == name;
      if (!found) l->at(name).fail(fmt::format("the URDF chain has no moving link '{}'", name));
      spec.links[name] = readLinkOverlay(l->at(name));
    }
  }
  try {
    s.exoUrdfParams = makeUrdfExoParams(spec);
  } catch (const Error& e) {
    v.at("urdf").fail(e.what());
  }
  s.exoUrdf = spec;
  s.exoPreset = KinematicPreset::kUrdf;
  s.nominalErrors = realisticErrorsFor(s.exoUrdfParams->numJoints(), true);
}

/// `sensors: ideal | realistic` or a map: an optional `preset` (default realistic) the keys then
/// override.
void readSensors(const YamlView& v, coupling::SensorParams& p) {
  auto preset = [](const YamlView& x) {
    return x.asEnum({"realistic", "ideal"}) == "ideal" ? coupling::idealSensors() : coupling::realisticSensors();
  };
  if (v.isScalar()) {
    p = preset(v);
    return;
  }
  v.requireKnownKeys({"preset", "encoder", "load_cell"});
  if (auto x = v.find("preset")) p = preset(*x);
  if (auto e = v.find("encoder")) {
    e->requireKnownKeys({"resolution", "velocity_cutoff", "delay"});
    e->read("resolution", p.encoder.resolution, 0.0, 0.1, "rad");
    e->read("velocity_cutoff", p.encoder.velocityCutoffHz, 0.0, 1e4, "Hz");
    e->read("delay", p.encoder.delay, 0.0, 0.1, "s");
  }
  if (auto l = v.find("load_cell")) {
    l->requireKnownKeys({"force_noise", "torque_noise", "bias", "bias_force_sd", "bias_torque_sd", "force_drift",
                         "torque_drift", "bandwidth", "delay"});
    l->read("force_noise", p.loadCell.forceNoiseSd, 0.0, 100.0, "N");
    l->read("torque_noise", p.loadCell.torqueNoiseSd, 0.0, 10.0, "N m");
    if (auto b = l->find("bias")) {
      const auto x = b->asDoubles(6);
      for (std::size_t i = 0; i < 6; ++i) {
        if (std::abs(x[i]) > 100.0) b->at(i).fail(fmt::format("expected |bias| <= 100 (N m, N), got {}", x[i]));
        p.loadCell.bias[static_cast<Eigen::Index>(i)] = x[i];
      }
    }
    l->read("bias_force_sd", p.loadCell.biasForceSd, 0.0, 100.0, "N");
    l->read("bias_torque_sd", p.loadCell.biasTorqueSd, 0.0, 10.0, "N m");
    l->read("force_drift", p.loadCell.forceDrift, 0.0, 10.0, "N/s^0.5");
    l->read("torque_drift", p.loadCell.torqueDrift, 0.0, 1.0, "N m/s^0.5");
    l->read("bandwidth", p.loadCell.bandwidthHz, 0.0, 1e5, "Hz");
    l->read("delay", p.loadCell.delay, 0.0, 0.1, "s");
  }
}

/// `nominal_model_errors: ideal | realistic` or a map: an optional `preset` (default realistic)
/// the keys then override.
void readNominalErrors(const YamlView& v, NominalModelErrors& e, int numJoints, bool urdf) {
  auto preset = [&](const YamlView& x) {
    return x.asEnum({"realistic", "ideal"}) == "ideal" ? NominalModelErrors{} : realisticErrorsFor(numJoints, urdf);
  };
  if (v.isScalar()) {
    e = preset(v);
    return;
  }
  v.requireKnownKeys({"preset", "mass", "com", "friction", "armature", "upper_arm_length", "forearm_length",
                      "joint_offset"});
  if (auto x = v.find("preset")) e = preset(*x);
  v.read("mass", e.massError, -0.9, 2.0);
  v.read("com", e.comError, -0.9, 2.0);
  v.read("friction", e.frictionError, -0.9, 2.0);
  v.read("armature", e.armatureError, -0.9, 2.0);
  v.read("upper_arm_length", e.upperArmLengthError, -0.05, 0.05, "m");
  v.read("forearm_length", e.forearmLengthError, -0.05, 0.05, "m");
  if (auto j = v.find("joint_offset")) {
    ExoVector x;
    if (j->isScalar()) {
      x = ExoVector::Constant(numJoints, j->asDouble());
    } else {
      const std::vector<double> d = j->asDoubles(static_cast<std::size_t>(numJoints));  // one per exo joint
      x = Eigen::Map<const Eigen::VectorXd>(d.data(), numJoints);
    }
    for (int i = 0; i < numJoints; ++i)
      if (!(std::abs(x[i]) <= 0.1))
        (j->isScalar() ? *j : j->at(static_cast<std::size_t>(i)))
            .fail(fmt::format("expected a number in [-0.1, 0.1] rad, got {}", x[i]));
    e.jointOffset = x;
  }
}

/// `subject: PRESET | {population: {...}} | {file: PATH} | {params: {...}, source: TEXT}`.
void readSubject(const YamlView& v, Scenario& s) {
  if (v.isScalar()) {
    s.subject = v.asString();
    std::vector<std::string> names;
    for (const char* n : human::subjectPresetNames()) names.push_back(n);
    for (const char* n : human::impairedPresetNames()) names.push_back(n);
    names.push_back("ideal");  // male50 without co-contraction or motor noise
    if (std::find(names.begin(), names.end(), s.subject) == names.end())
      v.fail(fmt::format("expected a subject preset ({}), {{population: ...}}, {{file: ...}} or "
                         "{{params: ...}}, got '{}'", fmt::join(names, ", "), s.subject));
    return;
  }
  v.requireKnownKeys({"population", "file", "params", "source"});
  const int forms = int(v.has("population")) + int(v.has("file")) + int(v.has("params"));
  if (forms != 1) v.fail("expected exactly one of population, file, params");
  if (auto p = v.find("population")) {
    p->requireKnownKeys({"seed", "index", "spasticity_probability", "tremor_probability",
                         "impairment_probability"});
    const auto seed = static_cast<std::uint64_t>(p->at("seed").asInt(0, 1L << 62));
    const auto index = static_cast<std::uint64_t>(p->at("index").asInt(0, 1L << 40));
    human::PopulationParams pp;
    p->read("spasticity_probability", pp.spasticity_probability, 0.0, 1.0);
    p->read("tremor_probability", pp.tremor_probability, 0.0, 1.0);
    p->read("impairment_probability", pp.impairment_probability, 0.0, 1.0);
    s.subjectParams = human::PopulationSampler(seed, pp).sample(index);
    s.subject = s.subjectParams->name;
  } else if (auto f = v.find("file")) {
    std::filesystem::path path = f->asString();
    if (path.is_relative()) path = std::filesystem::path(v.file()).parent_path() / path;
    if (!std::filesystem::exists(path)) f->fail(fmt::format("subject file '{}' not found", path.string()));
    s.subjectParams = human::loadSubjectFile(path);
    s.subject = path.string();
  } else {
    s.subjectParams = human::subjectFromYaml(v.at("params"));
    s.subject = s.subjectParams->name;
  }
  v.read("source", s.subject);
}

/// One `faults:` entry, its target checked against the run's names (docs/faults.md).
coupling::FaultSpec readFault(const YamlView& v, const Scenario& s) {
  using coupling::FaultClass;
  v.requireMap();
  coupling::FaultSpec f;
  const YamlView kind = v.at("kind");
  try {
    f.kind = coupling::parseFaultKind(kind.asString());
  } catch (const Error& e) {
    kind.fail(e.what());
  }
  std::vector<std::string> keys = {"kind", "at", "duration", "target"};
  for (const std::string& k : coupling::faultKeys(f.kind)) keys.push_back(k);
  v.requireKnownKeys(keys);
  f.at = v.at("at").asDouble(0.0, 1e6, "s");
  bool durationGiven = false;
  if (auto d = v.find("duration")) {
    f.duration = d->asDouble(0.0, 1e6, "s");
    durationGiven = true;
  }
  v.read("magnitude", f.magnitude, f.kind == coupling::FaultKind::kEncoderJump ? -10.0 : 0.0,
         f.kind == coupling::FaultKind::kSpasm ? 1.0 : f.kind == coupling::FaultKind::kDelaySpike ? 1.0 : 1e4,
         f.kind == coupling::FaultKind::kEncoderJump   ? "rad"
         : f.kind == coupling::FaultKind::kDelaySpike  ? "s"
         : f.kind == coupling::FaultKind::kStrapSlip   ? "m"
         : f.kind == coupling::FaultKind::kSpasm       ? "(excitation)"
                                                       : "N");
  v.read("factor", f.factor, f.kind == coupling::FaultKind::kLoadCellGain ? -10.0 : 1e-3,
         f.kind == coupling::FaultKind::kLoadCellGain ? 10.0 : 1.0, "");
  v.read("resolution", f.resolution, 1e-9, 1.0, "rad");
  v.read("ramp", f.ramp, 0.0, 1e3, "s");
  if (auto d = v.find("direction")) {
    f.direction = d->asVector3();
    if (!(f.direction.norm() > 0)) d->fail("expected a non-zero direction");
  }
  const FaultClass c = coupling::faultClass(f.kind);
  const bool exoOnly = s.mode == RunMode::kExoOnly;
  std::vector<std::string> names;
  const char* what = "";
  if (c == FaultClass::kLoadCell || c == FaultClass::kStrap) {
    what = "a cuff";
    if (!exoOnly)
      for (const auto& st : s.straps) names.push_back(st.name);
    else if (c == FaultClass::kLoadCell)
      for (const auto& d : s.disturbances) names.push_back(d.body);
  } else if (c == FaultClass::kEncoder || c == FaultClass::kActuator) {
    what = "a joint";
    if (s.exoUrdfParams) names = s.exoUrdfParams->jointNames;
    else names.assign(kJointNames.begin(), kJointNames.end());
  } else if (c == FaultClass::kHuman) {
    what = "muscles";
    if (!exoOnly) names.assign(human::kMuscleNames.begin(), human::kMuscleNames.end());
  }
  auto list = [&] {
    std::string out;
    for (const auto& n : names) out += out.empty() ? n : ", " + n;
    return out.empty() ? std::string("none in this scenario") : out;
  };
  if (c == FaultClass::kNone || c == FaultClass::kTiming) {
    if (v.has("target")) v.at("target").fail(fmt::format("a {} fault has no target", coupling::toString(c)));
  } else {
    const YamlView t = v.at("target");
    if (t.isSequence()) {
      if (c != FaultClass::kHuman) t.fail(fmt::format("expected one name ({}: {})", what, list()));
      for (std::size_t i = 0; i < t.size(); ++i) f.target.push_back(t.at(i).asString());
    } else {
      f.target.push_back(t.asString());
    }
    for (const std::string& n : f.target)
      if (std::find(names.begin(), names.end(), n) == names.end())
        t.fail(fmt::format("'{}' is not {} of this scenario (expected {})", n, what, list()));
  }
  return coupling::faultDefaults(f, durationGiven);
}

void readOutput(const YamlView& v, Scenario& s) {
  v.requireKnownKeys({"period", "columns", "format", "compression"});
  if (auto c = v.find("compression")) {
    const double level = c->asDouble(0, 9, "");
    if (level != std::round(level)) c->fail(fmt::format("expected a whole number in [0, 9], got {}", level));
    s.outputCompression = static_cast<int>(level);
  }
  if (auto f = v.find("format")) {
    s.outputFormat = f->asString();
    if (s.outputFormat != "csv" && s.outputFormat != "hdf5" && s.outputFormat != "both")
      f->fail(fmt::format("expected csv, hdf5 or both, got '{}'", s.outputFormat));
  }
  if (auto p = v.find("period")) {
    s.outputPeriod = p->asDouble(s.controlPeriod, 3600.0, "s");
    const double every = s.outputPeriod / s.controlPeriod;
    if (std::abs(every - std::round(every)) > 1e-9 * every)
      p->fail(fmt::format("expected a whole multiple of control_period ({} s), got {} s", s.controlPeriod,
                          s.outputPeriod));
  }
  if (auto c = v.find("columns")) {
    c->requireSequence();
    if (c->size() == 0) c->fail("expected at least one column group (omit the key for every column)");
    for (std::size_t i = 0; i < c->size(); ++i) {
      const YamlView e = c->at(i);
      const std::string g = e.asString();
      const auto& groups = outputColumnGroups();
      if (std::find(groups.begin(), groups.end(), g) == groups.end())
        e.fail(fmt::format("unknown column group '{}'; expected one of: {}", g, fmt::join(groups, ", ")));
      if (std::find(s.outputColumns.begin(), s.outputColumns.end(), g) != s.outputColumns.end())
        e.fail(fmt::format("column group '{}' listed twice", g));
      s.outputColumns.push_back(g);
    }
  }
}

Scenario readScenario(const YamlView& root) {
  root.requireKnownKeys({"name", "description", "mode", "duration", "control_period", "policy_period",
                         "seed", "integrator", "subject", "exo", "cuffs", "sensors",
                         "nominal_model_errors", "cuff_placement", "comfort", "initial_state", "human", "task",
                         "disturbances", "controllers", "paper_table", "max_evaluations_per_period", "faults",
                         "output"});
  Scenario s;
  s.file = root.file();
  s.name = std::filesystem::path(root.file()).stem().string();
  root.read("name", s.name);
  root.read("description", s.description);
  if (auto v = root.find("mode"))
    s.mode = v->asEnum({"cosim", "exo_only"}) == "cosim" ? RunMode::kCoSimulation : RunMode::kExoOnly;
  const bool exoOnly = s.mode == RunMode::kExoOnly;
  root.read("duration", s.duration, 1e-3, 3600.0, "s");
  root.read("control_period", s.controlPeriod, 1e-5, 0.1, "s");
  root.read("policy_period", s.policyPeriod, 1e-5, 10.0, "s");
  if (s.policyPeriod < s.controlPeriod)
    root.at("policy_period").fail("must be >= control_period");
  if (auto v = root.find("seed")) s.seed = static_cast<std::uint64_t>(v->asInt(0, 1L << 62));
  if (auto v = root.find("integrator")) {
    v->requireKnownKeys({"kind", "accuracy", "dynamics"});
    if (auto k = v->find("kind"))
      s.integrator = k->asEnum({"rk-merson", "rk3", "rk-feldberg", "verlet", "semi-explicit-euler2", "heun",
                                "midpoint", "arkode-heun"});
    v->read("accuracy", s.accuracy, 1e-12, 0.1);
    if (auto d = v->find("dynamics")) {
      s.dynamics = d->asEnum({"recursive", "simbody"});
      if (s.dynamics == "recursive" && s.integrator != "heun" && s.integrator != "midpoint")
        d->fail(fmt::format("recursive integrates with heun or midpoint only, not {}: expected simbody", s.integrator));
    }
  }
  root.read("max_evaluations_per_period", s.maxEvaluationsPerPeriod, 1.0, 1e6);
  if (auto v = root.find("subject")) readSubject(*v, s);
  if (auto v = root.find("exo")) {
    v->requireKnownKeys({"preset", "urdf", "tip", "ignore", "joints", "links", "base", "upper_arm_length",
                         "forearm_length", "shoulder_offset"});
    if (v->has("urdf")) {
      for (const char* k : {"preset", "upper_arm_length", "forearm_length"})
        if (v->has(k)) v->at(k).fail("a URDF exo takes its geometry from its file: expected no preset or link lengths");
      if (exoOnly) v->at("urdf").fail("a URDF exo runs worn (mode cosim)");
      readUrdfExo(*v, s);
    } else {
      for (const char* k : {"tip", "ignore", "joints", "links"})
        if (v->has(k)) v->at(k).fail("expected exo.urdf with this key (a preset's joints are built in)");
    }
    if (auto b = v->find("base")) {
      b->requireKnownKeys({"xyz", "rpy"});
      b->read("xyz", s.exoBaseXyz);
      b->read("rpy", s.exoBaseRpy);
      if (s.exoBaseXyz.norm() > 1.0) b->at("xyz").fail("expected |xyz| <= 1 m");
    }
    if (auto p = v->find("preset")) {
      if (p->asEnum({"anatomical", "seed-dh"}) == "seed-dh") {
        // seed-dh has no elbow axis and cannot be worn (docs/architecture.md correction 2).
        if (!exoOnly) p->fail("seed-dh cannot be worn: expected anatomical, or mode: exo_only");
        s.exoPreset = KinematicPreset::kSeedDh;
      }
    }
    const bool seed = s.exoPreset == KinematicPreset::kSeedDh;
    for (const char* k : {"upper_arm_length", "forearm_length"})
      if (auto p = v->find(k); p && seed) p->fail("expected no link lengths for the seed-dh preset (fixed DH lengths)");
    if (auto p = v->find("upper_arm_length")) s.exoUpperArmLength = p->asDouble(0.15, 0.45, "m");
    if (auto p = v->find("forearm_length")) s.exoForearmLength = p->asDouble(0.15, 0.40, "m");
    v->read("shoulder_offset", s.exoShoulderOffset);
    if (s.exoShoulderOffset.norm() > 0.05) v->at("shoulder_offset").fail("expected |offset| <= 0.05 m");
  }
  if (auto v = root.find("cuffs")) {
    if (exoOnly) v->fail("expected no cuffs in mode exo_only (no human is worn)");
    readCuffs(*v, s.straps);
  }
  if (auto v = root.find("cuff_placement")) {
    if (exoOnly) v->fail("expected no cuff_placement in mode exo_only (no human is worn)");
    v->requireKnownKeys({"upper_arm", "forearm", "upper_arm_fraction", "forearm_fraction", "spread"});
    if (auto x = v->find("upper_arm")) s.upperArmCuffDistance = x->asDouble(0.04, 0.4, "m");
    if (auto x = v->find("forearm")) s.forearmCuffDistance = x->asDouble(0.04, 0.4, "m");
    v->read("upper_arm_fraction", s.upperArmCuffFraction, 0.1, 0.9);
    v->read("forearm_fraction", s.forearmCuffFraction, 0.1, 0.9);
    v->read("spread", s.cuffPlacementSpread, 0.0, 0.05, "m");
  }
  if (auto v = root.find("comfort")) {
    if (exoOnly) v->fail("expected no comfort thresholds in mode exo_only (no cuffs)");
    v->requireKnownKeys({"pressure_discomfort", "pressure_pain", "shear_discomfort", "shear_pain"});
    v->read("pressure_discomfort", s.comfort.pressureDiscomfort, 1.0, 1e6, "Pa");
    v->read("pressure_pain", s.comfort.pressurePain, 1.0, 1e6, "Pa");
    v->read("shear_discomfort", s.comfort.shearDiscomfort, 1.0, 1e6, "Pa");
    v->read("shear_pain", s.comfort.shearPain, 1.0, 1e6, "Pa");
  }
  if (auto v = root.find("sensors")) readSensors(*v, s.sensors);
  if (auto v = root.find("nominal_model_errors")) readNominalErrors(*v, s.nominalErrors, s.exoUrdfParams ? s.exoUrdfParams->numJoints() : kNumJoints,
                      s.exoUrdfParams.has_value());
  if (auto v = root.find("initial_state")) {
    v->requireKnownKeys({"neutral", "q_offset", "qdot", "initial_velocity_scale"});
    v->read("neutral", s.neutral);
    v->read("q_offset", s.qOffset);
    v->read("qdot", s.qdot);
    v->read("initial_velocity_scale", s.initialVelocityScale, 0.0, 1.0);
    for (int i = 0; i < kNumJoints; ++i)
      if (std::abs(s.qdot[i]) > 10.0) v->at("qdot").fail("expected |q'_i| <= 10 rad/s");
  }
  if (auto v = root.find("human")) {
    if (exoOnly) v->fail("expected no human settings in mode exo_only (no human)");
    v->requireKnownKeys({"deviation_limit", "command_period", "cocontraction", "motor_noise", "tendon"});
    v->read("deviation_limit", s.humanDeviationLimit, 0.01, 3.2, "rad");
    v->read("command_period", s.humanCommandPeriod, 1e-4, 0.1, "s");
    const double every = s.humanCommandPeriod / s.controlPeriod;
    if (std::abs(every - std::round(every)) > 1e-9 * every || std::round(every) < 1)
      v->at("command_period").fail(fmt::format("expected a whole multiple of control_period ({} s)", s.controlPeriod));
    if (auto c = v->find("cocontraction")) {
      const std::string txt = c->asString();
      char* end = nullptr;
      const double x = std::strtod(txt.c_str(), &end);
      if (!txt.empty() && *end == '\0') {
        if (!(x >= 0 && x <= 1)) c->fail(fmt::format("expected a co-contraction level in [0, 1], got {}", txt));
      } else {
        // An expression in t: its values over the run (every 1 ms) must stay in [0, 1].
        std::unique_ptr<TimeFunction> f;
        try {
          f = std::make_unique<TimeFunction>(txt);
        } catch (const Error& err) {
          c->fail(fmt::format("expected a level in [0, 1] or an expression in t: {}", err.what()));
        }
        for (long k = 0; k <= std::lround(s.duration / 1e-3); ++k) {
          const double y = (*f)(static_cast<double>(k) * 1e-3);
          if (!(y >= 0 && y <= 1))
            c->fail(fmt::format("expected a co-contraction level in [0, 1], got {} at t = {} s", y,
                                static_cast<double>(k) * 1e-3));
        }
      }
      s.humanCocontraction = txt;
    }
    if (v->find("motor_noise")) {
      double k = 0;
      v->read("motor_noise", k, 0.0, 1.0);
      s.humanMotorNoise = k;
    }
    if (auto t = v->find("tendon"))
      s.humanTendon = t->asEnum({"rigid", "compliant"}) == "rigid" ? human::TendonModel::kRigid
                                                                   : human::TendonModel::kCompliant;
  }
  if (auto v = root.find("task")) {
    v->requireSequence();
    if (exoOnly && v->size() > 0) v->fail("expected no task in mode exo_only (no human)");
    for (std::size_t i = 0; i < v->size(); ++i) s.task.push_back(readSegment(v->at(i)));
  }
  if (auto v = root.find("disturbances")) {
    v->requireSequence();
    for (std::size_t i = 0; i < v->size(); ++i) {
      s.disturbances.push_back(readDisturbance(v->at(i)));
      if (exoOnly && s.disturbances.back().body.rfind("exo_", 0) != 0)
        v->at(i).at("body").fail("expected an exo body (exo_end_effector, exo_handle, exo_link0..4) in mode exo_only");
    }
  }
  if (auto v = root.find("controllers")) {
    v->requireSequence();
    for (std::size_t i = 0; i < v->size(); ++i) {
      ControllerSpec c = readControllerSpec(v->at(i), s.exoUrdfParams ? s.exoUrdfParams->numJoints() : kNumJoints);
      for (const auto& other : s.controllers)
        if (other.name == c.name) v->at(i).fail(fmt::format("controller '{}' listed twice", c.name));
      s.controllers.push_back(std::move(c));
    }
  }
  if (auto v = root.find("paper_table")) {
    v->requireKnownKeys({"name", "rows"});
    v->read("name", s.paperTableName);
    const YamlView rows = v->at("rows");
    for (const std::string& key : rows.keys()) {
      const YamlView r = rows.at(key);
      try {
        control::findControllerInfo(key);
      } catch (const Error& e) {
        r.fail(e.what());
      }
      s.paperTable[key] = readPaperRow(r);
    }
  }
  if (s.controllers.empty())
    for (const char* n : {"none", "gravity", "smc", "itsmc", "passivity", "aitsmc"})
      s.controllers.push_back(ControllerSpec{n, {}, {}, {}});
  if (auto v = root.find("faults")) {
    v->requireSequence();
    for (std::size_t i = 0; i < v->size(); ++i) s.faults.push_back(readFault(v->at(i), s));
  }
  if (auto v = root.find("output")) readOutput(*v, s);
  return s;
}

/// `--set` keys as YamlView prints paths: "task.0.hold" -> "task[0].hold".
struct Override {
  std::string text;                     ///< KEY=VALUE as given
  std::string path;                     ///< canonical key path
  std::vector<std::string> parts;       ///< path components ("[0]" for list entries)
};

Override parseOverride(const std::string& text) {
  Override o{text, {}, {}};
  const auto eq = text.find('=');
  EXO_THROW_UNLESS(eq != std::string::npos && eq > 0, "--set {}: expected KEY=VALUE", text);
  std::string key = text.substr(0, eq), part;
  auto flush = [&] {
    if (part.empty()) EXO_THROW("--set {}: empty component in key '{}'", text, key);
    const bool index = std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; });
    o.parts.push_back(index ? "[" + part + "]" : part);
    part.clear();
  };
  for (char c : key) {
    if (c == '.' || c == '[') {
      if (!part.empty() || c == '.') flush();
    } else if (c == ']') {
      flush();
    } else {
      part += c;
    }
  }
  if (!part.empty()) flush();
  for (const auto& p : o.parts) o.path += (p[0] == '[' || o.path.empty()) ? p : "." + p;
  return o;
}

void applyOverride(YAML::Node& root, const Override& o) {
  const std::string value = o.text.substr(o.text.find('=') + 1);
  YAML::Node v;
  try {
    v = loadYamlStrictly(value, "value");  // the same strict YAML as the files (issue 17)
  } catch (const Error& e) {
    // "value:LINE:COL: MESSAGE" -> "MESSAGE (column COL)"
    const std::string m = e.what();
    const auto c1 = m.find(':'), c2 = m.find(':', c1 + 1), c3 = m.find(": ", c2 + 1);
    std::string msg = m, col;
    if (c1 != std::string::npos && c2 != std::string::npos && c3 != std::string::npos) {
      col = m.substr(c2 + 1, c3 - c2 - 1);
      msg = m.substr(c3 + 2);
    }
    if (msg.rfind("YAML syntax error: ", 0) == 0) msg = msg.substr(19);
    EXO_THROW("--set {}: YAML syntax error in the value: {}{}", o.text, msg, col.empty() ? "" : " (column " + col + ")");
  }
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur = root;
  std::string at;
  for (std::size_t i = 0; i < o.parts.size(); ++i) {
    const std::string& p = o.parts[i];
    const bool last = i + 1 == o.parts.size();
    if (p[0] == '[') {
      const auto idx = std::strtoul(p.c_str() + 1, nullptr, 10);
      EXO_THROW_UNLESS(cur.IsSequence() && idx < cur.size(),
                       "--set {}: key '{}' is not a list with an entry {}", o.text, at, idx);
      if (last) cur[idx] = v;
      else cur.reset(cur[idx]);
    } else {
      EXO_THROW_UNLESS(cur.IsMap() || cur.IsNull(), "--set {}: key '{}' is not a map", o.text, at);
      if (last) {
        cur[p] = v;
      } else {
        if (!cur[p] || cur[p].IsNull()) cur[p] = YAML::Node(YAML::NodeType::Map);
        cur.reset(cur[p]);
      }
    }
    at += (p[0] == '[' || at.empty()) ? p : "." + p;
  }
}

/// Reads the document with the overrides applied; an error at (or below) an overridden key is
/// reported against `--set KEY=VALUE`, not the file.
Scenario readWithOverrides(YAML::Node doc, const std::string& source, const std::vector<std::string>& overrides) {
  std::vector<Override> os;
  for (const auto& text : overrides) os.push_back(parseOverride(text));
  for (const auto& o : os) applyOverride(doc, o);
  try {
    return readScenario(YamlView(doc, source, ""));
  } catch (const Error& e) {
    const std::string msg = e.what();
    const auto k = msg.find(": key '");
    if (k == std::string::npos || msg.rfind(source, 0) != 0) throw;
    const auto kEnd = msg.find("': ", k + 7);
    if (kEnd == std::string::npos) throw;
    const std::string path = msg.substr(k + 7, kEnd - k - 7);
    auto below = [](const std::string& a, const std::string& b) {  // a is b or inside it
      return a == b || a.rfind(b + ".", 0) == 0 || a.rfind(b + "[", 0) == 0;
    };
    // A node without a line was created by an override (a map on its path).
    const bool created = k == source.size();
    for (auto o = os.rbegin(); o != os.rend(); ++o)  // the last override of a key wins
      if (below(path, o->path) || (created && below(o->path, path)))
        throw Error(fmt::format("--set {}{}", o->text, msg.substr(k)));
    throw;
  }
}

/// A YAML tree as JSON: quoted scalars stay strings; plain ones become booleans or numbers when
/// they read as such.
nlohmann::json yamlToJson(const YAML::Node& n) {
  using nlohmann::json;
  if (n.IsMap()) {
    json j = json::object();
    for (const auto& kv : n) j[kv.first.as<std::string>()] = yamlToJson(kv.second);
    return j;
  }
  if (n.IsSequence()) {
    json j = json::array();
    for (const auto& x : n) j.push_back(yamlToJson(x));
    return j;
  }
  if (!n.IsScalar()) return nullptr;
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return s;
  if (s == "true") return true;
  if (s == "false") return false;
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (!s.empty() && end == s.c_str() + s.size()) return d;
  return s;
}

/// Scenario text must be UTF-8: names and expressions end up in JSON (found by the loader's
/// fuzz target; YamlView::asString checks the parsed strings too, since escapes can make bytes).
void requireUtf8(const std::string& text, const std::string& source) {
  const std::size_t bad = findInvalidUtf8(text);
  if (bad == std::string::npos) return;
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(bad), '\n');
  EXO_THROW("{}:{}: not valid UTF-8 (byte {} of the text)", source, line, bad + 1);
}

}  // namespace

Scenario loadScenario(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  EXO_THROW_UNLESS(std::filesystem::exists(path), "{}: file not found", path.string());
  return loadScenarioString(readYamlFile(path), path.string(), overrides);
}

Scenario loadScenarioString(const std::string& text, const std::string& sourceName,
                            const std::vector<std::string>& overrides) {
  requireUtf8(text, sourceName);
  for (const auto& o : overrides) requireUtf8(o, "--set " + o.substr(0, o.find('=')));
  return readWithOverrides(YamlView::loadString(text, sourceName).node(), sourceName, overrides);
}

InitialState resolveInitialState(const Scenario& s) {
  // Ranges do not depend on lengths. The posture is the human's: with a URDF exo (whose posture is
  // solved from it) it is clipped into the anatomical exo's ranges, the human's usable workspace.
  const ExoParams exo =
      makeExoParams(s.exoPreset == KinematicPreset::kUrdf ? KinematicPreset::kAnatomical : s.exoPreset);
  InitialState out;
  const Vector5 q = s.neutral + s.qOffset;
  for (int i = 0; i < kNumJoints; ++i) {
    const JointRange& r = exo.limits[static_cast<std::size_t>(i)];
    out.q[i] = std::clamp(q[i], r.lower, r.upper);
    out.clipped[static_cast<std::size_t>(i)] = out.q[i] != q[i];
  }
  out.qdot = s.initialVelocityScale * s.qdot;
  return out;
}

human::HumanParams resolveSubject(const Scenario& s) {
  return s.subjectParams ? *s.subjectParams : human::makeSubject(s.subject);
}

Scenario withSubject(Scenario s, const human::HumanParams& p) {
  s.subjectParams = p;
  s.subject = p.name;
  return s;
}

CuffPlacement resolveCuffPlacement(const Scenario& s) {
  CuffPlacement out;
  if (s.mode == RunMode::kExoOnly) return out;
  const human::HumanParams subject = resolveSubject(s);
  const double Lu = s.exoUpperArmLength.value_or(subject.upper_arm.length);
  const double Lf = s.exoForearmLength.value_or(subject.forearm.length);
  Rng rng = makeRng(fnv1a64(subject.name), 0xC0FF);  // the subject's donning, not the run's seed
  const double shiftU = sampleUniform(rng, -s.cuffPlacementSpread, s.cuffPlacementSpread);
  const double shiftF = sampleUniform(rng, -s.cuffPlacementSpread, s.cuffPlacementSpread);
  out.upperArm = s.upperArmCuffDistance.value_or(
      std::clamp(s.upperArmCuffFraction * subject.upper_arm.length + shiftU, 0.04, Lu - 0.02));
  out.forearm = s.forearmCuffDistance.value_or(
      std::clamp(s.forearmCuffFraction * subject.forearm.length + shiftF, 0.04, Lf - 0.02));
  return out;
}

namespace {

/// Each mounted cuff's frame: its exo_link frame composed with its pose, named after the cuff.
void mountCuffs(const Scenario& s, ExoParams& p) {
  if (s.mode != RunMode::kCoSimulation) return;
  for (const coupling::StrapParams& st : s.straps) {
    if (st.exoLink.empty()) continue;
    const int f = p.findFrame(st.exoLink);
    if (f < 0) {
      std::string names;
      for (const ExoFrameSpec& x : p.frames) names += (names.empty() ? "" : ", ") + x.name;
      EXO_THROW("cuffs.{}.exo_link: the exo has no link or frame '{}' (its frames: {})", st.name, st.exoLink, names);
    }
    const ExoFrameSpec on = p.frames[static_cast<std::size_t>(f)];
    const Matrix3 R = rotationFromRpy(st.mountRpy);
    ExoFrameSpec mount{st.name, on.link, on.p_L + on.R_LF * st.mountXyz, on.R_LF * R};
    const int existing = p.findFrame(st.name);
    if (existing >= 0) p.frames[static_cast<std::size_t>(existing)] = mount;
    else p.frames.push_back(mount);
  }
}

}  // namespace

ExoParams resolveExoParams(const Scenario& s) {
  if (s.exoPreset == KinematicPreset::kSeedDh) return makeExoParams(KinematicPreset::kSeedDh);
  if (s.exoPreset == KinematicPreset::kUrdf) {
    EXO_DEMAND(s.exoUrdfParams.has_value(), "a URDF exo's parameters are read with the scenario");
    ExoParams p = *s.exoUrdfParams;
    mountCuffs(s, p);
    return p;
  }
  const human::HumanParams subject = resolveSubject(s);
  ExoParams p = makeExoParams(KinematicPreset::kAnatomical, s.exoUpperArmLength.value_or(subject.upper_arm.length),
                              s.exoForearmLength.value_or(subject.forearm.length));
  if (s.mode == RunMode::kCoSimulation) {
    const CuffPlacement c = resolveCuffPlacement(s);
    p.upperArmCuffDistance = c.upperArm;
    p.forearmCuffDistance = c.forearm;
    applyDefaultGeometry(p);
    mountCuffs(s, p);
  }
  return p;
}

ExoParams resolveNominalParams(const Scenario& s, const ExoParams& plant) {
  return perturbParams(plant, s.nominalErrors);
}

ControllerSpec findControllerSpec(const Scenario& s, const std::string& name) {
  for (const auto& c : s.controllers)
    if (c.name == name) return c;
  control::findControllerInfo(name);  // unknown names fail with the list
  return ControllerSpec{name, {}, {}, {}};
}

namespace {

template <class V>
std::vector<double> vec(const V& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = v[i];
  return out;
}

/// Registry parameter values as the loader reads them: one number, or one per exo joint.
nlohmann::json paramsJson(const control::ParamValues& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : p) j[k] = v.size() == 1 ? nlohmann::json(v[0]) : nlohmann::json(v);
  return j;
}

}  // namespace

nlohmann::json faultsJson(const std::vector<coupling::FaultSpec>& faults) {
  using nlohmann::json;
  json out = json::array();
  for (const coupling::FaultSpec& f : faults) {
    json e = {{"kind", coupling::toString(f.kind)}, {"at", f.at}};
    if (std::isfinite(f.duration)) e["duration"] = f.duration;  // absent: to the end of the run
    if (!f.target.empty())
      e["target"] = f.target.size() == 1 && coupling::faultClass(f.kind) != coupling::FaultClass::kHuman
                        ? json(f.target.front()) : json(f.target);
    for (const std::string& k : coupling::faultKeys(f.kind)) {
      if (k == "magnitude") e[k] = f.magnitude;
      else if (k == "factor") e[k] = f.factor;
      else if (k == "resolution") e[k] = f.resolution;
      else if (k == "ramp") e[k] = f.ramp;
      else if (k == "direction") e[k] = {f.direction[0], f.direction[1], f.direction[2]};
    }
    out.push_back(e);
  }
  return out;
}

nlohmann::json toJson(const Scenario& s) {
  using nlohmann::json;
  const bool exoOnly = s.mode == RunMode::kExoOnly;
  json j;
  j["name"] = s.name;
  j["description"] = s.description;
  j["mode"] = exoOnly ? "exo_only" : "cosim";
  j["duration"] = s.duration;
  j["control_period"] = s.controlPeriod;
  j["policy_period"] = s.policyPeriod;
  j["seed"] = s.seed;
  j["integrator"] = {{"kind", s.integrator}, {"accuracy", s.accuracy}};
  if (!s.dynamics.empty()) j["integrator"]["dynamics"] = s.dynamics;
  j["max_evaluations_per_period"] = s.maxEvaluationsPerPeriod;
  // The subject in full (not only its preset name), so that the resolved scenario stands alone.
  j["subject"] = {{"source", s.subject},
                  {"params", yamlToJson(YAML::Load(human::toYaml(resolveSubject(s))))}};
  json exo = {{"shoulder_offset", vec(s.exoShoulderOffset)}};
  if (!s.exoBaseXyz.isZero(0) || !s.exoBaseRpy.isZero(0)) exo["base"] = {{"xyz", vec(s.exoBaseXyz)}, {"rpy", vec(s.exoBaseRpy)}};
  if (s.exoUrdf) {
    // The file and every joint's and link's resolved data, so the document stands alone.
    const ExoParams& p = *s.exoUrdfParams;
    exo["urdf"] = std::filesystem::absolute(s.exoUrdf->file).lexically_normal().string();
    if (s.exoUrdf->chain.tip) exo["tip"] = *s.exoUrdf->chain.tip;
    if (!s.exoUrdf->chain.ignore.empty()) exo["ignore"] = s.exoUrdf->chain.ignore;
    json joints = json::object(), links = json::object();
    const ExoChainDescription chain = readUrdfChain(s.exoUrdf->file, s.exoUrdf->chain);
    for (int i = 0; i < p.numJoints(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const ActuatorParams& a = p.actuators[ui];
      json jo = {{"range", {p.limits[ui].lower, p.limits[ui].upper}}, {"viscous", a.viscous}, {"coulomb", a.coulomb},
                 {"coulomb_velocity", a.coulombVelocity}};
      if (p.isPassive(i)) {
        const PassiveJointParams& q = p.passive[ui];
        jo["passive"] = {{"stiffness", q.stiffness}, {"damping", q.damping}, {"friction", q.friction}, {"rest", q.rest}};
      } else {
        jo.update({{"gear_ratio", a.gearRatio}, {"rotor_inertia", a.rotorInertia}, {"bandwidth_hz", a.bandwidthHz},
                   {"delay", a.delay}, {"torque_limit", a.torqueLimit}});
      }
      joints[p.jointNames[ui]] = jo;
      const LinkInertia& L = p.links[ui];
      const Matrix3& I = L.inertiaCom;
      links[chain.links[ui].name] = {{"mass", L.mass}, {"com", vec(L.com)},
                                     {"inertia", {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)}}};
    }
    exo["joints"] = joints;
    exo["links"] = links;
  } else {
    exo["preset"] = toString(s.exoPreset);
  }
  if (s.exoUpperArmLength) exo["upper_arm_length"] = *s.exoUpperArmLength;  // else the subject's
  if (s.exoForearmLength) exo["forearm_length"] = *s.exoForearmLength;
  j["exo"] = exo;
  if (!exoOnly) {
    json cuffs = json::object();
    for (const auto& st : s.straps)
      cuffs[st.name] = {{"stiffness", vec(st.stiffness)},
                        {"damping", vec(st.damping)},
                        {"rotational_stiffness", vec(st.rotationalStiffness)},
                        {"rotational_damping", st.rotationalDamping},
                        {"model", st.model == coupling::StrapModel::kLinear ? "linear" : "exponential"},
                        {"exponential_scale", st.exponentialScale},
                        {"free_play", st.freePlay},
                        {"contact_width", st.contactWidth},
                        {"contact_diameter", st.contactDiameter}};
    for (const auto& st : s.straps) {
      json& c = cuffs[st.name];
      if (!st.exoLink.empty()) c.update({{"exo_link", st.exoLink}, {"pose", {{"xyz", vec(st.mountXyz)}, {"rpy", vec(st.mountRpy)}}}});
      if (st.segmentDistance) c.update({{"segment", st.humanSegment}, {"distance", *st.segmentDistance}});
    }
    for (const auto& d : coupling::defaultStraps())  // a removed default cuff stays removed
      if (!cuffs.contains(d.name)) cuffs[d.name] = "none";
    j["cuffs"] = cuffs;
  }
  if (!exoOnly) {
    json placement = {{"upper_arm_fraction", s.upperArmCuffFraction}, {"forearm_fraction", s.forearmCuffFraction},
                      {"spread", s.cuffPlacementSpread}};
    if (s.upperArmCuffDistance) placement["upper_arm"] = *s.upperArmCuffDistance;
    if (s.forearmCuffDistance) placement["forearm"] = *s.forearmCuffDistance;
    j["cuff_placement"] = placement;
    j["comfort"] = {{"pressure_discomfort", s.comfort.pressureDiscomfort}, {"pressure_pain", s.comfort.pressurePain},
                    {"shear_discomfort", s.comfort.shearDiscomfort}, {"shear_pain", s.comfort.shearPain}};
  }
  // Numbers only (never a preset name), so summary.json states what ran.
  const auto& lc = s.sensors.loadCell;
  j["sensors"] = {{"encoder", {{"resolution", s.sensors.encoder.resolution},
                               {"velocity_cutoff", s.sensors.encoder.velocityCutoffHz},
                               {"delay", s.sensors.encoder.delay}}},
                  {"load_cell", {{"force_noise", lc.forceNoiseSd}, {"torque_noise", lc.torqueNoiseSd},
                                 {"bias", vec(lc.bias)}, {"bias_force_sd", lc.biasForceSd},
                                 {"bias_torque_sd", lc.biasTorqueSd}, {"force_drift", lc.forceDrift},
                                 {"torque_drift", lc.torqueDrift}, {"bandwidth", lc.bandwidthHz},
                                 {"delay", lc.delay}}}};
  const NominalModelErrors& ne = s.nominalErrors;
  j["nominal_model_errors"] = {{"mass", ne.massError}, {"com", ne.comError}, {"friction", ne.frictionError},
                               {"armature", ne.armatureError}, {"upper_arm_length", ne.upperArmLengthError},
                               {"forearm_length", ne.forearmLengthError}, {"joint_offset", vec(ne.jointOffset)}};
  j["initial_state"] = {{"neutral", vec(s.neutral)}, {"q_offset", vec(s.qOffset)},
                        {"qdot", vec(s.qdot)}, {"initial_velocity_scale", s.initialVelocityScale}};
  json task = json::array();
  for (const auto& t : s.task) {
    if (t.kind == TaskSegment::Kind::kHold) task.push_back({{"hold", t.duration}});
    else if (t.kind == TaskSegment::Kind::kReach)
      task.push_back({{"reach", {{"target", vec(t.target)}, {"duration", t.duration}}}});
    else if (t.kind == TaskSegment::Kind::kRecorded) {
      // Inline, so that the resolved scenario stands alone (and runs bit-identically).
      json r = {{"time", t.recorded->time}};
      for (int j = 0; j < kNumJoints; ++j) {
        if (!t.recorded->driven[static_cast<std::size_t>(j)]) continue;
        std::vector<double> a;
        for (const Vector5& q : t.recorded->q) a.push_back(q[j]);
        r[kJointNames[static_cast<std::size_t>(j)]] = a;
      }
      task.push_back({{"recorded", r}});
    } else
      task.push_back({{"sinusoid", {{"joint", kJointNames[static_cast<std::size_t>(t.joint)]},
                                    {"amplitude", t.amplitude}, {"frequency", t.frequency},
                                    {"duration", t.duration}}}});
  }
  if (!exoOnly) {
    j["human"] = {{"deviation_limit", s.humanDeviationLimit}, {"command_period", s.humanCommandPeriod}};
    if (s.humanCocontraction) j["human"]["cocontraction"] = *s.humanCocontraction;
    if (s.humanMotorNoise) j["human"]["motor_noise"] = *s.humanMotorNoise;
    if (s.humanTendon) j["human"]["tendon"] = human::toString(*s.humanTendon);
  }
  j["task"] = task;  // empty: hold q(0) for the whole run
  json dist = json::array();
  for (const auto& d : s.disturbances)
    dist.push_back({{"body", d.body}, {"point", vec(d.point)}, {"frame", "ground"},
                    {"force", std::vector<std::string>(d.force.begin(), d.force.end())}});
  j["disturbances"] = dist;
  json ctrl = json::array();
  for (const auto& c : s.controllers) {
    json cj = {{"name", c.name}, {"params", paramsJson(c.params)}, {"safety", paramsJson(c.safety)}};
    if (!c.policy.empty()) cj["policy"] = c.policy;
    ctrl.push_back(cj);
  }
  j["controllers"] = ctrl;
  if (!s.faults.empty()) j["faults"] = faultsJson(s.faults);
  // Only when set, so that a scenario without it reads as before (summary.json unchanged).
  if (s.outputPeriod > 0 || !s.outputColumns.empty() || s.outputFormat != "csv" || s.outputCompression != 1) {
    j["output"] = json::object();
    if (s.outputPeriod > 0) j["output"]["period"] = s.outputPeriod;
    if (!s.outputColumns.empty()) j["output"]["columns"] = s.outputColumns;
    if (s.outputFormat != "csv") j["output"]["format"] = s.outputFormat;
    if (s.outputCompression != 1) j["output"]["compression"] = s.outputCompression;
  }
  if (!s.paperTable.empty()) {
    json rows = json::object();
    for (const auto& [k, r] : s.paperTable)
      rows[k] = {{"label", r.label}, {"ISE", r.ise}, {"ITSE", r.itse}, {"CE", r.ce}, {"ACM", r.acm}};
    j["paper_table"] = {{"name", s.paperTableName}, {"rows", rows}};
  }
  return j;
}

nlohmann::json resolvedJson(const Scenario& s) {
  using nlohmann::json;
  const InitialState init = resolveInitialState(s);
  json clipped = json::array();
  for (int i = 0; i < kNumJoints; ++i)
    if (init.clipped[static_cast<std::size_t>(i)]) clipped.push_back(kJointNames[static_cast<std::size_t>(i)]);
  json j = {{"file", s.file}, {"q0", vec(init.q)}, {"qdot0", vec(init.qdot)}, {"clipped_joints", clipped}};
  if (s.mode == RunMode::kCoSimulation) {
    const ExoParams exo = resolveExoParams(s);
    if (exo.preset == KinematicPreset::kUrdf) {
      j["exo_urdf"] = exo.source;
      j["exo_joints"] = exo.jointNames;
    } else {
      j["exo_upper_arm_length"] = exo.upperArmLength;
      j["exo_forearm_length"] = exo.forearmLength;
      j["cuff_distances"] = {{"upper_arm", exo.upperArmCuffDistance}, {"forearm", exo.forearmCuffDistance}};
    }
    const human::HumanParams h = resolveSubject(s);
    j["subject"] = {{"name", h.name}, {"sex", human::toString(h.sex)}, {"body_mass", h.body_mass},
                    {"height", h.height}, {"strength_factor", h.strength_factor},
                    {"spastic", h.reflex.enabled}};
  }
  return j;
}

const std::vector<std::string>& outputColumnGroups() {
  static const std::vector<std::string> groups = {
      "exo_q",  "human_q", "intended_q", "u_command", "u_applied", "tau_int_true", "tau_int_measured", "cuff_f",
      "cuff_fG", "cuff_vG", "activation_sq_sum", "torque_activation_sq_sum", "reserve_sq_sum", "cuff_pressure",
      "cuff_shear", "cuff_null_space_force"};
  return groups;
}

}  // namespace exo::scenarios
