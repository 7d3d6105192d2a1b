// HDF5 time series (issue 33 items 3-4, scenarios/reports/series_h5.h): what a run streams into
// series.h5 is, to the last bit, the series the run holds in memory (runColumns), at every output
// stride and column selection, for co-simulations, an exo-only run and a URDF exo; a writer's
// chunk boundaries and awkward values survive; nothing is left behind by a writer that is not
// committed; bad files give one line naming the file and the object; a sweep's kept series are
// each job's runs, and survive a resume; analyze and the report page read an HDF5-only directory.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "human_model/population.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/experiments/evaluate.h"
#include "scenarios/experiments/sweep.h"
#include "scenarios/reports/analyze.h"
#include "scenarios/reports/run_columns.h"
#include "scenarios/reports/series_h5.h"
#include "scenarios/run/runner.h"

namespace exo::scenarios {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kScenarios = fs::path(EXOZERO_SOURCE_DIR) / "scenarios";

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_series_h5_{}_{}", name, ::getpid());
  fs::remove_all(d);
  return d;
}

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

/// Every kept row of `expected` (rows k = 0, stride, 2 stride, ...) equals `got` bit for bit,
/// column by column, names and units included.
void expectSameColumns(const std::vector<RunColumn>& expected, const std::vector<RunColumn>& got, std::size_t stride,
                       const std::string& what) {
  ASSERT_EQ(expected.size(), got.size()) << what;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    ASSERT_EQ(expected[i].name, got[i].name) << what;
    EXPECT_EQ(expected[i].unit, got[i].unit) << what << " " << got[i].name;
    const std::size_t n = (expected[i].values.size() + stride - 1) / stride;
    ASSERT_EQ(got[i].values.size(), n) << what << " " << got[i].name;
    std::size_t differ = 0;
    for (std::size_t k = 0; k < n; ++k) differ += sameBits(expected[i].values[k * stride], got[i].values[k]) ? 0 : 1;
    EXPECT_EQ(differ, 0u) << what << " " << got[i].name;
  }
}

/// The in-memory columns restricted to the groups written (output.columns) and in their order.
std::vector<RunColumn> selected(const std::vector<RunColumn>& all, const std::vector<RunColumn>& got) {
  std::vector<RunColumn> out;
  for (const auto& g : got)
    for (const auto& c : all)
      if (c.name == g.name) out.push_back(c);
  return out;
}

TEST(SeriesH5, EveryRunOfACompareIsItsInMemorySeriesToTheLastBit) {
  // Scenarios of every kind (a co-simulation with its six controllers, an exo-only run, a
  // four-joint URDF exo), output strides 1, 7 and 25 and a column selection.
  struct Case {
    const char* file;
    double duration;
    std::vector<std::string> sets;
    std::size_t stride;
  };
  const std::vector<Case> cases = {
      {"paper_scenario1.yaml", 0.6, {"output.format=hdf5"}, 1},
      {"paper_scenario2.yaml", 0.5, {"output.format=both", "output.period=0.007"}, 7},
      {"paper_scenario1_exo_only.yaml", 0.5, {"output.format=hdf5", "output.period=0.025"}, 25},
      {"urdf_shoulder_elbow_4dof.yaml", 0.4,
       {"output.format=hdf5", "output.columns=[tau_int_true, cuff_f, cuff_pressure]"}, 1},
  };
  for (const Case& c : cases) {
    const Scenario sc = loadScenario((kScenarios / c.file).string(), c.sets);
    const fs::path dir = freshDir("compare");
    CompareOptions o;
    o.duration = c.duration;
    o.out = dir;
    o.plots = false;
    o.report = false;
    o.keepRuns = true;
    o.threads = 2;
    const CompareReport rep = runCompare(sc, o, nullptr);
    const fs::path h5 = dir / kSeriesFile;
    ASSERT_TRUE(fs::exists(h5)) << c.file;
    EXPECT_EQ(fs::exists(dir / (rep.runs.back().controller + ".csv")), sc.writesCsv()) << c.file;
    EXPECT_EQ(h5TextAttribute(h5, "/", "format").value_or(""), kSeriesFormat);
    EXPECT_EQ(json::parse(h5TextAttribute(h5, "/", "summary").value()), json::parse(readFile(dir / "summary.json")))
        << c.file;
    std::set<std::string> groups;
    for (const auto& g : h5Children(h5, "/")) groups.insert(g);
    for (const RunResult& r : rep.runs) {
      if (r.series.t.empty()) {  // an exo-only scenario's baseline: nothing ran, nothing written
        EXPECT_FALSE(groups.count(r.controller)) << c.file << " " << r.controller;
        continue;
      }
      ASSERT_TRUE(groups.count(r.controller)) << c.file << " " << r.controller;
      const std::vector<RunColumn> got = readH5Columns(h5, r.controller);
      const std::vector<RunColumn> all = runColumns(r);
      const std::vector<RunColumn> expected = sc.outputColumns.empty() ? all : selected(all, got);
      if (!sc.outputColumns.empty()) {
        EXPECT_LT(got.size(), all.size()) << c.file;
      }
      expectSameColumns(expected, got, c.stride, fmt::format("{} {}", c.file, r.controller));
      EXPECT_EQ(h5TextAttribute(h5, r.controller, "run").value_or(""), r.controller);
    }
    fs::remove_all(dir);
  }
}

