// The streaming recorder (issue 33): the metrics accumulated online equal, to the last bit, the
// batch formulas of scenarios/reports/metrics.h over the whole recorded series (the main job's
// controllers, a sweep, injected faults, an exo-only run); the CSV streamed to disk is the bytes
// formatCsv makes from the series in memory; the output rate and columns decimate what is written
// and nothing that is computed; a streamed run keeps no per-sample series in memory.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <tuple>

#include "core/atomic_file.h"
#include "core/error.h"
#include "human_model/population.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/experiments/sweep.h"
#include "scenarios/reports/csv_table.h"
#include "scenarios/reports/fault_metrics.h"
#include "scenarios/reports/metrics.h"
#include "scenarios/reports/plots.h"
#include "scenarios/reports/run_csv.h"
#include "scenarios/reports/strap_analysis.h"
#include "scenarios/run/runner.h"

namespace exo::scenarios {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kScenarios = fs::path(EXOZERO_SOURCE_DIR) / "scenarios";

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_streaming_{}_{}", name, ::getpid());
  fs::remove_all(d);
  return d;
}

double ratioOf(double a, double b) { return b > 0 ? a / b : std::nan(""); }

/// summary.json's sample-based numbers of a run, from its whole series by the batch formulas (the
/// computation calcRunSummary made before the recorder accumulated them online). Null where
/// calcRunSummary writes null.
json batchNumbers(const RunResult& r, const RunResult& base) {
  const RunSeries& s = r.series;
  json j;
  j["simulated_time"] = s.t.back() - s.t.front();
  const ErrorMetrics e = calcErrorMetrics(s.t, s.tauTrue), em = calcErrorMetrics(s.t, s.tauMeasured);
  j["ISE"] = e.ise;
  j["ITSE"] = e.itse;
  j["ACM"] = e.acm;
  j["CE"] = calcControlEnergy(s.t, s.uApplied);
  j["chattering"] = calcChatteringIndex(s.t, s.uCommand);
  j["measured"] = {{"ISE", em.ise}, {"ITSE", em.itse}, {"ACM", em.acm}};
  if (r.withHuman) {
    const EffortMetrics ef = calcEffort(s.t, s.activationSq, s.torqueActivationSq, s.reserveSq);
    const RunSeries& b = base.series;
    const double effort0 = calcEffort(b.t, b.activationSq, b.torqueActivationSq, b.reserveSq).total;
    const double track = calcRmsDifference(s.t, s.humanQ, s.desiredQ);
    j["effort"] = ef.total;
    j["effort_parts"] = {{"muscles", ef.muscles}, {"torque_actuators", ef.torque_actuators}, {"reserves", ef.reserves}};
    j["tracking_error"] = track;
    j["effort_ratio"] = ratioOf(ef.total, effort0);
    j["tracking_ratio"] = ratioOf(track, calcRmsDifference(b.t, b.humanQ, b.desiredQ));
    j["tracking_deviation"] = calcRmsDifference(s.t, s.humanQ, b.humanQ);
    j["reserve_share"] = calcReserveShare(s.t, s.reserveTorque, s.humanTorque);
    const IntentionDeviation d = calcIntentionDeviation(s.t, s.humanQ, s.desiredQ);
    j["intention_deviation"] = {{"rms", d.rms}, {"max", d.max}};
  }
  if (!s.cuffNames.empty()) {
    std::vector<Vector3> nf(s.t.size(), Vector3::Zero());
    for (std::size_t k = 0; k < s.t.size(); ++k) nf[k][0] = s.nullSpaceForce[k];
    const ForceMetrics n = calcForceMetrics(s.t, nf);
    j["null_space_force"] = {{"rms", n.rms}, {"peak", n.peak}};
    const coupling::ComfortThresholds& th = r.comfort;
    for (std::size_t c = 0; c < s.cuffNames.size(); ++c) {
      const ForceMetrics f = calcForceMetrics(s.t, s.cuffForce[c]);
      json cj = {{"ISE", f.ise}, {"rms", f.rms}, {"peak", f.peak}};
      for (const auto& [key, x, lo, hi] : {std::tuple{"pressure", &s.cuffPressure[c], th.pressureDiscomfort, th.pressurePain},
                                          std::tuple{"shear", &s.cuffShear[c], th.shearDiscomfort, th.shearPain}}) {
        const StressMetrics m = calcStressMetrics(s.t, *x, lo, hi);
        cj[key] = {{"rms", m.rms / 1000.0}, {"peak", m.peak / 1000.0}, {"time_above_discomfort", m.timeAboveDiscomfort},
                   {"time_above_pain", m.timeAbovePain}};
      }
      j["cuffs"][s.cuffNames[c]] = cj;
    }
  }
  return j;
}

