#pragma once
/// `exozero tune`: the best fixed parameters of a baseline controller (smc, itsmc, passivity, and
/// the fixed-gain itsmc inside aitsmc) by one protocol for all of them (issue 15 item 4,
/// docs/architecture.md "Design decisions"): the same objective, the same budget, the same training population.
///
/// Objective (minimised): J = mean over the training runs (every training subject x every
/// training scenario, each scenario's own realistic defaults for sensors and nominal-model
/// errors) of ISE(E) + w_CE CE + w_ch chattering, a run that does not finish with status ok
/// (protective stop, divergence, integrator failure, evaluation limit, human off intention)
/// counting `failurePenalty` instead.
///
/// Search: CMA-ES (learning/cmaes.h) with IPOP restarts on coordinates made from every tunable
/// field of the controller's registry table (tuneSpace): log for positive scales, log(K3 - 1)
/// for K3, linear (4 units across the box) for bounded fractions; each coordinate is confined to
/// its search box by reflection, so no evaluated value ever lies outside the box and none is
/// clamped (the K1..K3 boxes end at the controller's safety bounds k1_max..k3_max, which would
/// otherwise clamp the fixed gains). Per-joint fields: one log factor on the start profile
/// (`shared`, default) or one coordinate per joint (`free`).
///
/// Over MPI (TuneOptions::comm) the runs of a generation are shared among the ranks; the numbers
/// are those of one process.
///
/// Evaluation 0 is the start point (the registry defaults); then generations of lambda
/// candidates, each generation's runs in parallel (`threads`; the result does not depend on it).
/// The budget is exact: the last generation is cut to what remains. After every generation
/// OUT/tune_state.json is written atomically (the search state bit for bit and every evaluated
/// point); a rerun with the same options resumes from it and ends bit-identical to an
/// uninterrupted run. At the end OUT/tune.json (the report) and OUT/tuned.json (the tuned values
/// with their provenance, in the format of control/tuned/<controller>.json) are written.
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/param_table.h"
#include "learning/communicator.h"

namespace exo::scenarios {

enum class PerJointMode { kShared, kFree };

struct TuneOptions {
  std::string controller{"itsmc"};                 ///< smc | itsmc | aitsmc | passivity
  std::vector<std::filesystem::path> scenarios;    ///< training scenarios
  /// Training subjects: `subjects` sampled by the population sampler with `subjectSeed`
  /// (subject i = sample:SEED:i), unless `subjectList` names them (presets, sample:S:I, .yaml).
  int subjects{8};
  std::uint64_t subjectSeed{1000};
  std::vector<std::string> subjectList;
  double duration{4.0};          ///< [s] per run
  double ceWeight{1e-3};         ///< w_CE [1/(N^2 m^2)] -> J in N^2 m^2 s
  double chatteringWeight{1e-3}; ///< w_ch [N m s]
  double failurePenalty{1e6};    ///< cost of a run that does not end ok
  int maxEvaluations{200};       ///< objective evaluations, the start point included
  int threads{2};
  std::uint64_t seed{1};         ///< CMA-ES sampling stream
  double sigma0{0.5};            ///< initial CMA-ES step [coordinate units]
  int lambda{0};                 ///< CMA-ES population; 0 = 4 + floor(3 ln n)
  PerJointMode perJoint{PerJointMode::kShared};
  std::filesystem::path out;     ///< tune_state.json, tune.json, tuned.json; empty: nothing written
  std::string command;           ///< the command line, for the provenance record
  std::string commit;            ///< the source's git commit, for the provenance record
  /// Distributed runs (`mpirun -np N exozero tune`): every rank runs the runs k of each generation
  /// with k % size == rank, the costs are summed over the ranks (each run's numbers come from one
  /// rank, the others add zeros), and every rank then takes the same CMA-ES step, so the search is
  /// the one of a single process. Only rank 0 writes files and prints. Null: one process.
  learning::Communicator* comm{nullptr};
  /// In-process interruption (tests): return after this many generations of this call, with the
  /// state saved, as a kill after that generation's checkpoint would. 0 = run to the budget.
  int stopAfterGenerations{0};
};

/// One coordinate of the search.
struct TuneCoordinate {
  std::string key;               ///< registry field
  int joint{-1};                 ///< -1: scalar field or shared factor of a per-joint field
  std::string scale;             ///< log | log_above_one | linear | shared_log | shared_log_above_one
  double lo{0}, hi{0};           ///< box of the coordinate
  double start{0};               ///< coordinate of the start point
};

/// The search space of a controller: every tunable field of its registry table. Throws for a
/// controller that has no fixed parameters to tune.
std::vector<TuneCoordinate> tuneSpace(const std::string& controller, PerJointMode mode);
/// The parameter values of a point of the space (inside the boxes; per-joint fields as 5 values).
control::ParamValues tuneValues(const std::string& controller, const std::vector<TuneCoordinate>& space,
                                const std::vector<double>& coordinates);

struct TuneResult {
  control::ParamValues best;
  double bestObjective{0};
  double startObjective{0};
  int evaluations{0};            ///< points evaluated in all (the start point included)
  int simulated{0};              ///< points simulated in this call
  bool complete{false};          ///< the budget is spent (false after stopAfterGenerations)
  nlohmann::json report;         ///< what tune.json holds
  nlohmann::json tuned;          ///< what tuned.json holds
};

TuneResult runTune(const TuneOptions& options, std::ostream* progress);

/// The commit HEAD points to in the git work tree containing `dir` (read from .git, no git
/// program needed); "unknown" outside one.
std::string gitCommitOf(const std::filesystem::path& dir);

}  // namespace exo::scenarios
