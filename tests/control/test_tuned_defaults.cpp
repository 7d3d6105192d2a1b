// The registry's defaults of the tuned baselines are the data files control/tuned/<name>.json
// (issue 15 item 4): each file is read here on its own (not through the registry's embedded copy)
// and compared with the registry's table defaults, its tuning record, and the parameter structs'
// compiled defaults, which mirror the files so that code building a struct directly agrees.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "control/passivity.h"
#include "control/registry.h"
#include "control/sliding_mode.h"

namespace exo::control {
namespace {

nlohmann::json readTuned(const std::string& name) {
  std::ifstream in(std::string(EXOZERO_SOURCE_DIR) + "/control/tuned/" + name + ".json");
  EXPECT_TRUE(in.good()) << name;
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

std::vector<double> expanded(const nlohmann::json& v, std::size_t size) {
  if (v.is_number()) return std::vector<double>(size, v.get<double>());
  return v.get<std::vector<double>>();
}

std::vector<double> defaultOf(const ControllerInfo& info, const std::string& key) {
  for (const auto& f : info.fields)
    if (f.key == key) return f.defaults;
  ADD_FAILURE() << info.name << " has no field " << key;
  return {};
}

TEST(TunedDefaults, RegistryDefaultsAndRecordsAreTheDataFiles) {
  for (const std::string name : {"smc", "itsmc", "aitsmc", "passivity"}) {
    const nlohmann::json j = readTuned(name);
    const ControllerInfo& info = findControllerInfo(name);
    EXPECT_EQ(j.at("controller"), name);
    ASSERT_FALSE(j.at("params").empty()) << name;
    for (const auto& [key, value] : j.at("params").items()) {
      const std::vector<double> d = defaultOf(info, key);
      EXPECT_EQ(expanded(value, d.size()), d) << name << "." << key;  // exact: the same decimal text
    }
    const nlohmann::json& t = j.at("tuning");
    EXPECT_EQ(info.tuning.method, t.at("method").get<std::string>()) << name;
    EXPECT_EQ(info.tuning.evaluations, t.at("evaluations").get<int>()) << name;
    EXPECT_EQ(info.tuning.subjects, t.at("subjects").get<int>()) << name;
    EXPECT_EQ(info.tuning.scenarios, t.at("scenarios").get<int>()) << name;
    EXPECT_EQ(info.tuning.duration, t.at("duration").get<double>()) << name;
    EXPECT_EQ(info.tuning.conditions, t.at("conditions").get<std::string>()) << name;
    EXPECT_EQ(info.tuning.objective, t.at("objective").get<std::string>()) << name;
    EXPECT_EQ(nlohmann::json::parse(info.tuning.record), t) << name;
    EXPECT_EQ(t.at("subject_list").size(), static_cast<std::size_t>(t.at("subjects").get<int>())) << name;
    EXPECT_EQ(t.at("scenario_files").size(), static_cast<std::size_t>(t.at("scenarios").get<int>())) << name;
    for (const char* key : {"date", "commit", "command", "seed"}) EXPECT_TRUE(t.contains(key)) << name << " " << key;
  }
  // Controllers without parameters to tune have no file and say so.
  EXPECT_EQ(findControllerInfo("none").tuning.evaluations, 0);
  EXPECT_TRUE(findControllerInfo("gravity").tuning.record.empty());
}

TEST(TunedDefaults, ParameterStructDefaultsMirrorTheDataFiles) {
  // Code that builds SmcParams{} etc. directly must get the same values as the registry.
  const auto check = [](const std::string& name, const auto& table) {
    const ControllerInfo& info = findControllerInfo(name);
    for (const auto& f : table) EXPECT_EQ(f.spec.defaults, defaultOf(info, f.spec.key)) << name << "." << f.spec.key;
  };
  check("smc", SmcParams::table());
  check("itsmc", ItsmcParams::table());
  check("passivity", PassivityParams::table());
  // aitsmc's fixed gains may be tuned apart from itsmc's; today they are the same numbers.
  check("aitsmc", ItsmcParams::table());
}

TEST(TunedDefaults, TorqueProfileTunesAreValidParameterSetsShapedByTheTorqueLimits) {
  // control/tuned/torque_profile/{smc,itsmc}.json (docs/controllers.md "Tuned baselines"): complete records of
  // a 200-evaluation tune whose per-joint K1, K2, s0 and phi are proportional to each joint's
  // torque limit (from the exo's own actuators, not the file), and that build a controller.
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  for (const std::string name : {"smc", "itsmc"}) {
    const nlohmann::json j = readTuned("torque_profile/" + name);
    EXPECT_EQ(j.at("controller"), name);
    EXPECT_EQ(j.at("tuning").at("evaluations").get<int>(), 200) << name;
    EXPECT_TRUE(j.at("tuning").contains("start_profile")) << name;
    ParamValues values;
    int shaped = 0;
    for (const auto& [key, value] : j.at("params").items()) {
      values[key] = expanded(value, value.is_array() ? value.size() : 1);
      if (key == "k3" || values[key].size() != 5) continue;
      ++shaped;
      for (int i = 0; i < 5; ++i)
        EXPECT_NEAR(values[key][i] / values[key][0],
                    exo.actuators[static_cast<std::size_t>(i)].torqueLimit / exo.actuators[0].torqueLimit, 1e-12)
            << name << "." << key << "[" << i << "]";
    }
    EXPECT_EQ(shaped, name == "smc" ? 2 : 4) << name;
    EXPECT_NO_THROW(buildController(ControllerConfig{name, values, {}}, exo, 0.001, 0.01)) << name;
  }
}

TEST(TunedDefaults, FixedGainsAboveTheirSafetyBoundsAreErrorsNotClampedSilently) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  for (const std::string name : {"itsmc", "aitsmc"}) {
    try {
      buildController(ControllerConfig{name, {{"k3", {3.5}}}, {}}, exo, 0.001, 0.01);
      ADD_FAILURE() << name << ": k3 = 3.5 > k3_max = 3 should be an error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("controller " + name + ": parameter 'k3' = 3.5 exceeds its safety bound k3_max = 3"), std::string::npos)
          << e.what();
    }
    // Raising the bound makes it legal.
    EXPECT_NO_THROW(buildController(ControllerConfig{name, {{"k3", {3.5}}, {"k3_max", {4.0}}}, {}}, exo, 0.001, 0.01));
  }
}

}  // namespace
}  // namespace exo::control