/// The fault windows as fault_metrics.cpp computed them from the whole series before the recorder
/// accumulated them: per fault the window metrics and the cuff-force trace.
json batchFaultWindows(const RunResult& r) {
  const RunSeries& s = r.series;
  json out = json::array();
  auto maxCuffForce = [&](std::size_t k) {
    double m = 0;
    for (const auto& c : s.cuffForce) m = std::max(m, c[k].norm());
    return m;
  };
  for (const coupling::FaultSpec& f : r.faults) {
    double peakF = 0, sumF2 = 0, peakT = 0, sumT2 = 0, peakP = 0, peakS = 0, dev = 0;
    bool range = false;
    long n = 0;
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      if (s.t[k] < f.at - 1e-9 || s.t[k] > f.at + kFaultWindow + 1e-9) continue;
      ++n;
      double f2 = 0;
      for (std::size_t c = 0; c < s.cuffForce.size(); ++c) {
        const double fc = s.cuffForce[c][k].norm();
        f2 = std::max(f2, fc * fc);
        peakP = std::max(peakP, s.cuffPressure[c][k]);
        peakS = std::max(peakS, s.cuffShear[c][k]);
      }
      peakF = std::max(peakF, std::sqrt(f2));
      sumF2 += f2;
      const double tau = s.tauTrue[k].norm();
      peakT = std::max(peakT, tau);
      sumT2 += tau * tau;
      dev = std::max(dev, (s.humanQ[k] - s.desiredQ[k]).cwiseAbs().maxCoeff());
      for (int i = 0; i < s.exoQ[k].size(); ++i)
        range = range || s.exoQ[k][i] < r.exoRanges[static_cast<std::size_t>(i)].lower ||
                s.exoQ[k][i] > r.exoRanges[static_cast<std::size_t>(i)].upper;
    }
    json trace = json::array();
    const double dt = s.t[1] - s.t[0];
    for (double tt = f.at - kFaultTraceBefore; tt <= f.at + kFaultWindow + 1e-9; tt += kFaultTraceStep) {
      const long k = std::lround((tt - s.t.front()) / dt);
      trace.push_back(k >= 0 && k < static_cast<long>(s.t.size()) ? json(maxCuffForce(static_cast<std::size_t>(k)))
                                                                   : json(nullptr));
    }
    const double nd = static_cast<double>(n);
    out.push_back({{"peak_cuff_force", peakF}, {"rms_cuff_force", std::sqrt(sumF2 / nd)}, {"peak_interaction_torque", peakT},
                   {"rms_interaction_torque", std::sqrt(sumT2 / nd)}, {"peak_pressure", peakP / 1000.0},
                   {"peak_shear", peakS / 1000.0}, {"range_exceeded", range}, {"intention_deviation", dev},
                   {"cuff_force_trace", {{"peak_cuff_force", trace}}}});
  }
  return out;
}

/// Every number of `ref` is in `got` at the same place with the same bits; returns how many.
int expectSameBits(const json& ref, const json& got, const std::string& where) {
  int n = 0;
  if (ref.is_object()) {
    for (const auto& [k, v] : ref.items()) {
      EXPECT_TRUE(got.contains(k)) << where << "." << k;
      if (got.contains(k)) n += expectSameBits(v, got.at(k), where + "." + k);
    }
  } else if (ref.is_array()) {
    EXPECT_EQ(ref.size(), got.size()) << where;
    for (std::size_t i = 0; i < ref.size() && i < got.size(); ++i)
      n += expectSameBits(ref[i], got[i], fmt::format("{}[{}]", where, i));
  } else if (ref.is_number_float() && !std::isfinite(ref.get<double>())) {
    EXPECT_TRUE(got.is_null()) << where;  // summary.json writes a NaN as null
  } else if (ref.is_number()) {
    EXPECT_TRUE(got.is_number()) << where << ": " << got.dump();
    if (got.is_number()) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(ref.get<double>()), std::bit_cast<std::uint64_t>(got.get<double>()))
          << where << ": " << fmt::format("{:.17g} vs {:.17g}", ref.get<double>(), got.get<double>());
      ++n;
    }
  } else {
    EXPECT_EQ(ref, got) << where;
  }
  return n;
}

