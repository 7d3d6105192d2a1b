// Injected faults through the whole loop (issue 27): every kind acts from its onset and not before,
// the detectable ones are detected within their stated latency, a NaN never reaches a control law,
// the fault metrics match a recomputation from the recorded series, and the campaign resumes to the
// same numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "human_model/population.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/experiments/fault_campaign.h"
#include "scenarios/reports/fault_metrics.h"
#include "scenarios/run/episode.h"
#include "scenarios/run/runner.h"

namespace exo::scenarios {
namespace {

namespace fs = std::filesystem;
using coupling::FaultKind;
using coupling::FaultSpec;

const char* kScenario = EXOZERO_SOURCE_DIR "/scenarios/paper_scenario1.yaml";
constexpr double kDuration = 2.0, kOnset = 1.2;

FaultSpec fault(FaultKind k) {
  FaultSpec f;
  f.kind = k;
  f.at = kOnset;
  const coupling::FaultClass c = coupling::faultClass(k);
  if (c == coupling::FaultClass::kLoadCell || c == coupling::FaultClass::kStrap) f.target = {"forearm"};
  if (c == coupling::FaultClass::kEncoder || c == coupling::FaultClass::kActuator) f.target = {"elbow_flexion"};
  if (c == coupling::FaultClass::kHuman) f.target = {"BIClong", "BICshort", "BRA"};
  // A limit the elbow's command reaches in this task (the default share may never bind).
  if (k == FaultKind::kActuatorSaturation) f.factor = 0.005;
  return coupling::faultDefaults(f, false);
}

RunResult runWith(const Scenario& base, const std::vector<FaultSpec>& faults, const std::string& controller = "itsmc") {
  Scenario s = base;
  s.faults = faults;
  return runController(s, findControllerSpec(s, controller), kDuration);
}

/// The first instant at which two runs' recorded exo angles or commands differ (npos: never).
std::size_t firstDifference(const RunSeries& a, const RunSeries& b) {
  const std::size_t n = std::min(a.t.size(), b.t.size());
  for (std::size_t k = 0; k < n; ++k)
    if (a.uCommand[k] != b.uCommand[k] || a.exoQ[k] != b.exoQ[k] || a.tauMeasured[k] != b.tauMeasured[k]) return k;
  return a.t.size() == b.t.size() ? std::string::npos : n;
}

TEST(Faults, EveryKindActsFromItsOnsetAndTheDetectableOnesAreDetectedInTime) {
  const Scenario s = loadScenario(kScenario);
  const RunResult ref = runWith(s, {});
  ASSERT_EQ(ref.status, "ok");
  // The detection latency each kind must meet on this scenario [s] (docs/faults.md); kinds that
  // change no checked signal by more than its threshold here are not listed (only their onset is tested).
  const std::map<FaultKind, double> bound = {
      {FaultKind::kLoadCellFreeze, 0.010}, {FaultKind::kLoadCellDropout, 0.010}, {FaultKind::kLoadCellSpike, 0.001},
      {FaultKind::kLoadCellBias, 0.001},   {FaultKind::kLoadCellNan, 0.001},     {FaultKind::kEncoderJump, 0.002},
      {FaultKind::kActuatorTorqueLoss, 0.010}, {FaultKind::kActuatorSignInversion, 0.100},
      {FaultKind::kMissedCycles, 0.006},   {FaultKind::kDelaySpike, 0.002}};
  for (FaultKind k : coupling::allFaultKinds()) {
    SCOPED_TRACE(coupling::toString(k));
    const RunResult r = runWith(s, {fault(k)});
    ASSERT_TRUE(r.completed()) << r.status << ": " << r.message;
    const std::size_t diff = firstDifference(ref.series, r.series);
    if (k == FaultKind::kNone) {
      EXPECT_EQ(diff, std::string::npos);
    } else {
      // Nothing changes before the onset; something does after it (the series at k are the
      // state at t_k and the command computed there).
      ASSERT_NE(diff, std::string::npos);
      EXPECT_GE(r.series.t[diff], kOnset - 1e-9);
      EXPECT_LE(r.series.t[diff], kOnset + 0.3);
    }
    const nlohmann::json e = faultSummaries(r).at(0);
    if (const auto it = bound.find(k); it != bound.end()) {
      ASSERT_TRUE(e.at("detected").get<bool>());
      EXPECT_LE(e.at("detection_latency").get<double>(), it->second + 1e-9);
      EXPECT_GE(e.at("detection_latency").get<double>(), -1e-9);
      EXPECT_NE(r.safetyState, "ok");
      // The transition's ramp ends ramp_time (0.02 s) after it.
      ASSERT_FALSE(r.safetyTransitions.empty());
      EXPECT_NEAR(r.safetyTransitions.front().rampEnd - r.safetyTransitions.front().t, 0.02, 1e-12);
    }
  }
  // The healthy run never trips a check.
  EXPECT_TRUE(ref.safetyEvents.empty());
  EXPECT_EQ(ref.safetyState, "ok");
}

TEST(Faults, OverSampledSubjectsOnsetsAndTasksHealthyRunsTripNoCheckAndFaultsActFromTheirOnset) {
  // Sampled subjects (population seed 5), two tasks, two onsets: a healthy run never fires a
  // check (the thresholds' false-alarm side), a frozen forearm load cell and an encoder jump are
  // caught within 10 ms and 2 ms, and nothing differs from the healthy run before the onset.
  const human::PopulationSampler sampler(5);
  for (const char* file : {"/scenarios/elbow_sinusoid_1hz.yaml", "/scenarios/shoulder_elevation_reach.yaml"})
    for (std::uint64_t i = 0; i < 3; ++i) {
      const Scenario s = withSubject(loadScenario(std::string(EXOZERO_SOURCE_DIR) + file), sampler.sample(i));
      const RunResult ref = runWith(s, {}, "aitsmc");
      SCOPED_TRACE(fmt::format("{} subject {}", file, i));
      ASSERT_EQ(ref.status, "ok");
      EXPECT_TRUE(ref.safetyEvents.empty());
      for (double at : {0.7, 1.3})
        for (const auto& [kind, bound] : {std::pair{FaultKind::kLoadCellFreeze, 0.010}, {FaultKind::kEncoderJump, 0.002}}) {
          FaultSpec f = fault(kind);
          f.at = at;
          const RunResult r = runWith(s, {f}, "aitsmc");
          const std::size_t diff = firstDifference(ref.series, r.series);
          ASSERT_NE(diff, std::string::npos);
          EXPECT_GE(r.series.t[diff], at - 1e-9);
          const nlohmann::json e = faultSummaries(r).at(0);
          ASSERT_TRUE(e.at("detected").get<bool>()) << coupling::toString(kind) << " at " << at;
          EXPECT_LE(e.at("detection_latency").get<double>(), bound + 1e-9);
        }
    }
}

TEST(Faults, WithTheMomentumObserverOnADriveWiredBackwardsIsCaughtBeforeTheWearerFeels20N) {
  // observer_gain 100 (off by default, docs/faults.md): over sampled subjects (population seed 5),
  // two tasks and two onsets, a healthy run fires no check, and an elbow drive wired backwards is
  // caught by the observer on the elbow within 40 ms (9-33 ms measured), its drive switched off,
  // with a peak cuff force in the 0.5 s after the onset below the campaign's goal (2x the healthy
  // run's + 20 N; 5-18 N measured) and below a third of the same fault's with the observer off.
  const human::PopulationSampler sampler(5);
  for (const char* file : {"/scenarios/elbow_sinusoid_1hz.yaml", "/scenarios/shoulder_elevation_reach.yaml"})
    for (std::uint64_t i = 0; i < 3; ++i) {
      Scenario s = withSubject(loadScenario(std::string(EXOZERO_SOURCE_DIR) + file), sampler.sample(i));
      ControllerSpec spec = findControllerSpec(s, "aitsmc");
      spec.safety["observer_gain"] = {100.0};
      SCOPED_TRACE(fmt::format("{} subject {}", file, i));
      const RunResult ref = runController(s, spec, kDuration);
      ASSERT_EQ(ref.status, "ok");
      for (const auto& e : ref.safetyEvents) ADD_FAILURE() << "healthy run: " << e.check << " " << e.cause;
      for (double at : {0.7, 1.3}) {
        FaultSpec f = fault(FaultKind::kActuatorSignInversion);
        f.at = at;
        s.faults = {f};
        const RunResult r = runController(s, spec, kDuration);
        s.faults.clear();
        const nlohmann::json e = faultSummaries(r).at(0);
        ASSERT_TRUE(e.at("detected").get<bool>()) << "at " << at;
        EXPECT_EQ(e.at("detected_by").at("check"), "momentum_residual");
        EXPECT_LE(e.at("detection_latency").get<double>(), 0.040 + 1e-9);
        double refPeak = 0;
        for (std::size_t k = 0; k < ref.series.t.size(); ++k)
          if (ref.series.t[k] >= at - 1e-9 && ref.series.t[k] <= at + kFaultWindow + 1e-9)
            for (const auto& c : ref.series.cuffForce) refPeak = std::max(refPeak, c[k].norm());
        EXPECT_LT(e.at("peak_cuff_force").get<double>(), 2 * refPeak + 20.0) << "at " << at;
        ControllerSpec off = spec;
        off.safety.erase("observer_gain");
        s.faults = {f};
        const RunResult r0 = runController(s, off, kDuration);
        s.faults.clear();
        const nlohmann::json e0 = faultSummaries(r0).at(0);
        // The speed limit alone (the default) lets the wearer feel over three times more.
        EXPECT_LT(3 * e.at("peak_cuff_force").get<double>(), e0.at("peak_cuff_force").get<double>()) << "at " << at;
      }
    }
}

TEST(Faults, WindowMetricsMatchARecomputationFromTheSeries) {
  const Scenario s = loadScenario(kScenario);
  const RunResult r = runWith(s, {fault(FaultKind::kActuatorSignInversion)});
  const nlohmann::json e = faultSummaries(r).at(0);
  double peak = 0, peakTau = 0;
  const RunSeries& ser = r.series;
  for (std::size_t k = 0; k < ser.t.size(); ++k) {
    if (ser.t[k] < kOnset - 1e-9 || ser.t[k] > kOnset + kFaultWindow + 1e-9) continue;
    for (const auto& c : ser.cuffForce) peak = std::max(peak, c[k].norm());
    peakTau = std::max(peakTau, ser.tauTrue[k].norm());
  }
  EXPECT_DOUBLE_EQ(e.at("peak_cuff_force").get<double>(), peak);
  EXPECT_DOUBLE_EQ(e.at("peak_interaction_torque").get<double>(), peakTau);
  EXPECT_GT(peak, 5.0);  // the inverted drive pushes the wearer
}

/// A controller that records whether it ever saw a non-finite value.
class Spy final : public control::Controller {
 public:
  explicit Spy(bool* sawNonFinite, long* calls) : m_saw(sawNonFinite), m_calls(calls) {}
  std::string name() const override { return "spy"; }
  void reset() override {}
  ExoVector update(const Observation& o) override {
    ++*m_calls;
    bool finite = o.q.allFinite() && o.qdot.allFinite() && o.tauInt.allFinite();
    for (const auto& c : o.cuffs) finite = finite && c.w_C.allFinite();
    if (!finite) *m_saw = true;
    return ExoVector::Zero(o.q.size());
  }