/// A run layout without an exo (the human alone): t, human_q, intended_q and the effort sums.
RunLayout humanLayout() { return RunLayout{"human_only", {}, {}}; }

TEST(SeriesH5, ChunkBoundariesAndAwkwardValuesSurvive) {
  // Lengths around the chunk (4096 rows), values of every kind a run can produce: NaN, +-inf,
  // subnormals, signed zeros, the largest doubles; random data otherwise.
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  const double awkward[] = {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::denorm_min(), -0.0, std::numeric_limits<double>::max(),
                            -std::numeric_limits<double>::lowest(), 1e-310};
  // The chunks are shuffled and deflated by our writer and decoded by HDF5's own filters on
  // reading: every compression level, no filter at all (0) among them.
  const fs::path dir = freshDir("chunks");
  for (const auto& [n, level] : {std::pair{std::size_t{0}, 1}, std::pair{std::size_t{1}, 1}, std::pair{std::size_t{4095}, 0},
                                 std::pair{std::size_t{4096}, 9}, std::pair{std::size_t{4097}, 1},
                                 std::pair{std::size_t{3 * 4096 + 11}, 4}, std::pair{std::size_t{2 * 4096}, 0}}) {
    const fs::path file = dir / fmt::format("n{}.h5", n);
    std::vector<std::vector<double>> expected;
    {
      H5SeriesFile h5(file);
      const auto sink = h5.runWriter("a/b", 1, 1e-3, {}, level);
      sink->begin(humanLayout());
      const auto specs = runColumnSpecs(humanLayout());
      expected.assign(specs.size(), {});
      for (std::size_t k = 0; k < n; ++k) {
        RunSample s;
        s.k = static_cast<long>(k);
        s.t = 1e-3 * static_cast<double>(k);
        for (int j = 0; j < 5; ++j) {
          s.humanQ[j] = k % 97 == static_cast<std::size_t>(j) ? awkward[(k / 97 + static_cast<std::size_t>(j)) % 8] : u(gen);
          s.desiredQ[j] = u(gen);
        }
        s.activationSq = u(gen);
        s.torqueActivationSq = k % 5 == 0 ? awkward[k % 8] : u(gen);
        s.reserveSq = u(gen);
        for (std::size_t i = 0; i < specs.size(); ++i) expected[i].push_back(columnValue(s, specs[i]));
        sink->add(s);
      }
      sink->finish();
      h5.commit();
    }
    const auto got = readH5Columns(file, "a/b");
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].values.size(), n) << got[i].name << " level " << level;
      for (std::size_t k = 0; k < n; ++k)
        ASSERT_TRUE(sameBits(got[i].values[k], expected[i][k])) << got[i].name << " " << k << " level " << level;
    }
    // The table form (the report page's and analyze's reader) keeps the rows asked for.
    const CsvTable t = readH5Table(file, "a/b", [](std::size_t k, double) { return k % 1000 == 3; });
    EXPECT_EQ(t.totalRows, n);
    ASSERT_EQ(t.rows.size(), n > 3 ? (n - 4) / 1000 + 1 : 0);
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      EXPECT_EQ(t.index[r], 1000 * r + 3);
      EXPECT_TRUE(sameBits(t.rows[r][1], expected[1][t.index[r]]));
    }
    EXPECT_EQ(t.header.front(), "t [s]");
    EXPECT_EQ(scanH5Table(file, "a/b").rows, n);
  }
  fs::remove_all(dir);
}