TEST(Streaming, TheOnlineSumsRoundLikeTheBatchIntegralsAtEveryLength) {
  // Every length from 1 to 80 samples (the batch loop's vector body and scalar tail both vary
  // with it), irregular steps, values over several decades.
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int naiveDiffers = 0, cases = 0;
  for (std::size_t n = 1; n <= 80; ++n)
    for (int rep = 0; rep < 20; ++rep, ++cases) {
      std::vector<double> t(n), f(n);
      double tk = 0.1 * u(rng);
      for (std::size_t k = 0; k < n; ++k) {
        tk += 1e-3 * (0.5 + u(rng));
        t[k] = tk;
        f[k] = std::pow(10.0, 4.0 * u(rng) - 2.0);
      }
      TrapezoidSum trap;
      ZeroOrderHoldSum zoh;
      double naive = 0;  // every term a fused multiply-add: what the batch loop does not do
      for (std::size_t k = 0; k < n; ++k) {
        trap.add(t[k], f[k]);
        zoh.add(t[k], f[k]);
        if (k > 0) naive = std::fma((f[k] + f[k - 1]) * 0.5, t[k] - t[k - 1], naive);
      }
      ASSERT_EQ(std::bit_cast<std::uint64_t>(trap.value()), std::bit_cast<std::uint64_t>(integrateTrapezoid(t, f)))
          << "n = " << n << ", repeat " << rep;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(zoh.value()), std::bit_cast<std::uint64_t>(integrateZeroOrderHold(t, f)))
          << "n = " << n << ", repeat " << rep;
      naiveDiffers += naive != integrateTrapezoid(t, f);
    }
  // The rounding matters: a sum that fuses every term differs from the batch one in many cases
  // (measured: about half), so the comparison above could fail.
  EXPECT_GT(naiveDiffers, cases / 10);
}

TEST(Streaming, TheMainJobsStreamedSummaryEqualsTheBatchFormulasBitForBit) {
  // The main job's scenario and its six controllers, written to disk as `exozero compare` does.
  const Scenario sc = loadScenario(kScenarios / "paper_scenario1.yaml");
  const double duration = 1.503;  // 1504 samples: the batch loops' scalar tail has 3 terms
  const fs::path out = freshDir("main");
  CompareOptions opt;
  opt.out = out;
  opt.duration = duration;
  opt.plots = false;
  opt.report = false;
  opt.threads = 2;
  const CompareReport rep = runCompare(sc, opt, nullptr);
  const json summary = json::parse(readFile(out / "summary.json"));
  EXPECT_EQ(summary, rep.summary);

  const RunResult base = runHumanOnly(sc, duration);  // the whole series in memory
  ASSERT_EQ(base.series.t.size(), 1504u);
  const json h = summary["human_only"];
  const RunSeries& b = base.series;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(h["effort"].get<double>()),
            std::bit_cast<std::uint64_t>(calcEffort(b.t, b.activationSq, b.torqueActivationSq, b.reserveSq).total));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(h["tracking_error"].get<double>()),
            std::bit_cast<std::uint64_t>(calcRmsDifference(b.t, b.humanQ, b.desiredQ)));
  int numbers = 0;
  for (const ControllerSpec& spec : sc.controllers) {
    const RunResult r = runController(sc, spec, duration);
    ASSERT_EQ(r.status, "ok") << spec.name;
    numbers += expectSameBits(batchNumbers(r, base), summary["controllers"][spec.name], spec.name);
    // The streamed CSV: the bytes formatCsv makes of the series in memory.
    EXPECT_EQ(readFile(out / (spec.name + ".csv")), formatCsv(r)) << spec.name;
  }
  EXPECT_EQ(readFile(out / "human_only.csv"), formatCsv(base));
  EXPECT_GE(numbers, 6 * 40);  // every controller's metrics were compared (the test could fail)
  fs::remove_all(out);
}