 private:
  bool* m_saw;
  long* m_calls;
};

TEST(Faults, ANonFiniteReadingNeverReachesTheControlLaw) {
  Scenario s = loadScenario(kScenario);
  for (FaultKind k : {FaultKind::kLoadCellNan}) {
    s.faults = {fault(k)};
    PlanOptions po;
    po.controller = findControllerSpec(s, "gravity");
    po.duration = kDuration;
    RunPlan plan = compilePlan(s, po);
    bool saw = false;
    long calls = 0;
    plan.controller->custom = [&](const control::ControllerSetup&) { return std::make_unique<Spy>(&saw, &calls); };
    const RunResult r = runPlan(std::move(plan));
    EXPECT_FALSE(saw);
    // It ran until the fault, then the safety layer took over.
    EXPECT_EQ(calls, std::lround(kOnset / s.controlPeriod));
    ASSERT_FALSE(r.safetyEvents.empty());
    EXPECT_EQ(r.safetyEvents.front().check, "load_cell_nan");
    EXPECT_NEAR(r.safetyEvents.front().t, kOnset, 1e-9);
  }
}

TEST(Faults, CampaignResumesToTheSameNumbers) {
  Scenario s = loadScenario(kScenario);
  const fs::path dir = fs::temp_directory_path() / fmt::format("exozero_faults_{}", ::getpid());
  fs::remove_all(dir);
  FaultCampaignOptions o;
  o.controllers = {"itsmc"};
  o.kinds = {FaultKind::kLoadCellFreeze, FaultKind::kEncoderJump};
  o.onsets = {1.0};
  o.duration = 1.6;
  o.threads = 2;
  o.checkpointDir = dir;
  const std::vector<human::HumanParams> subjects = {resolveSubject(s)};
  const auto first = makeFaultCampaignReport(s, runFaultCampaign(s, subjects, o), o, {});
  fs::remove_all(dir / "encoder_jump@1");  // an interrupted campaign: one case to run again
  std::size_t resumed = 0;
  o.progress = [&](std::size_t, std::size_t, std::size_t r) { resumed = r; };
  o.threads = 1;
  const auto again = makeFaultCampaignReport(s, runFaultCampaign(s, subjects, o), o, {});
  EXPECT_EQ(resumed, 2u);  // the reference and load_cell_freeze@1 from their checkpoints
  EXPECT_EQ(first.summary.dump(), again.summary.dump());
  EXPECT_EQ(first.csv, again.csv);
  const auto& row = first.summary.at("table").at("itsmc").at("load_cell_freeze");
  EXPECT_EQ(row.at("detected").get<int>(), 1);
  fs::remove_all(dir);
}

TEST(Faults, LoaderNamesTheFileLineAndWhatWasExpected) {
  const std::string head = "name: t\nduration: 1\nfaults:\n";
  auto error = [&](const std::string& body) {
    try {
      loadScenarioString(head + body, "f.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("  - {kind: load_cell_melt, at: 1}\n").find("f.yaml:4:"), std::string::npos);
  EXPECT_NE(error("  - {kind: load_cell_melt, at: 1}\n").find("unknown fault kind 'load_cell_melt'"), std::string::npos);
  const std::string t = error("  - kind: encoder_jump\n    at: 1\n    target: knee\n");
  EXPECT_NE(t.find("f.yaml:6:"), std::string::npos) << t;
  EXPECT_NE(t.find("'knee' is not a joint"), std::string::npos) << t;
  EXPECT_NE(t.find("elbow_flexion"), std::string::npos) << t;
  EXPECT_NE(error("  - {kind: missed_cycles, at: 1, target: forearm}\n").find("has no target"), std::string::npos);
  EXPECT_NE(error("  - {kind: load_cell_gain, at: 1, target: forearm, magnitude: 3}\n").find("magnitude"),
            std::string::npos);
  const Scenario ok = loadScenarioString(head + "  - {kind: load_cell_spike, at: 0.5, target: forearm}\n", "f.yaml");
  ASSERT_EQ(ok.faults.size(), 1u);
  EXPECT_EQ(ok.faults[0].magnitude, 100.0);  // the kind's default
  EXPECT_EQ(ok.faults[0].duration, 0.002);
  // The resolved scenario reads back to the same faults.
  const Scenario back = loadScenarioString(toJson(ok).dump(), "back.json");
  EXPECT_EQ(faultsJson(back.faults), faultsJson(ok.faults));
}

}  // namespace
}  // namespace exo::scenarios
