#pragma once
/// `exozero evaluate`: every controller on held-out subjects (sampled with a seed the policy
/// never saw, plus the four presets) and a list of scenarios; per-controller distributions of
/// the metrics, paired differences against aitsmc and the number of subjects each controller
/// wins. The honest test of the trained gain policy (issue #9).
///
/// summary.json (and --json):
///   scenarios.<scenario>.controllers.<name>.<metric>.{mean, sd, min, max, values[]}
///   scenarios.<scenario>.controllers.<name>.<metric>.finished.{mean, sd, n}  over the subjects on
///                                       which every compared run finished (what the table shows)
///   scenarios.<scenario>.controllers.<name>.{stops, runs_not_ok, params, safety_params, tuning}
///   scenarios.<scenario>.complete_subjects  subjects on which every compared run finished
///   scenarios.<scenario>.paired.<name>.<metric>.{diff_mean, diff_sd, aitsmc_lower, n, ci95,
///                                       wilcoxon_p, wilcoxon_exact, finished} (aitsmc - name; ci95 =
///                                       [lo, hi], the 95 % percentile-bootstrap interval of the
///                                       mean difference, 10 000 resamples, seed 1; wilcoxon_p the
///                                       two-sided signed-rank p-value, core/statistics.h; finished
///                                       holds the same over the subjects where both finished);
///                                       .ISE_outcome.{aitsmc_wins, aitsmc_losses,
///                                       ties, aitsmc_not_finished, other_not_finished}: a stop loses
///   scenarios.<scenario>.wins.<name>    subjects on which <name> has the lowest ISE among the runs
///                                       that finished
///   scenarios.<scenario>.paper          the paper's ISE reductions beside ours (ratios only)
///   controllers.<name>.<metric>.{mean, sd} over every (scenario, subject) pair
///   subjects[]                          who was evaluated (name, source)
/// Metrics: ISE, ITSE, ACM, CE, chattering (scenarios/compare.h definitions), cuff_rms (mean
/// over cuffs of the RMS cuff force) [N], cuff_peak (max over cuffs) [N], effort_ratio and
/// tracking_ratio (transparency: with exo / the same human alone).
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "human_model/human_params.h"

namespace exo::scenarios {

struct EvaluateOptions {
  std::filesystem::path policy;                     ///< empty: policies/aitsmc_default.policy
  std::vector<std::filesystem::path> scenarios;
  int sampledSubjects{8};                           ///< from PopulationSampler(seed)
  std::uint64_t seed{9000};                         ///< held out: training uses 1000, validation 5000
  bool presets{true};                               ///< also male50, female50, female05, male95
  std::vector<human::HumanParams> extraSubjects;    ///< e.g. from a subjects file
  std::vector<std::string> controllers{"none", "gravity", "smc", "itsmc", "passivity", "aitsmc"};
  std::optional<double> duration;                   ///< [s]; default each scenario's
  int threads{1};
  /// Output directory: summary.json and, per finished (scenario, subject), jobs/*.json written
  /// atomically, so an interrupted evaluation resumes where it stopped. Empty: nothing written.
  std::filesystem::path out;
  /// Distributed runs (`mpirun -np N exozero evaluate`): with shardCount > 1 only the jobs k
  /// (scenario-major, subject-minor) with k % shardCount == shardRank run, into out/jobs
  /// (required), and the report is empty. Rank 0 then runs the evaluation again unsharded:
  /// every job loads from its file, so the numbers are those of one process.
  int shardRank{0};
  int shardCount{1};
  /// `--keep-series` (needs `out`): every job's runs, at each scenario's output rate, to
  /// out/jobs/s<S>_<J>.h5, merged at the end into out/series.h5, one group per scenario and
  /// subject (`<scenario>/<subject source>/<run>`; scenarios/reports/series_h5.h).
  bool keepSeries{false};
  /// `--repeats K`: each (scenario, subject) runs K times with the human's motor noise reseeded
  /// (Scenario::trial = r; out/jobs/s<S>_<J>_r<R>.json for r > 0). The statistics are over the
  /// subjects, each the mean of its repeats; each metric gains `within_subject_sd`, and each
  /// paired difference its `within_subject_sd` and `smaller_than_variability`.
  int repeats{1};
};

struct EvaluateReport {
  nlohmann::json summary;
  std::string table;
};

EvaluateReport runEvaluate(const EvaluateOptions& options, std::ostream* progress);

/// The metric names of the report, in table order.
const std::vector<std::string>& evaluateMetrics();

/// A run finished when it ran to the end under its controller (status "ok"): no protective
/// stop, no failure. `job` is one jobs/*.json record: {"metrics": {<controller>: {"status", ...}}}.
bool finished(const nlohmann::json& job, const std::string& controller);

/// Paired outcome of controller a against b over the jobs (lower metric wins). A run that did not
/// finish (protective stop or failure) loses against one that did; two unfinished runs tie.
struct PairedOutcome {
  int wins{0}, losses{0}, ties{0};    ///< from a's side
  int notFinishedA{0}, notFinishedB{0};
};
PairedOutcome comparePaired(const std::vector<nlohmann::json>& jobs, const std::string& a, const std::string& b,
                            const std::string& metric);

}  // namespace exo::scenarios
