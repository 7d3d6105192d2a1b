#pragma once
/// One scenario over a list of subjects (a population sweep), in worker threads, deterministic:
/// every (subject, frequency) job builds its own worlds, so the numbers do not depend on the
/// thread count or on the order jobs finish. Behind `exozero sweep`; `exozero evaluate` reuses it.
///
/// A job runs the human alone (the transparency baseline) and each controller, and keeps their
/// summaries (calcRunSummary, without wall times) and strap analyses (analyzeRun), not the series.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "human_model/human_params.h"
#include "scenarios/format/scenario.h"
#include "scenarios/reports/strap_analysis.h"
#include "scenarios/reports/subject_features.h"

namespace exo::scenarios {

struct SweepOptions {
  std::vector<std::string> controllers;  ///< empty: the scenario's list
  int threads{1};                        ///< worker threads, in [1, 64]
  std::optional<double> duration;        ///< [s], overrides the scenario's
  /// Non-empty: each subject runs once per frequency, with every sinusoid task segment at that
  /// frequency [Hz] (the apparent-impedance sweep).
  std::vector<double> frequencies;
  /// `--repeats K`: each (subject, frequency) runs K times, repeat r with the human's motor
  /// noise reseeded (Scenario::trial = r; the sensors and model errors are the seed's), so a
  /// controller's result per subject is a distribution. Without motor noise
  /// (human.motor_noise 0, the default) the repeats are identical.
  int repeats{1};
  StrapAnalysisOptions analysis;
  /// Non-empty: each finished job is written there atomically (job_NNNNN.json); a job whose
  /// file exists with the same fingerprint is loaded instead of run (resume). A file with another
  /// fingerprint is an error (a different sweep).
  std::filesystem::path checkpointDir;
  /// Called after each job (from a worker thread, serialised): jobs done, total, how many were
  /// loaded from checkpoints.
  std::function<void(std::size_t done, std::size_t total, std::size_t resumed)> progress;
  /// Distributed runs (`mpirun -np N exozero sweep`): with shardCount > 1 only the pending jobs
  /// j with j % shardCount == shardRank run, into checkpointDir (required); the others stay
  /// pending with null records. Rank 0 then runs the sweep again unsharded: every job loads
  /// from its checkpoint, so the numbers are those of one process.
  int shardRank{0};
  int shardCount{1};
  /// `--keep-series`: every job's runs (the human alone and each controller) are written, at the
  /// scenario's output rate and columns, to checkpointDir/series/job_NNNNN.h5 (required:
  /// checkpointDir), and writeSweepSeries merges them into this file, one group per job
  /// (SweepJob::seriesGroup). A resumed job whose series are in neither runs again.
  std::filesystem::path seriesFile;
};

struct SweepJob {
  std::size_t subject{0};              ///< index into the subject list
  std::optional<double> frequency;     ///< [Hz] when SweepOptions::frequencies is set
  int repeat{0};                       ///< in [0, SweepOptions::repeats)
  /// {"subject": subjectFeatures, "frequency", "human_only": {status, effort, tracking_error},
  ///  "controllers": {NAME: calcRunSummary(...) without wall_time, + "strap_analysis"}}
  nlohmann::json record;
  bool resumed{false};                 ///< loaded from a checkpoint
  std::string fingerprint;             ///< the job's identity (its checkpoint's)
  /// With SweepOptions::seriesFile: the job's group there, the subject's name (with the
  /// frequency, "male50_1.5Hz"; "job_00007_male50" when an earlier job has the name).
  std::string seriesGroup;
};

/// The jobs in order: subject-major, then frequency, then repeat.
std::vector<SweepJob> runSweep(const Scenario& s, const std::vector<human::HumanParams>& subjects,
                               const SweepOptions& opt);

/// Merges the jobs' series files into SweepOptions::seriesFile (scenarios/reports/series_h5.h
/// mergeSeriesParts) with the sweep's summary; returns its size in bytes.
std::uint64_t writeSweepSeries(const SweepOptions& opt, const std::vector<SweepJob>& jobs,
                               const nlohmann::json& summary);

/// What `exozero sweep` writes: summary.json (the scenario, the sweep settings in `info`, per
/// controller the distribution of every metric over the jobs, and every job's record),
/// subjects.csv (one row per job and controller) and the printed table.
struct SweepReport {
  nlohmann::json summary;
  std::string csv, table;
};
SweepReport makeSweepReport(const Scenario& s, const std::vector<SweepJob>& jobs, const nlohmann::json& info);

/// The metrics summarised per controller, as JSON pointers into a controller's record
/// ("/ISE", "/cuffs/forearm/rms", "/strap_analysis/forearm/hf_share", ...), with their units.
std::vector<std::pair<std::string, std::string>> sweepMetricPointers(const std::vector<std::string>& cuffs);

/// The scenario of one job: the subject set, with a frequency each sinusoid segment at it, and
/// the repeat as its trial.
Scenario makeJobScenario(const Scenario& s, const human::HumanParams& subject, std::optional<double> frequency,
                         int repeat = 0);

/// The spread of a metric over the repeats of a sweep with SweepOptions::repeats > 1, per
/// controller: `within_subject_sd` = sqrt of the mean over (subject, frequency) groups of the
/// sample variance over their repeats (the human's and the sensors' trial-to-trial
/// variability), `between_subject_sd` = the sample SD of the groups' means, `groups`.
nlohmann::json repeatVariability(const std::vector<SweepJob>& jobs, const std::string& controller,
                                 const std::string& pointer);

}  // namespace exo::scenarios
