#pragma once
/// `exozero compare`: the listed controllers on the same scenario and subject, plus the human
/// alone (the transparency baseline); metrics, summary.json, one CSV per controller and a table
/// shaped like the paper's Tables 1-2 with the extra metrics.
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "scenarios/reports/run_csv.h"  // formatCsv
#include "scenarios/run/runner.h"
#include "scenarios/format/scenario.h"

namespace exo::scenarios {

struct CompareOptions {
  std::vector<std::string> controllers;  ///< empty: the scenario's list (all six by default)
  std::filesystem::path out;             ///< output directory; empty: write nothing
  std::optional<double> duration;        ///< [s], overrides the scenario's
  int threads{1};                        ///< runs in parallel (one world each)
  bool plots{true};                      ///< with `out`: figures in out/plots (scenarios/plots.h)
  bool report{true};                     ///< with `out`: out/report.html (scenarios/reports/report_html.h)
  bool keepRuns{false};                  ///< CompareReport::runs holds the runs (the Python API)
};

struct CompareReport {
  nlohmann::json summary;   ///< what summary.json holds
  std::string table;        ///< the printed table
  /// With CompareOptions::keepRuns: the human alone first, then the controllers in order.
  std::vector<RunResult> runs;
};

/// Metrics of one run against the human-only baseline, in the summary.json layout.
nlohmann::json calcRunSummary(const RunResult& run, const RunResult& humanOnly);
/// The human-only baseline's entry of summary.json: status, effort, tracking error, reserve
/// share, deviation from the intention, warnings.
nlohmann::json humanOnlySummary(const RunResult& humanOnly);
/// A controller's `params` (every effective parameter, numbers), `safety_params` and `tuning`
/// (the provenance of its defaults) for summary.json.
nlohmann::json describeController(const ControllerSpec& spec,
                                  const std::vector<std::string>& jointNames = {kJointNames.begin(), kJointNames.end()});
/// What each metric means (written into summary.json beside the numbers).
nlohmann::json metricDefinitions();
/// RMS over time of |q_human(run) - q_human(base)| [rad], from the two runs' whole series in
/// memory, else from their human traces on disk (RecordPlan::humanTrace); empty when neither
/// has both or the two runs do not share their control instants.
std::optional<double> calcTrackingDeviation(const RunResult& run, const RunResult& base);
/// The run CSV's stride in control periods: output.period / control_period (1 by default).
long outputStride(const Scenario& s);
/// A temporary directory for the human traces of a comparison's runs (removed when destroyed,
/// never committed), inside `out`'s temporary directory when set; empty for an exo-only scenario.
std::optional<AtomicDirectory> makeTraceScratch(const Scenario& s, const std::optional<AtomicDirectory>& out);

/// Runs everything; writes `out` atomically (a temporary directory renamed at the end) when set,
/// with the figures when `plots` (summary.json's "plots" says whether they were rendered).
/// `progress` (may be null) gets one line per finished run; a figure not rendered is one line
/// there (on stderr when null).
CompareReport runCompare(const Scenario& s, const CompareOptions& opt, std::ostream* progress);

}  // namespace exo::scenarios