TEST(Streaming, ASweepsRecordsEqualTheBatchFormulasBitForBit) {
  const Scenario sc = loadScenario(kScenarios / "elbow_sinusoid_1hz.yaml", {"duration=2.2", "controllers=[none, itsmc]"});
  std::vector<human::HumanParams> people;
  const human::PopulationSampler sampler(5);
  for (int i = 0; i < 2; ++i) people.push_back(sampler.sample(static_cast<std::uint64_t>(i)));
  SweepOptions opt;
  const std::vector<SweepJob> jobs = runSweep(sc, people, opt);
  ASSERT_EQ(jobs.size(), 2u);
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const Scenario js = makeJobScenario(sc, people[j], std::nullopt);
    const RunResult base = runHumanOnly(js);
    for (const std::string name : {"none", "itsmc"}) {
      const RunResult r = runController(js, findControllerSpec(js, name));
      const json& rec = jobs[j].record["controllers"][name];
      EXPECT_GE(expectSameBits(batchNumbers(r, base), rec, fmt::format("job {} {}", j, name)), 40);
      const json strap = analyzeRun(r, js, opt.analysis);  // from the whole series
      ASSERT_TRUE(strap.contains("forearm"));
      EXPECT_TRUE(strap["forearm"].contains("impedance"));  // a drive window: the Fourier sums were compared
      expectSameBits(strap, rec["strap_analysis"], fmt::format("job {} {} strap_analysis", j, name));
    }
  }
}

TEST(Streaming, FaultWindowsEqualTheBatchComputationBitForBit) {
  Scenario sc = loadScenario(kScenarios / "paper_scenario1.yaml");
  for (const auto& [kind, at] : {std::pair{coupling::FaultKind::kLoadCellSpike, 0.05},
                                std::pair{coupling::FaultKind::kEncoderJump, 0.7}}) {
    coupling::FaultSpec f;
    f.kind = kind;
    f.at = at;  // 0.05 s: the trace starts before the run
    f.target = {kind == coupling::FaultKind::kLoadCellSpike ? "forearm" : "elbow_flexion"};
    sc.faults.push_back(coupling::faultDefaults(f, false));
  }
  const RunResult r = runController(sc, findControllerSpec(sc, "itsmc"), 1.0);
  ASSERT_EQ(r.faults.size(), 2u);
  const json ref = batchFaultWindows(r), got = faultSummaries(r);
  EXPECT_GE(expectSameBits(ref, got, "faults"), 2 * 100);
  EXPECT_TRUE(got[0]["cuff_force_trace"]["peak_cuff_force"][0].is_null());  // before t = 0
}

TEST(Streaming, AnExoOnlyRunsMetricsEqualTheBatchFormulas) {
  const Scenario sc = loadScenario(kScenarios / "paper_scenario1_exo_only.yaml");
  const RunResult r = runController(sc, findControllerSpec(sc, "itsmc"), 1.0);
  const RunResult base = runHumanOnly(sc, 1.0);  // not applicable
  ASSERT_TRUE(r.completed()) << r.status;
  EXPECT_GE(expectSameBits(batchNumbers(r, base), calcRunSummary(r, base), "exo_only"), 8);
}

TEST(Streaming, AStreamedRunKeepsNoSeriesAndItsPreviewIsTheFiguresSamples) {
  const Scenario sc = loadScenario(kScenarios / "paper_scenario1.yaml");
  const double duration = 4.5;  // 4501 samples: the figures take every 3rd and the last
  const RunResult full = runController(sc, findControllerSpec(sc, "aitsmc"), duration);
  RecordPlan rec;
  rec.series = false;
  rec.previewPoints = kMaxPlotPoints;
  const RunResult streamed = runController(sc, findControllerSpec(sc, "aitsmc"), duration, rec);
  EXPECT_TRUE(streamed.series.t.empty());
  EXPECT_TRUE(streamed.series.exoQ.empty() && streamed.series.cuffForce.at(0).empty());
  EXPECT_EQ(streamed.series.cuffNames, full.series.cuffNames);
  EXPECT_EQ(streamed.metrics.samples(), 4501);
  const std::vector<std::size_t> idx = calcDecimation(full.series.t.size(), kMaxPlotPoints);
  ASSERT_EQ(streamed.preview.t.size(), idx.size());
  ASSERT_GT(idx.size(), 1000u);
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const std::size_t k = idx[i];
    ASSERT_EQ(streamed.preview.t[i], full.series.t[k]);
    ASSERT_EQ(streamed.preview.exoQ[i], full.series.exoQ[k]);
    ASSERT_EQ(streamed.preview.uApplied[i], full.series.uApplied[k]);
    ASSERT_EQ(streamed.preview.tauTrue[i], full.series.tauTrue[k]);
    ASSERT_EQ(streamed.preview.desiredQ[i], full.series.desiredQ[k]);
    ASSERT_EQ(streamed.preview.gainK2[i], full.series.gainK2[k]);
    ASSERT_EQ(streamed.preview.cuffForce[1][i], full.series.cuffForce[1][k]);
  }
  // The human's trace on disk gives the tracking deviation the series give.
  const fs::path dir = freshDir("trace");
  fs::create_directories(dir);
  RecordPlan ra, rb;
  ra.series = rb.series = false;
  ra.humanTrace = dir / "a.trace";
  rb.humanTrace = dir / "b.trace";
  const RunResult a = runController(sc, findControllerSpec(sc, "itsmc"), 1.0, ra);
  const RunResult b = runHumanOnly(sc, 1.0, rb);
  const RunResult fa = runController(sc, findControllerSpec(sc, "itsmc"), 1.0);
  const RunResult fb = runHumanOnly(sc, 1.0);
  const double ref = calcRmsDifference(fa.series.t, fa.series.humanQ, fb.series.humanQ);
  ASSERT_TRUE(calcTrackingDeviation(a, b).has_value());
  EXPECT_EQ(std::bit_cast<std::uint64_t>(*calcTrackingDeviation(a, b)), std::bit_cast<std::uint64_t>(ref));
  EXPECT_GT(ref, 0.0);
  // Runs of different lengths do not share their instants: no deviation.
  RecordPlan rc;
  rc.series = false;
  rc.humanTrace = dir / "c.trace";
  EXPECT_FALSE(calcTrackingDeviation(runHumanOnly(sc, 0.5, rc), a).has_value());
  fs::remove_all(dir);
}

