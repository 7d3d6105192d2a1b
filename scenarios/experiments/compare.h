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
/// One CSV with units in the header.
std::string formatCsv(const RunResult& run);

/// Runs everything; writes `out` atomically (a temporary directory renamed at the end) when set,
/// with the figures when `plots` (summary.json's "plots" says whether they were rendered).
/// `progress` (may be null) gets one line per finished run; a figure not rendered is one line
/// there (on stderr when null).
CompareReport runCompare(const Scenario& s, const CompareOptions& opt, std::ostream* progress);

}  // namespace exo::scenarios