TEST(SeriesH5, TextAttributesOfAnySizeRoundTrip) {
  const fs::path dir = freshDir("attrs");
  const fs::path file = dir / "a.h5";
  std::string big(3 << 20, 'x');  // 3 MiB, beyond an object header's 64 KiB
  for (std::size_t i = 0; i < big.size(); i += 101) big[i] = static_cast<char>('a' + i % 26);
  {
    H5SeriesFile h5(file);
    h5.setAttribute("/", "summary", big);
    h5.setAttribute("/", "empty", std::string());
    h5.setAttribute("/", "utf8", "phase \xc2\xb0 and \xce\xbc");
    h5.setAttribute("/", "summary", big + "!");  // replaced, not added twice
    h5.commit();
  }
  EXPECT_EQ(h5TextAttribute(file, "/", "summary").value(), big + "!");
  EXPECT_EQ(h5TextAttribute(file, "/", "empty").value(), "");
  EXPECT_EQ(h5TextAttribute(file, "/", "utf8").value(), "phase \xc2\xb0 and \xce\xbc");
  EXPECT_FALSE(h5TextAttribute(file, "/", "absent").has_value());
  fs::remove_all(dir);
}

TEST(SeriesH5, AnUncommittedFileLeavesNothingAndBadFilesSayWhatIsWrong) {
  const fs::path dir = freshDir("atomic");
  {
    H5SeriesFile h5(dir / "x.h5");
    const auto sink = h5.runWriter("run", 1, 1e-3);
    sink->begin(humanLayout());
    RunSample s;
    sink->add(s);
    // Neither finished nor committed: the run threw.
  }
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
  EXPECT_TRUE(fs::is_empty(dir)) << "a temporary file was left behind";

  writeFileAtomically(dir / "not.h5", "plain text\n");
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { readH5Columns(dir / "not.h5", "itsmc"); }), (dir / "not.h5").string() + ": not an HDF5 file");
  EXPECT_NE(message([&] { readH5Columns(dir / "missing.h5", "itsmc"); }).find("missing.h5: no such file"), std::string::npos);
  {
    H5SeriesFile h5(dir / "y.h5");
    h5.commit();
  }
  const std::string m = message([&] { readH5Columns(dir / "y.h5", "itsmc"); });
  EXPECT_NE(m.find("y.h5: no group 'itsmc'"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos);
  EXPECT_NE(message([&] { (void)loadScenario((kScenarios / "paper_scenario1.yaml").string(), {"output.format=parquet"}); })
                .find("expected csv, hdf5 or both, got 'parquet'"),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(SeriesH5, ASweepKeepsEveryJobsRunsAndAResumeKeepsThem) {
  const Scenario sc = loadScenario((kScenarios / "paper_scenario1.yaml").string(), {"output.period=0.005"});
  const human::PopulationSampler sampler(3);
  const std::vector<human::HumanParams> subjects = {sampler.sample(0), sampler.sample(1), sampler.sample(2)};
  const fs::path dir = freshDir("sweep");
  SweepOptions o;
  o.controllers = {"itsmc", "smc"};
  o.duration = 0.5;
  o.threads = 2;
  o.checkpointDir = dir / "checkpoints";
  o.seriesFile = dir / kSeriesFile;
  auto sweep = [&] {
    const auto jobs = runSweep(sc, subjects, o);
    const SweepReport rep = makeSweepReport(sc, jobs, json::object());
    writeSweepSeries(o, jobs, rep.summary);
    return jobs;
  };
  const auto jobs = sweep();
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_TRUE(fs::is_empty(dir / "checkpoints" / "series")) << "the jobs' files are merged, then removed";
  const fs::path h5 = o.seriesFile;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    EXPECT_EQ(jobs[j].seriesGroup, subjects[j].name);
    EXPECT_EQ(h5Children(h5, jobs[j].seriesGroup), (std::vector<std::string>{"human_only", "itsmc", "smc"}));
    EXPECT_EQ(h5TextAttribute(h5, jobs[j].seriesGroup, "fingerprint").value_or(""), jobs[j].fingerprint);
  }
  // A job's kept runs are the runs of that subject on its own, to the last bit (every 5th sample).
  CompareOptions c;
  c.controllers = o.controllers;
  c.duration = o.duration;
  c.keepRuns = true;
  const CompareReport alone = runCompare(withSubject(sc, subjects[1]), c, nullptr);
  for (const RunResult& r : alone.runs)
    expectSameColumns(runColumns(r), readH5Columns(h5, jobs[1].seriesGroup + "/" + r.controller), 5, r.controller);

  // A resume: job 1's checkpoint is gone and runs again; jobs 0 and 2 come from the checkpoints
  // and their series from the merged file.
  const auto before = readH5Columns(h5, jobs[2].seriesGroup + "/itsmc");
  fs::remove(dir / "checkpoints" / "job_00001.json");
  const auto again = sweep();
  EXPECT_TRUE(again[0].resumed && !again[1].resumed && again[2].resumed);
  expectSameColumns(before, readH5Columns(h5, jobs[2].seriesGroup + "/itsmc"), 1, "resumed job 2");
  for (const RunResult& r : alone.runs)
    expectSameColumns(runColumns(r), readH5Columns(h5, jobs[1].seriesGroup + "/" + r.controller), 5, "rerun " + r.controller);
  // Without the merged file a checkpointed job's series are missing: the job runs again.
  fs::remove(h5);
  const auto third = sweep();
  EXPECT_FALSE(third[0].resumed || third[1].resumed || third[2].resumed);
  EXPECT_EQ(h5Children(h5, "/").size(), 3u);
  fs::remove_all(dir);
}

TEST(SeriesH5, AnEvaluationKeepsEveryScenarioAndSubjectsRuns) {
  const fs::path dir = freshDir("evaluate");
  EvaluateOptions o;
  o.scenarios = {kScenarios / "paper_scenario1.yaml", kScenarios / "elbow_sinusoid_1hz.yaml"};
  o.sampledSubjects = 2;
  o.seed = 9000;
  o.presets = false;
  o.controllers = {"itsmc"};
  o.duration = 0.4;
  o.threads = 2;
  o.out = dir;
  o.keepSeries = true;
  runEvaluate(o, nullptr);
  const fs::path h5 = dir / kSeriesFile;
  EXPECT_EQ(h5Children(h5, "/"), (std::vector<std::string>{"paper_scenario1", "elbow_sinusoid_1hz"}));
  const human::PopulationSampler sampler(9000);
  for (const char* scenario : {"paper_scenario1", "elbow_sinusoid_1hz"}) {
    const std::vector<std::string> subjects = h5Children(h5, scenario);
    ASSERT_EQ(subjects.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      const human::HumanParams p = sampler.sample(i);
      ASSERT_EQ(subjects[i], p.name);
      const std::string group = fmt::format("{}/{}", scenario, p.name);
      EXPECT_EQ(h5Children(h5, group), (std::vector<std::string>{"human_only", "itsmc"}));
      EXPECT_TRUE(fs::exists(dir / h5TextAttribute(h5, group, "job_file").value()));
      // The kept run is that subject's run of the scenario on its own, to the last bit.
      CompareOptions c;
      c.controllers = {"itsmc"};
      c.duration = o.duration;
      c.keepRuns = true;
      const Scenario sc = withSubject(loadScenario((kScenarios / (std::string(scenario) + ".yaml")).string()), p);
      const CompareReport alone = runCompare(sc, c, nullptr);
      for (const RunResult& r : alone.runs) expectSameColumns(runColumns(r), readH5Columns(h5, group + "/" + r.controller), 1, group);
    }
  }
  EXPECT_FALSE(fs::exists(dir / "jobs" / "s0_0.h5")) << "merged, then removed";
  // Resumed: every job from its file, its series from the merged file.
  const auto before = readH5Columns(h5, fmt::format("elbow_sinusoid_1hz/{}/itsmc", sampler.sample(1).name));
  fs::remove(dir / "jobs" / "s1_0.json");
  runEvaluate(o, nullptr);
  expectSameColumns(before, readH5Columns(h5, fmt::format("elbow_sinusoid_1hz/{}/itsmc", sampler.sample(1).name)), 1, "resumed");
  fs::remove_all(dir);
}

TEST(SeriesH5, AnalyzeOfAKeptSweepAtOtherSettingsEqualsASweepRunAtThem) {
  // A frequency sweep (the impedance path, groups named by frequency) kept at full rate, analysed
  // afterwards at another threshold and cut-off, against the same sweep run at those settings.
  const Scenario sc = loadScenario((kScenarios / "elbow_sinusoid_1hz.yaml").string());
  const human::PopulationSampler sampler(11);
  const std::vector<human::HumanParams> subjects = {sampler.sample(0), sampler.sample(1)};
  auto sweepInto = [&](const fs::path& dir, double threshold, double cutoff, bool keep) {
    SweepOptions o;
    o.controllers = {"itsmc"};
    o.duration = 2.5;
    o.threads = 2;
    o.frequencies = {0.8, 1.6};
    o.analysis.threshold = threshold;
    o.analysis.cutoff = cutoff;
    o.checkpointDir = dir / "checkpoints";
    if (keep) o.seriesFile = dir / kSeriesFile;
    const auto jobs = runSweep(sc, subjects, o);
    json info = {{"threshold", threshold}, {"cutoff", cutoff}, {"frequencies", o.frequencies}};
    if (keep) info["series"] = {{"file", kSeriesFile}};
    const SweepReport rep = makeSweepReport(sc, jobs, info);
    writeFileAtomically(dir / "summary.json", rep.summary.dump(2) + "\n");
    if (keep) writeSweepSeries(o, jobs, rep.summary);
    return jobs;
  };
  const fs::path kept = freshDir("kept"), fresh = freshDir("fresh");
  const auto jobs = sweepInto(kept, 10, 5, true);
  EXPECT_EQ(jobs[1].seriesGroup, subjects[0].name + "_1.6Hz");
  sweepInto(fresh, 4, 2.5, false);
  AnalyzeOptions a;
  a.write = false;
  const json reference = analyzeDirectory(fresh, a).result;
  a.threshold = 4;
  a.cutoff = 2.5;
  const json again = analyzeDirectory(kept, a).result;
  EXPECT_EQ(again.value("from_series", ""), kSeriesFile);
  EXPECT_EQ(again.at("distributions"), reference.at("distributions"));
  EXPECT_EQ(again.at("impedance"), reference.at("impedance"));
  EXPECT_EQ(again.at("threshold"), reference.at("threshold"));
  // Without kept series other settings are refused, naming the way out.
  a.threshold = 7;
  try {
    analyzeDirectory(fresh, a);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("(or with --keep-series)"), std::string::npos) << e.what();
  }
  fs::remove_all(kept);
  fs::remove_all(fresh);
}