/// The file's lines.
std::vector<std::string> linesOf(const fs::path& file) {
  std::istringstream in(readFile(file));
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(Streaming, TheOutputRateAndColumnsDecimateTheFileNotTheMetrics) {
  const fs::path full = freshDir("rate_full"), dec = freshDir("rate_dec");
  const std::vector<std::string> ctrl = {"itsmc"};
  CompareOptions opt;
  opt.controllers = ctrl;
  opt.duration = 0.8;
  opt.plots = false;
  opt.out = full;
  const CompareReport a = runCompare(loadScenario(kScenarios / "paper_scenario1.yaml"), opt, nullptr);
  opt.out = dec;
  const Scenario ds = loadScenario(kScenarios / "paper_scenario1.yaml",
                                   {"output.period=0.01", "output.columns=[exo_q, cuff_f, cuff_pressure]"});
  EXPECT_EQ(outputStride(ds), 10);
  const CompareReport b = runCompare(ds, opt, nullptr);
  // The metrics: every control instant in both.
  EXPECT_EQ(a.summary["controllers"]["itsmc"]["ISE"], b.summary["controllers"]["itsmc"]["ISE"]);
  EXPECT_EQ(a.summary["controllers"]["itsmc"]["cuffs"].dump(), b.summary["controllers"]["itsmc"]["cuffs"].dump());
  EXPECT_EQ(a.summary["controllers"]["itsmc"]["tracking_deviation"], b.summary["controllers"]["itsmc"]["tracking_deviation"]);
  EXPECT_EQ(b.summary["scenario"]["output"]["period"], 0.01);
  EXPECT_FALSE(a.summary["scenario"].contains("output"));  // unset: summary.json as before
  // The file: rows 0, 10, 20, ... of the full file, the chosen columns' cells.
  const CsvTable ft = readCsvTable(full / "itsmc.csv"), dt = readCsvTable(dec / "itsmc.csv");
  ASSERT_EQ(ft.rows.size(), 801u);
  ASSERT_EQ(dt.rows.size(), 81u);
  std::vector<int> picked;
  for (std::size_t c = 0; c < ft.header.size(); ++c) {
    const std::string& h = ft.header[c];
    const std::string n = h.substr(0, h.find(' '));
    const bool cuffF = n.rfind("cuff_", 0) == 0 && (n.ends_with("_fx") || n.ends_with("_fy") || n.ends_with("_fz"));
    if (c == 0 || n.rfind("exo_q_", 0) == 0 || cuffF || n.ends_with("_pressure"))
      picked.push_back(static_cast<int>(c));
  }
  ASSERT_EQ(dt.header.size(), picked.size());  // t, 5 angles, 3 cuffs x 3 forces, 3 pressures
  EXPECT_EQ(picked.size(), 1u + 5 + 9 + 3);
  for (std::size_t i = 0; i < picked.size(); ++i) EXPECT_EQ(dt.header[i], ft.header[static_cast<std::size_t>(picked[i])]);
  for (std::size_t r = 0; r < dt.rows.size(); ++r)
    for (std::size_t i = 0; i < picked.size(); ++i)
      ASSERT_EQ(dt.rows[r][i], ft.rows[10 * r][static_cast<std::size_t>(picked[i])]) << r << " " << dt.header[i];
  // A human_only.csv without exo columns keeps the human's groups only.
  EXPECT_EQ(linesOf(dec / "human_only.csv").front(), "t [s]");
  fs::remove_all(full);
  fs::remove_all(dec);
}

TEST(Streaming, TheCsvWriterFlushesItsBoundedBufferAndWritesAtomically) {
  const Scenario sc = loadScenario(kScenarios / "misaligned_cuff.yaml");
  const fs::path dir = freshDir("writer");
  auto writer = std::make_shared<CsvRunWriter>(dir / "itsmc.csv");
  RecordPlan rec;
  rec.sinks = {writer};
  const RunResult r = runController(sc, findControllerSpec(sc, "itsmc"), 3.0, rec);  // ~3 MB: flushed twice
  EXPECT_GT(writer->bytesWritten(), 2 * CsvRunWriter::kBufferBytes);
  EXPECT_EQ(readFile(dir / "itsmc.csv"), formatCsv(r));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);  // no temporary left
  // A run that throws before finish() leaves no file.
  {
    CsvRunWriter w(dir / "never.csv");
    w.begin(r.series.layout("itsmc"));
    w.add(r.series.sample(0));
  }
  EXPECT_FALSE(fs::exists(dir / "never.csv"));
  files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  fs::remove_all(dir);
}

