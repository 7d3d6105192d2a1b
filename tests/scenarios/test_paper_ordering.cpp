// The paper scenarios on the default subject: the ordering none > gravity > smc in the ISE of the
// interaction torque E must hold (issue 5), both under the realistic defaults and in the ideal
// world (noise-free sensors, exact nominal model: `sensors: ideal`, `nominal_model_errors: ideal`).
// Under the realistic defaults every tuned force controller (smc, itsmc, passivity, aitsmc, issue
// 15's tuning) must also beat gravity compensation: the main job measures gravity 1.295 against
// 0.12-0.20 (10 s). Before that tuning the ideal-world smc chattered on the noisy load cells and
// lost to gravity there. How they compare with each other is printed, not asserted.
// 4 s per run keeps the suite fast: the scenario-1 disturbance components start at 0, 1 and 2 s,
// scenario 2's at 0, 4 and 5 s.
#include <gtest/gtest.h>

#include <filesystem>

#include "scenarios/experiments/compare.h"
#include "scenarios/format/scenario.h"

namespace exo::scenarios {
namespace {

nlohmann::json runAll(const char* file, const std::vector<std::string>& controllers,
                      const std::vector<std::string>& overrides, const char* label) {
  const Scenario s = loadScenario(std::filesystem::path(EXOZERO_SOURCE_DIR) / "scenarios" / file, overrides);
  CompareOptions o;
  o.controllers = controllers;
  o.duration = 4.0;
  o.threads = 2;
  const nlohmann::json c = runCompare(s, o, nullptr).summary["controllers"];
  for (const auto& name : o.controllers) {
    EXPECT_EQ(c[name]["status"], "ok") << file << " " << label << " " << name;
    std::printf("%s %-9s %-10s ISE %.4f CE %.2f chattering %.2f\n", file, label, name.c_str(),
                c[name]["ISE"].get<double>(), c[name]["CE"].get<double>(), c[name]["chattering"].get<double>());
  }
  return c;
}

void checkOrdering(const char* file) {
  const nlohmann::json c =
      runAll(file, {"none", "gravity", "smc", "itsmc", "passivity", "aitsmc"}, {}, "realistic");
  EXPECT_GT(c["none"]["ISE"].get<double>(), c["gravity"]["ISE"].get<double>()) << file;
  for (const char* name : {"smc", "itsmc", "passivity", "aitsmc"})
    EXPECT_GT(c["gravity"]["ISE"].get<double>(), c[name]["ISE"].get<double>()) << file << " " << name;
  const nlohmann::json i =
      runAll(file, {"none", "gravity", "smc"}, {"sensors=ideal", "nominal_model_errors=ideal"}, "ideal");
  EXPECT_GT(i["none"]["ISE"].get<double>(), i["gravity"]["ISE"].get<double>()) << file;
  EXPECT_GT(i["gravity"]["ISE"].get<double>(), i["smc"]["ISE"].get<double>()) << file;
}

TEST(PaperScenarios, Scenario1OrdersNoneGravitySmcByIse) { checkOrdering("paper_scenario1.yaml"); }
TEST(PaperScenarios, Scenario2OrdersNoneGravitySmcByIse) { checkOrdering("paper_scenario2.yaml"); }

}  // namespace
}  // namespace exo::scenarios
