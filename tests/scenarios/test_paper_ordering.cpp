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

// The orderings with margins: gravity compensation cuts the unpowered ISE by more than 20x
// (measured 120-170x), and every force controller cuts gravity's by more than 2.5x (ISE below
// 0.4 of gravity's; measured 0.087-0.20, the largest passivity's on scenario 1).
void checkOrdering(const char* file) {
  auto ise = [](const nlohmann::json& c, const char* name) { return c[name]["ISE"].get<double>(); };
  const nlohmann::json c = runAll(file, {"none", "gravity", "smc", "itsmc", "passivity", "aitsmc"}, {}, "realistic");
  const nlohmann::json i =
      runAll(file, {"none", "gravity", "smc"}, {"sensors=ideal", "nominal_model_errors=ideal"}, "ideal");
  for (const nlohmann::json* w : {&c, &i}) {
    const char* label = w == &c ? "realistic" : "ideal";
    std::printf("%s %s: none / gravity %.1f\n", file, label, ise(*w, "none") / ise(*w, "gravity"));
    EXPECT_GT(ise(*w, "none"), 20.0 * ise(*w, "gravity")) << file << " " << label;
    for (const char* name : {"smc", "itsmc", "passivity", "aitsmc"}) {
      if (!w->contains(name)) continue;
      std::printf("%s %s: %s / gravity %.3f\n", file, label, name, ise(*w, name) / ise(*w, "gravity"));
      EXPECT_LT(ise(*w, name), 0.4 * ise(*w, "gravity")) << file << " " << label << " " << name;
    }
  }
}

TEST(PaperScenarios, Scenario1OrdersNoneGravitySmcByIse) { checkOrdering("paper_scenario1.yaml"); }
TEST(PaperScenarios, Scenario2OrdersNoneGravitySmcByIse) { checkOrdering("paper_scenario2.yaml"); }

}  // namespace
}  // namespace exo::scenarios
