#include "scenarios/scenario.h"

#include <algorithm>
#include <cmath>

#include "control/registry.h"
#include "core/yaml_reader.h"
#include "coupling/world.h"
#include "exo_model/exo_params.h"
#include "human_model/human_params.h"
#include "scenarios/time_function.h"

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
control::ParamValues readParams(const YamlView& v, const std::vector<control::FieldSpec>& fields) {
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
      values = c.asDoubles(5);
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

ControllerSpec readControllerSpec(const YamlView& v) {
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
    if (auto p = v.find("params")) spec.params = readParams(*p, control::findControllerInfo(spec.name).fields);
    if (auto p = v.find("safety")) spec.safety = readParams(*p, control::safetyFields());
    if (auto p = v.find("policy")) {
      if (spec.name != "aitsmc") p->fail("only aitsmc takes a gain policy");
      spec.policy = p->asString();
      if (spec.policy != "fixed") {
        const std::filesystem::path file = std::filesystem::path(v.file()).parent_path() / spec.policy;
        if (!std::filesystem::exists(file)) p->fail(fmt::format("policy file '{}' does not exist", file.string()));
        spec.policy = file.lexically_normal().string();
      }
    }
  }
  return spec;
}

namespace {

TaskSegment readSegment(const YamlView& v) {
  v.requireKnownKeys({"hold", "reach", "sinusoid"});
  EXO_THROW_UNLESS(v.size() == 1, "{}: a task segment has exactly one of hold, reach, sinusoid",
                   v.where());
  TaskSegment seg;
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
                        "exo_link0", "exo_link1", "exo_link2", "exo_link3", "exo_link4"});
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

Scenario readScenario(const YamlView& root) {
  root.requireKnownKeys({"name", "description", "duration", "control_period", "policy_period",
                         "seed", "integrator", "subject", "exo", "nominal_model_errors",
                         "initial_state", "task", "disturbances", "controllers", "paper_table"});
  Scenario s;
  s.file = root.file();
  s.name = std::filesystem::path(root.file()).stem().string();
  root.read("name", s.name);
  root.read("description", s.description);
  root.read("duration", s.duration, 1e-3, 3600.0, "s");
  root.read("control_period", s.controlPeriod, 1e-5, 0.1, "s");
  root.read("policy_period", s.policyPeriod, 1e-5, 10.0, "s");
  if (s.policyPeriod < s.controlPeriod)
    root.at("policy_period").fail("must be >= control_period");
  if (auto v = root.find("seed")) s.seed = static_cast<std::uint64_t>(v->asInt(0, 1L << 62));
  if (auto v = root.find("integrator")) {
    v->requireKnownKeys({"kind", "accuracy"});
    if (auto k = v->find("kind"))
      s.integrator = k->asEnum({"rk-merson", "rk3", "rk-feldberg", "verlet", "semi-explicit-euler2"});
    v->read("accuracy", s.accuracy, 1e-12, 0.1);
  }
  if (auto v = root.find("subject")) {
    s.subject = v->asString();
    const auto names = human::subjectPresetNames();
    if (std::find(names.begin(), names.end(), s.subject) == names.end())
      v->fail(fmt::format("expected a subject preset ({}), got '{}'", fmt::join(names, ", "), s.subject));
  }
  if (auto v = root.find("exo")) {
    v->requireKnownKeys({"preset", "upper_arm_length", "forearm_length", "shoulder_offset"});
    if (auto p = v->find("preset")) p->asEnum({"anatomical"});  // the co-simulation needs it
    if (auto p = v->find("upper_arm_length")) s.exoUpperArmLength = p->asDouble(0.15, 0.45, "m");
    if (auto p = v->find("forearm_length")) s.exoForearmLength = p->asDouble(0.15, 0.40, "m");
    v->read("shoulder_offset", s.exoShoulderOffset);
    if (s.exoShoulderOffset.norm() > 0.05) v->at("shoulder_offset").fail("expected |offset| <= 0.05 m");
  }
  if (auto v = root.find("nominal_model_errors")) {
    v->requireKnownKeys({"mass", "com"});
    v->read("mass", s.massError, -0.9, 2.0);
    v->read("com", s.comError, -0.9, 2.0);
  }
  if (auto v = root.find("initial_state")) {
    v->requireKnownKeys({"neutral", "q_offset", "qdot", "initial_velocity_scale"});
    v->read("neutral", s.neutral);
    v->read("q_offset", s.qOffset);
    v->read("qdot", s.qdot);
    v->read("initial_velocity_scale", s.initialVelocityScale, 0.0, 1.0);
    for (int i = 0; i < kNumJoints; ++i)
      if (std::abs(s.qdot[i]) > 10.0) v->at("qdot").fail("expected |q'_i| <= 10 rad/s");
  }
  if (auto v = root.find("task")) {
    v->requireSequence();
    for (std::size_t i = 0; i < v->size(); ++i) s.task.push_back(readSegment(v->at(i)));
  }
  if (auto v = root.find("disturbances")) {
    v->requireSequence();
    for (std::size_t i = 0; i < v->size(); ++i) s.disturbances.push_back(readDisturbance(v->at(i)));
  }
  if (auto v = root.find("controllers")) {
    v->requireSequence();
    for (std::size_t i = 0; i < v->size(); ++i) {
      ControllerSpec c = readControllerSpec(v->at(i));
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
  return s;
}

}  // namespace

Scenario loadScenario(const std::filesystem::path& path) {
  return readScenario(YamlView::loadFile(path));
}

Scenario loadScenarioString(const std::string& text, const std::string& sourceName) {
  return readScenario(YamlView::loadString(text, sourceName));
}

InitialState resolveInitialState(const Scenario& s) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);  // ranges do not depend on lengths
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

