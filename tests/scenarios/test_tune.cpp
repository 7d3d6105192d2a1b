// tune (issue 15 item 4): the search space of every baseline, the objective against an
// independent computation from the runs, the exact budget, the provenance file, determinism
// whatever the thread count, and bit-identical resume after an in-process interruption.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <unistd.h>

#include "control/registry.h"
#include "core/atomic_file.h"
#include "core/rng.h"
#include "human_model/population.h"
#include "scenarios/experiments/tune.h"
#include "scenarios/reports/metrics.h"
#include "scenarios/run/plan.h"
#include "scenarios/run/runner.h"

namespace exo::scenarios {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_tune_{}_{}", name, ::getpid());
  fs::remove_all(d);
  return d;
}

const control::FieldSpec& field(const std::string& controller, const std::string& key) {
  for (const auto& f : control::findControllerInfo(controller).fields)
    if (f.key == key) return f;
  throw Error("no field " + key);
}

TEST(TuneSpace, EveryTunableFieldOfEachBaselineWithSharedOrFreePerJointCoordinates) {
  auto keys = [](const std::vector<TuneCoordinate>& s) {
    std::vector<std::string> k;
    for (const auto& c : s)
      if (k.empty() || k.back() != c.key) k.push_back(c.key);
    return k;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(keys(tuneSpace("smc", PerJointMode::kShared)), (V{"alpha1", "k1", "boundary_layer", "kappa", "accel_cutoff_hz"}));
  EXPECT_EQ(keys(tuneSpace("itsmc", PerJointMode::kShared)),
            (V{"alpha1", "alpha2", "gamma", "s0", "k1", "k2", "k3", "boundary_layer", "kappa", "accel_cutoff_hz"}));
  EXPECT_EQ(keys(tuneSpace("aitsmc", PerJointMode::kShared)), (V{"k1", "k2", "k3"}));
  EXPECT_EQ(keys(tuneSpace("passivity", PerJointMode::kShared)),
            (V{"admittance_inertia", "admittance_damping", "lambda", "kd", "adaptation_gain", "theta_min", "theta_max",
               "friction_compensation"}));
  // Sizes: shared = one coordinate per field; free = 5 per per-joint field.
  EXPECT_EQ(tuneSpace("smc", PerJointMode::kShared).size(), 5u);
  EXPECT_EQ(tuneSpace("smc", PerJointMode::kFree).size(), 13u);    // k1, boundary_layer per joint
  EXPECT_EQ(tuneSpace("itsmc", PerJointMode::kFree).size(), 30u);  // s0, k1, k2, k3, boundary_layer
  EXPECT_EQ(tuneSpace("aitsmc", PerJointMode::kFree).size(), 15u);
  EXPECT_EQ(tuneSpace("passivity", PerJointMode::kFree).size(), 20u);
  EXPECT_THROW(tuneSpace("gravity", PerJointMode::kShared), Error);
}

TEST(TuneSpace, StartIsTheRegistryDefaultsAndEveryPointLiesInTheTableRangeAndUnderTheSafetyBounds) {
  Rng rng = makeRng(5);
  for (const std::string c : {"smc", "itsmc", "aitsmc", "passivity"})
    for (PerJointMode mode : {PerJointMode::kShared, PerJointMode::kFree}) {
      const std::vector<TuneCoordinate> space = tuneSpace(c, mode);
      std::vector<double> start;
      for (const auto& x : space) start.push_back(x.start);
      for (const auto& [key, v] : tuneValues(c, space, start)) {
        const std::vector<double>& d = field(c, key).defaults;
        ASSERT_EQ(v.size(), d.size());
        for (std::size_t j = 0; j < v.size(); ++j) EXPECT_NEAR(v[j], d[j], 1e-12 * std::max(1.0, d[j])) << c << "." << key;
      }
      // Random points of the boxes, their corners included.
      for (int trial = 0; trial < 200; ++trial) {
        std::vector<double> x;
        for (const auto& s : space)
          x.push_back(trial == 0 ? s.lo : trial == 1 ? s.hi : sampleUniform(rng, s.lo, s.hi));
        for (const auto& [key, v] : tuneValues(c, space, x)) {
          const control::FieldSpec& f = field(c, key);
          for (double y : v) {
            EXPECT_GE(y, f.lo) << c << "." << key;
            EXPECT_LE(y, f.hi) << c << "." << key;
            if ((c == "itsmc" || c == "aitsmc") && (key == "k1" || key == "k2" || key == "k3")) {
              EXPECT_LE(y, field(c, key + "_max").defaults[0]) << "the safety bound would clamp " << c << "." << key;
            }
            if (key == "k3") {
              EXPECT_GT(y, 1.0);
            }
          }
        }
      }
    }
}

/// The cheap training set of these tests: 2 subjects of population seed 1000, paper scenario 2.
TuneOptions cheapOptions(const std::string& controller, const fs::path& out) {
  TuneOptions o;
  o.controller = controller;
  o.scenarios = {fs::path(EXOZERO_SOURCE_DIR) / "scenarios/paper_scenario2.yaml"};
  o.subjects = 2;
  o.subjectSeed = 1000;
  o.duration = 0.5;
  o.maxEvaluations = 12;
  o.lambda = 5;  // 12 = the start point + 2 generations of 5 + a cut generation of 1
  o.threads = 2;
  o.out = out;
  o.command = "test";
  return o;
}

TEST(Tune, SmcEndToEndObjectiveBudgetProvenanceThreadsAndResume) {
  const fs::path a = tempDir("a"), b = tempDir("b");
  const TuneOptions oa = cheapOptions("smc", a);
  const TuneResult ra = runTune(oa, nullptr);
  ASSERT_TRUE(ra.complete);
  EXPECT_EQ(ra.evaluations, 12);
  EXPECT_EQ(ra.simulated, 12);

  // The state holds every evaluated point: exactly the budget.
  const json state = json::parse(readFile(a / "tune_state.json"));
  ASSERT_EQ(state["points"].size(), 12u);
  EXPECT_EQ(state["points"][0]["generation"], -1);    // the start point
  EXPECT_EQ(state["points"][11]["generation"], 2);    // the cut last generation
  EXPECT_EQ(state["generations"], 3);

  // Evaluation 0 is the registry defaults; its J against the runs computed here.
  {
    double J = 0;
    const Scenario base = loadScenario(oa.scenarios[0]);
    const human::PopulationSampler sampler(1000);
    for (std::uint64_t i = 0; i < 2; ++i) {
      const RunResult r = runController(withSubject(base, sampler.sample(i)), ControllerSpec{"smc", {}, {}, {}}, 0.5);
      ASSERT_EQ(r.status, "ok") << "subject " << i;
      J += calcErrorMetrics(r.series.t, r.series.tauTrue).ise + 1e-3 * calcControlEnergy(r.series.t, r.series.uApplied) +
           1e-3 * calcChatteringIndex(r.series.t, r.series.uCommand);
    }
    EXPECT_NEAR(ra.startObjective, J / 2, 1e-12 * J);
  }
  // The best point's parameters, run here, cost the best objective: tuned.json holds the point
  // that scored it.
  {
    double J = 0;
    const Scenario base = loadScenario(oa.scenarios[0]);
    const human::PopulationSampler sampler(1000);
    for (std::uint64_t i = 0; i < 2; ++i) {
      const RunResult r = runController(withSubject(base, sampler.sample(i)), ControllerSpec{"smc", ra.best, {}, {}}, 0.5);
      ASSERT_EQ(r.status, "ok") << "subject " << i;
      J += calcErrorMetrics(r.series.t, r.series.tauTrue).ise + 1e-3 * calcControlEnergy(r.series.t, r.series.uApplied) +
           1e-3 * calcChatteringIndex(r.series.t, r.series.uCommand);
    }
    std::printf("tune smc: start J %.6e, best J %.6e, best re-run %.6e\n", ra.startObjective, ra.bestObjective, J / 2);
    EXPECT_NEAR(ra.bestObjective, J / 2, 1e-12 * J);
  }
  // The search found a lower point than the start (measured 0.6822 against 0.6894: 1.05 % lower).
  EXPECT_LT(ra.bestObjective, 0.999 * ra.startObjective);
  // Every point's J is the mean of its runs' costs, and the best is the lowest.
  double lowest = INFINITY;
  for (const json& p : state["points"]) {
    double sum = 0;
    for (const json& r : p["runs"]) sum += r["cost"].get<double>();
    EXPECT_NEAR(p["objective"].get<double>(), sum / 2, 1e-12 * sum);
    lowest = std::min(lowest, p["objective"].get<double>());
  }
  EXPECT_EQ(ra.bestObjective, lowest);

  // The data file: tuned values of every coordinate's field and the provenance.
  const json tuned = json::parse(readFile(a / "tuned.json"));
  EXPECT_EQ(tuned, ra.tuned);
  EXPECT_EQ(tuned["controller"], "smc");
  for (const char* key : {"alpha1", "k1", "boundary_layer", "kappa", "accel_cutoff_hz"})
    EXPECT_TRUE(tuned["params"].contains(key)) << key;
  const json& t = tuned["tuning"];
  EXPECT_EQ(t["evaluations"], 12);
  EXPECT_EQ(t["subjects"], 2);
  EXPECT_EQ(t["subject_list"], json::array({"sample:1000:0", "sample:1000:1"}));
  EXPECT_EQ(t["seed"], 1000);
  EXPECT_EQ(t["scenarios"], 1);
  EXPECT_EQ(t["duration"], 0.5);
  EXPECT_EQ(t["command"], "test");
  EXPECT_NE(t["conditions"].get<std::string>().find("scenario defaults"), std::string::npos) << t["conditions"];
  for (const char* key : {"method", "objective", "date", "commit", "source"}) EXPECT_TRUE(t.contains(key)) << key;

  // One thread, interrupted after its first generation (as a kill after that checkpoint), then
  // resumed: the same state file byte for byte as two threads without interruption.
  TuneOptions ob = cheapOptions("smc", b);
  ob.threads = 1;
  ob.stopAfterGenerations = 1;
  const TuneResult part = runTune(ob, nullptr);
  EXPECT_FALSE(part.complete);
  EXPECT_EQ(part.evaluations, 6);
  EXPECT_FALSE(fs::exists(b / "tuned.json"));
  ob.stopAfterGenerations = 0;
  const TuneResult rest = runTune(ob, nullptr);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.simulated, 6);  // only what was missing
  EXPECT_EQ(readFile(b / "tune_state.json"), readFile(a / "tune_state.json"));
  EXPECT_EQ(rest.best, ra.best);
  EXPECT_EQ(rest.bestObjective, ra.bestObjective);
  // A finished tune run again simulates nothing.
  EXPECT_EQ(runTune(ob, nullptr).simulated, 0);

  // Other options never reuse the state; the error names the option that differs.
  ob.duration = 0.4;
  try {
    runTune(ob, nullptr);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("key 'options.duration'"), std::string::npos) << e.what();
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Tune, EveryBaselineTunesAndTheFixedGainAitsmcIsTheItsmc) {
  // Three evaluations of each baseline on one subject: every parameter set runs, the tuned file
  // names exactly the tuned fields, and aitsmc's start point (policy: fixed, the itsmc's gains
  // today) costs exactly what the itsmc's does.
  std::map<std::string, double> start;
  for (const std::string c : {"smc", "itsmc", "aitsmc", "passivity"}) {
    TuneOptions o = cheapOptions(c, {});
    o.subjects = 1;
    o.duration = 0.3;
    o.maxEvaluations = 3;
    o.lambda = 0;
    const TuneResult r = runTune(o, nullptr);
    ASSERT_TRUE(r.complete) << c;
    EXPECT_EQ(r.evaluations, 3) << c;
    std::set<std::string> keys, want;
    for (const auto& [k, v] : r.tuned["params"].items()) keys.insert(k);
    for (const auto& s : tuneSpace(c, PerJointMode::kShared)) want.insert(s.key);
    EXPECT_EQ(keys, want) << c;
    EXPECT_LT(r.startObjective, 1e6) << c << ": the defaults should finish the run";
    start[c] = r.startObjective;
  }
  EXPECT_EQ(start["aitsmc"], start["itsmc"]);
}