TEST(SeriesH5, AnalyzeReadsAnHdf5OnlyDirectoryAsItReadsTheCsvs) {
  // The same run written twice, as CSV and as HDF5: the strap analysis agrees to the CSV's nine
  // significant digits (its only difference: the CSV rounds).
  const fs::path csvDir = freshDir("analyze_csv"), h5Dir = freshDir("analyze_h5");
  for (const auto& [dir, format] : {std::pair{csvDir, "csv"}, std::pair{h5Dir, "hdf5"}}) {
    const Scenario sc = loadScenario((kScenarios / "elbow_sinusoid_1hz.yaml").string(),
                                     {std::string("output.format=") + format});
    CompareOptions o;
    o.controllers = {"itsmc", "passivity"};
    o.duration = 2.5;
    o.out = dir;
    o.plots = false;
    runCompare(sc, o, nullptr);
  }
  EXPECT_FALSE(fs::exists(h5Dir / "itsmc.csv"));
  EXPECT_TRUE(fs::exists(h5Dir / "report.html"));
  AnalyzeOptions a;
  a.write = false;
  const json x = analyzeDirectory(csvDir, a).result, y = analyzeDirectory(h5Dir, a).result;
  int compared = 0;
  for (const auto& [ctrl, cuffs] : x.at("controllers").items())
    for (const auto& [cuff, m] : cuffs.items())
      for (const char* key : {"rms", "peak", "hf_share"}) {
        const double a1 = m.at(key).get<double>(), b1 = y["controllers"][ctrl][cuff].at(key).get<double>();
        EXPECT_NEAR(a1, b1, 1e-7 * std::abs(a1) + 1e-9) << ctrl << " " << cuff << " " << key;
        ++compared;
      }
  EXPECT_GE(compared, 2 * 3);  // two controllers, at least one cuff, three metrics
  fs::remove_all(csvDir);
  fs::remove_all(h5Dir);
}

}  // namespace
}  // namespace exo::scenarios