ControllerSpec findControllerSpec(const Scenario& s, const std::string& name) {
  for (const auto& c : s.controllers)
    if (c.name == name) return c;
  control::findControllerInfo(name);  // unknown names fail with the list
  return ControllerSpec{name, {}, {}, {}};
}

nlohmann::json toJson(const Scenario& s) {
  using nlohmann::json;
  auto vec = [](const auto& v) {
    std::vector<double> out(static_cast<std::size_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = v[i];
    return out;
  };
  const human::HumanParams subject = resolveSubject(s);
  const InitialState init = resolveInitialState(s);
  json j;
  j["file"] = s.file;
  j["name"] = s.name;
  j["description"] = s.description;
  j["duration"] = s.duration;
  j["control_period"] = s.controlPeriod;
  j["policy_period"] = s.policyPeriod;
  j["seed"] = s.seed;
  j["integrator"] = {{"kind", s.integrator}, {"accuracy", s.accuracy}};
  j["subject"] = s.subject;
  j["exo"] = {{"preset", "anatomical"},
              {"upper_arm_length", s.exoUpperArmLength.value_or(subject.upper_arm.length)},
              {"forearm_length", s.exoForearmLength.value_or(subject.forearm.length)},
              {"shoulder_offset", vec(s.exoShoulderOffset)}};
  j["nominal_model_errors"] = {{"mass", s.massError}, {"com", s.comError}};
  json clipped = json::array();
  for (int i = 0; i < kNumJoints; ++i)
    if (init.clipped[static_cast<std::size_t>(i)]) clipped.push_back(kJointNames[static_cast<std::size_t>(i)]);
  j["initial_state"] = {{"neutral", vec(s.neutral)},       {"q_offset", vec(s.qOffset)},
                        {"qdot", vec(s.qdot)},             {"initial_velocity_scale", s.initialVelocityScale},
                        {"q0_resolved", vec(init.q)},      {"qdot0_resolved", vec(init.qdot)},
                        {"clipped_joints", clipped}};
  json task = json::array();
  for (const auto& t : s.task) {
    if (t.kind == TaskSegment::Kind::kHold) task.push_back({{"hold", t.duration}});
    else if (t.kind == TaskSegment::Kind::kReach)
      task.push_back({{"reach", {{"target", vec(t.target)}, {"duration", t.duration}}}});
    else
      task.push_back({{"sinusoid", {{"joint", kJointNames[static_cast<std::size_t>(t.joint)]},
                                    {"amplitude", t.amplitude}, {"frequency", t.frequency},
                                    {"duration", t.duration}}}});
  }
  if (task.empty()) task.push_back({{"hold", s.duration}});
  j["task"] = task;
  json dist = json::array();
  for (const auto& d : s.disturbances)
    dist.push_back({{"body", d.body}, {"point", vec(d.point)}, {"frame", "ground"},
                    {"force", std::vector<std::string>(d.force.begin(), d.force.end())}});
  j["disturbances"] = dist;
  json ctrl = json::array();
  for (const auto& c : s.controllers) {
    json cj = {{"name", c.name}, {"params", c.params}, {"safety", c.safety}};
    if (!c.policy.empty()) cj["policy"] = c.policy;
    ctrl.push_back(cj);
  }
  j["controllers"] = ctrl;
  return j;
}

}  // namespace exo::scenarios