TEST(Tune, BadOptionsAreOneLineErrorsNamingTheOption) {
  TuneOptions o = cheapOptions("smc", {});
  auto message = [](const TuneOptions& x) {
    try {
      runTune(x, nullptr);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  TuneOptions bad = o;
  bad.controller = "gravity";
  EXPECT_NE(message(bad).find("--controller"), std::string::npos);
  bad = o;
  bad.scenarios.clear();
  EXPECT_NE(message(bad).find("--scenarios"), std::string::npos);
  bad = o;
  bad.maxEvaluations = 1;
  EXPECT_NE(message(bad).find("--evaluations"), std::string::npos);
  bad = o;
  bad.scenarios = {fs::path(EXOZERO_SOURCE_DIR) / "scenarios/paper_scenario1_exo_only.yaml"};
  EXPECT_NE(message(bad).find("exo-only"), std::string::npos);
  bad = o;
  bad.subjectList = {"nobody"};
  EXPECT_FALSE(message(bad).empty());
}

TEST(Tune, AitsmcParamsFollowTheRegistryDefaults) {
  // The run path binds aitsmc's parameters from the registry (its data file), not the struct.
  const control::ItsmcParams p = itsmcParams(ControllerSpec{"aitsmc", {}, {}, "fixed"});
  EXPECT_EQ(std::vector<double>(p.k1.data(), p.k1.data() + 5), field("aitsmc", "k1").defaults);
  EXPECT_EQ(std::vector<double>(p.k3.data(), p.k3.data() + 5), field("aitsmc", "k3").defaults);
  const control::ItsmcParams q = itsmcParams(ControllerSpec{"aitsmc", {{"k1", {0.5}}}, {}, "fixed"});
  EXPECT_EQ(q.k1[4], 0.5);
}

}  // namespace
}  // namespace exo::scenarios