TEST(Streaming, EveryColumnGroupTheLoaderTakesIsWritten) {
  const Scenario sc = loadScenario(kScenarios / "paper_scenario1.yaml");
  const RunResult r = runController(sc, findControllerSpec(sc, "itsmc"), 0.01);
  const RunLayout layout = r.series.layout("itsmc");
  auto cellsOf = [](const std::string& header) {
    std::vector<std::string> cells;
    std::stringstream in(header.substr(0, header.size() - 1));
    for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
    return cells;
  };
  std::vector<std::string> all = {"t [s]"};
  for (const std::string& g : outputColumnGroups()) {
    const std::vector<std::string> cells = cellsOf(formatCsvHeader(runColumnSpecs(layout, CsvColumns{{g}})));
    EXPECT_GT(cells.size(), 1u) << g;  // the group has columns
    EXPECT_EQ(cells.front(), "t [s]") << g;
    all.insert(all.end(), cells.begin() + 1, cells.end());
  }
  std::vector<std::string> whole = cellsOf(formatCsvHeader(runColumnSpecs(layout)));
  EXPECT_EQ(whole.size(), all.size());
  std::sort(all.begin(), all.end());
  std::sort(whole.begin(), whole.end());
  EXPECT_EQ(all, whole);  // the groups together are the whole header, each column once
}

TEST(Streaming, BadOutputKeysFailWithTheFileLineAndKey) {
  const std::string base = "duration: 1.0\n";
  auto error = [&](const std::string& text) {
    try {
      loadScenarioString(base + text, "out.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("output: {period: 0.0015}\n"),
            "out.yaml:2:18: key 'output.period': expected a whole multiple of control_period (0.001 s), got 0.0015 s");
  EXPECT_NE(error("output: {period: 0.0001}\n").find("out.yaml:2:18: key 'output.period': expected a number in"),
            std::string::npos);
  EXPECT_NE(error("output:\n  columns: [exo_q, cuff_forces]\n").find(
                "out.yaml:3:20: key 'output.columns[1]': unknown column group 'cuff_forces'; expected one of: exo_q,"),
            std::string::npos);
  EXPECT_NE(error("output: {columns: [exo_q, exo_q]}\n").find("key 'output.columns[1]': column group 'exo_q' listed twice"),
            std::string::npos);
  EXPECT_NE(error("output: {rate: 1}\n").find("out.yaml:2:10: key 'output.rate'"), std::string::npos);
  EXPECT_EQ(error("output: {period: 0.004, columns: [t, exo_q]}\n").find("unknown column group 't'") != std::string::npos,
            true);
  EXPECT_EQ(error("output: {period: 0.004, columns: [exo_q]}\n"), "no error");
}

}  // namespace
}  // namespace exo::scenarios
