#pragma once
/// The work behind each `exozero` subcommand. CLI11 lives only in main.cpp; these take parsed
/// options, print to stdout and return the exit code. They throw exo::Error on bad input.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"
#include "scenarios/format/scenario.h"

namespace exo::app {

int runInfo(bool json);

struct KinematicsOptions {
  std::string preset{"anatomical"};  ///< a kinematic preset or a FILE.urdf
  std::string qText{"0,0,0,0,0"};    ///< --q as given: one number per joint
  bool json{false};
};
int runKinematics(const KinematicsOptions& opt);
/// `exozero info --exo FILE.urdf [--json]`: the chain read from the file (docs/urdf.md).
int runUrdfInfo(const std::string& file, bool asJson);

/// `exozero export-urdf --exo anatomical [--subject S] [--upper-arm-length L] [--forearm-length L] --out F.urdf`:
/// the built-in exo as URDF (exo_model/urdf_export.h, docs/urdf.md "Exporting the built-in exo").
struct ExportUrdfOptions {
  std::string preset;                   ///< only "anatomical"
  std::string subject;                  ///< a subject spec whose segment lengths the exo takes; "" = the preset's
  std::optional<double> upperArmLength;  ///< [m], overrides the subject's
  std::optional<double> forearmLength;   ///< [m], overrides the subject's
  std::string out;
};
int runExportUrdf(const ExportUrdfOptions& opt);

struct ExoSimOptions {
  std::string preset{"seed-dh"};
  std::string exoFile;  ///< optional exo parameter YAML (overrides preset)
  Vector5 q{Vector5::Zero()};
  Vector5 qdot{Vector5::Zero()};
  double duration{3.0};
  double controlPeriod{0.001};
  std::string controller{"gravity"};  ///< none | gravity
  bool json{false};
};
int runExoSim(const ExoSimOptions& opt);

/// `exozero bench world`: the world's speed through the run path (see commands_bench.cpp).
struct BenchWorldOptions {
  bool json{false};
  bool quick{false};     ///< the default world over 2 s, rows of 0.5 s, no SUNDIALS or stiff-strap rows
  double duration{0};    ///< simulated seconds per row; 0 = 2 s (0.5 s with quick)
  std::string scenario;  ///< the default world's scenario; "" = scenarios/paper_scenario1.yaml
  bool defaultOnly{false};  ///< only the default world and its metric error, as JSON
  std::vector<std::string> sets;  ///< KEY=VALUE overrides of every benchmarked scenario (e.g. human.tendon=compliant)
};
int runBenchWorld(const BenchWorldOptions& opt);
/// `exozero bench mjcf`: the main job's default world as a MuJoCo MJCF model on stdout (for
/// bench/world_vs_mujoco.sh); straps, exo friction and the human's passive joints are custom
/// numerics the timing program applies in mjcb_passive.
struct BenchMjcfOptions {
  double stiffness{0};    ///< strap translational stiffness [N/m]; 0 = the scenario's cuffs
  std::string scenario;   ///< "" = scenarios/paper_scenario1.yaml
};
int runBenchMjcf(const BenchMjcfOptions& opt);

struct TrainArgs {
  std::string config;
  std::string out;     ///< default runs/train_<config stem>
  bool resume{false};
  int updates{0};      ///< > 0 overrides the config's
  int workers{0};      ///< > 0 overrides the config's
};
/// `exozero train`: returns 130 when interrupted (checkpoint saved), else 0.
int runTrain(const TrainArgs& a);

struct EvaluateArgs {
  std::string policy;                  ///< default policies/aitsmc_default.policy
  std::vector<std::string> scenarios;  ///< comma-separated on the command line
  int subjects{8};
  std::uint64_t seed{9000};
  bool noPresets{false};
  std::string controllers;             ///< comma-separated; default all six
  double duration{0};                  ///< > 0 overrides the scenarios'
  int threads{1};
  std::string out;
  bool keepSeries{false};              ///< --keep-series: out/series.h5
  int repeats{1};                      ///< --repeats K
  bool json{false};
};
/// `exozero evaluate`.
int runEvaluateCommand(const EvaluateArgs& a);

/// `exozero sweep` (commands_scenarios.cpp).
struct SweepCommandOptions {
  std::string scenario;
  std::vector<std::string> sets;         ///< --set KEY=VALUE, in order
  std::string subjects;                  ///< a count N (sampled with `seed`) or a subject list file
  std::uint64_t seed{1};                 ///< population seed for --subjects N
  int threads{1};
  std::string out;                       ///< output directory (checkpoints under out/checkpoints)
  std::vector<std::string> controllers;  ///< empty: the scenario's
  std::optional<double> duration;        ///< [s]
  std::vector<double> frequencies;       ///< [Hz]: sinusoid segments at each
  std::optional<double> threshold, cutoff;  ///< strap analysis [N], [Hz]
  bool resume{false};                    ///< require checkpoints to resume from
  bool keepSeries{false};                ///< --keep-series: out/series.h5
  int repeats{1};                        ///< --repeats K
  std::string outputPeriod;              ///< --output-period S (output.period of the kept series)
  bool json{false};
};
int runSweepCommand(const SweepCommandOptions& opt);

/// The scenario with --set overrides and the output options --output-period and
/// --output-format (overrides of output.period and output.format, reported as the option when a
/// value is bad; empty: not given).
scenarios::Scenario loadScenarioWithOutput(const std::string& file, std::vector<std::string> sets,
                                           const std::string& outputPeriod, const std::string& outputFormat);

/// `exozero faults` (commands_scenarios.cpp): the fault campaign.
struct FaultsCommandOptions {
  std::string scenario;
  std::vector<std::string> sets;
  std::string subjects;                  ///< empty: the scenario's subject; else as sweep's --subjects
  std::uint64_t seed{1};
  int threads{1};
  std::string out;                       ///< output directory (checkpoints under out/checkpoints)
  std::vector<std::string> controllers;  ///< empty: aitsmc, itsmc
  std::vector<std::string> kinds;        ///< empty: every kind
  std::vector<double> onsets;            ///< [s]; empty: 0.35 and 0.65 of the duration
  std::string cuff, joint;
  std::optional<double> duration;
  bool resume{false};
  bool json{false};
  bool noPlots{false};
};
int runFaultsCommand(const FaultsCommandOptions& opt);

/// `exozero analyze` (commands_scenarios.cpp).
struct AnalyzeCommandOptions {
  std::string dir;
  std::optional<double> threshold, cutoff;  ///< [N], [Hz]
  bool json{false};
  bool noPlots{false};
};
int runAnalyzeCommand(const AnalyzeCommandOptions& opt);

/// "0.4,0.4,-0.1,-0.1,0.1" -> Vector5; throws exo::Error naming `what`.
Vector5 parseVector5(const std::string& text, const std::string& what);

}  // namespace exo::app
