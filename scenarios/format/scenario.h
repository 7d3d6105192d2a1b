#pragma once
/// A scenario file (docs/architecture.md "The run path") read into plain data. The loader is the only code here
/// that opens files; the runner takes a Scenario. Every key, its unit and default: README.md
/// ("Scenario files") and the comments of scenarios/paper_scenario1.yaml.
#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/param_table.h"
#include "exo_model/exo_params.h"
#include "exo_model/nominal_model.h"
#include "exo_model/urdf_exo.h"
#include "core/types.h"
#include "coupling/coupling_params.h"
#include "coupling/faults.h"
#include "human_model/human_params.h"
#include "scenarios/format/motion_file.h"

namespace exo {
class YamlView;
}  // namespace exo

namespace exo::scenarios {

/// One segment of the human's intended motion (human_model IntendedMotion).
struct TaskSegment {
  enum class Kind { kHold, kReach, kSinusoid, kRecorded };
  Kind kind{Kind::kHold};
  double duration{1.0};               ///< [s]
  Vector5 target{Vector5::Zero()};    ///< reach: target posture [rad]
  int joint{3};                       ///< sinusoid: joint index (convention order)
  double amplitude{0.0};              ///< sinusoid: [rad]
  double frequency{0.0};              ///< sinusoid: [Hz]
  /// recorded: the samples (read from a motion file or given inline), times from 0.
  std::shared_ptr<const RecordedMotion> recorded;
  std::string source;                 ///< recorded: the file it came from ("" inline)
};

/// A force applied to a body: three expression strings in t for the ground-frame components [N].
struct DisturbanceSpec {
  std::string body{"human_hand"};        ///< see coupling::ExternalLoadSite
  Vector3 point{Vector3::Zero()};        ///< application point in the body frame [m]
  std::array<std::string, 3> force{"0", "0", "0"};  ///< F_x, F_y, F_z in ground [N]
};

struct ControllerSpec {
  std::string name;
  control::ParamValues params;   ///< controller parameters (registry defaults for the rest)
  control::ParamValues safety;   ///< safety-layer parameters
  /// aitsmc only: the gain policy file (relative paths are relative to the scenario file);
  /// "" = policies/aitsmc_default.policy when it exists and its pins match, else the fixed
  /// gains; "fixed" = the fixed gains k1, k2, k3.
  std::string policy;
  /// Where `policy` was set ("FILE:LINE:COL: key 'controllers[1].policy'"; "" if not from a
  /// file): an unreadable policy file's error starts with it.
  std::string policyKey{};
};

/// The paper's numbers for one controller (Tables 1-2), for relative comparisons only.
struct PaperRow {
  std::string label;             ///< the paper's row label
  double ise{0}, itse{0}, ce{0}, acm{0};
};

/// What is simulated: the exo worn by the human (straps, muscles, motor control) or the exo alone
/// with the disturbances on exo bodies (the paper replayed as printed, docs/architecture.md "The run path").
enum class RunMode { kCoSimulation, kExoOnly };

struct Scenario {
  std::string file;              ///< where it was read from ("" if built in code)
  std::string name;
  RunMode mode{RunMode::kCoSimulation};
  std::string description;
  double duration{10.0};         ///< [s]
  double controlPeriod{0.001};   ///< [s]
  double policyPeriod{0.010};    ///< [s]
  std::uint64_t seed{1};         ///< sensor noise stream
  /// The repeat of a trial (`sweep --repeats`): > 0 reseeds the human's motor noise only
  /// (fnv1a64 of "seed:trial"), so the sensors, their biases and the model errors stay those of
  /// the seed. Not a scenario key; 0 = the seed's own stream.
  int trial{0};
  /// The default: explicit midpoint, one step of two evaluations per control period unless its
  /// error estimate splits it (docs/performance.md).
  std::string integrator{"midpoint"};
  double accuracy{1e-3};
  /// "recursive" (our Eigen engine: heun and midpoint), "simbody" (the reference, every
  /// integrator) or empty: recursive for heun and midpoint, Simbody otherwise.
  std::string dynamics;
  /// Per-run bound on the integrator's dynamics evaluations, per control period of the run: a
  /// run that uses more ends with status "evaluation_limit" (normal runs use 2-42; issue 17).
  double maxEvaluationsPerPeriod{100.0};
  std::string subject{"male50"};  ///< human_model preset, or where the subject came from
                                  ///< ("sample:SEED:INDEX", a file path, a resolved name)
  /// The subject itself when it is not a preset (sampled from a population, read from a file,
  /// or randomised by training); resolveSubject() prefers it over the preset.
  std::optional<human::HumanParams> subjectParams;
  std::vector<coupling::StrapParams> straps{coupling::defaultStraps()};  ///< the cuffs
  /// Encoders and load cells: the realistic defaults unless the file says otherwise (`sensors:
  /// ideal` for studies).
  coupling::SensorParams sensors{coupling::realisticSensors()};
  coupling::ComfortThresholds comfort;  ///< what the cuff pressure and shear are compared with [Pa]
  /// Exo: anatomical (the only wearable preset) or seed-dh (exo-only mode). Anatomical link
  /// lengths default to the subject's segment lengths (aligned exo).
  KinematicPreset exoPreset{KinematicPreset::kAnatomical};
  std::optional<double> exoUpperArmLength, exoForearmLength;  ///< [m]
  Vector3 exoShoulderOffset{Vector3::Zero()};  ///< misalignment of the exo shoulder centre [m]
  /// The exo base's pose in ground (`exo.base`: xyz [m], URDF roll-pitch-yaw [rad]); the
  /// shoulder offset adds to xyz.
  Vector3 exoBaseXyz{Vector3::Zero()}, exoBaseRpy{Vector3::Zero()};
  /// A URDF exo (`exo.urdf`, relative to the scenario): the file and its overlays, and the
  /// parameters read from them when the scenario is loaded (so a bad file stops the load).
  std::optional<UrdfExoSpec> exoUrdf;
  std::optional<ExoParams> exoUrdfParams;
  /// Cuff placement: the cuff centres' distance below the shoulder / the elbow [m]. When not set
  /// (the default), each subject is strapped in at fraction x its segment length plus a shift in
  /// +-spread drawn from the subject's name (resolveCuffPlacement): it varies per subject and is
  /// the same in every run of that subject.
  std::optional<double> upperArmCuffDistance, forearmCuffDistance;
  double upperArmCuffFraction{0.5};   ///< [-] of the upper-arm length below the shoulder
  double forearmCuffFraction{0.6};    ///< [-] of the forearm length below the elbow
  double cuffPlacementSpread{0.015};  ///< [m] half-width of the per-subject shift
  /// The controllers' nominal model = perturbParams(plant, nominalErrors): realistic errors by
  /// default (defaultNominalModelErrors), `nominal_model_errors: ideal` for an exact model.
  NominalModelErrors nominalErrors{defaultNominalModelErrors()};
  /// Initial state: q(0) = clip(neutral + q_offset, exo joint ranges), q'(0) = scale * qdot.
  Vector5 neutral{0.5, 0.3, 0.0, 1.57, 0.0};   ///< [rad]
  Vector5 qOffset{Vector5::Zero()};            ///< [rad]
  Vector5 qdot{Vector5::Zero()};               ///< [rad/s]
  double initialVelocityScale{1.0};            ///< [-]
  /// A run ends with status "human_off_intention" when the human's posture is further than this
  /// from its intended one on any joint [rad] (a human who cannot follow its own plan, or whom
  /// the exo drags away from it, is no longer doing the task).
  double humanDeviationLimit{0.5};
  /// The human's motor command is recomputed every this many seconds and held in between (a
  /// whole multiple of controlPeriod; key human.command_period) [s].
  double humanCommandPeriod{0.001};
  /// The human's co-contraction level (key human.cocontraction): a number in [0, 1] or an
  /// expression in t whose values stay in [0, 1]; unset = the subject's (HumanParams::cocontraction).
  std::optional<std::string> humanCocontraction;
  /// The human's motor-noise coefficient (key human.motor_noise, in [0, 1]); unset = the subject's.
  std::optional<double> humanMotorNoise;
  /// The human's tendons (key human.tendon: rigid | compliant); unset = the subject's
  /// (HumanParams::tendon, rigid for every preset).
  std::optional<human::TendonModel> humanTendon;
  /// The human's intended motion from q(0); empty = hold q(0) for the whole run.
  std::vector<TaskSegment> task;
  std::vector<DisturbanceSpec> disturbances;
  /// Controllers of `exozero compare` in order (entries carry their parameters).
  std::vector<ControllerSpec> controllers;
  /// Injected faults (`faults:`, docs/faults.md), the kinds' defaults filled in; every controller
  /// run gets them, the human-alone baseline none.
  std::vector<coupling::FaultSpec> faults;
  /// `output: {period, columns}`: the run CSV keeps every sample whose index is a multiple of
  /// period / control_period (0: every control period, the default) and the listed column groups
  /// (empty: all; scenarios/reports/run_csv.h csvColumnGroups). It decimates what is written,
  /// never what is computed: the metrics use every control instant.
  double outputPeriod{0};
  std::vector<std::string> outputColumns;
  /// `output.format`: where the time series go (docs/outputs.md): "csv" (the default, one
  /// `<run>.csv` each), "hdf5" (one `series.h5` for the directory, scenarios/reports/series_h5.h)
  /// or "both".
  std::string outputFormat{"csv"};
  bool writesCsv() const { return outputFormat != "hdf5"; }
  bool writesHdf5() const { return outputFormat != "csv"; }
  /// `output.compression`: series.h5's zlib level, 0 (no filter) to 9; default 1.
  int outputCompression{1};
  /// Optional: the paper's table for this scenario, keyed by our controller name.
  std::string paperTableName;
  std::map<std::string, PaperRow> paperTable;
};

/// Reads and validates a scenario file. Errors are one line
/// `FILE:LINE:COL: key 'a.b': expected ...` (unknown keys, wrong types, out-of-range values,
/// bad expressions, unknown controllers or parameters, missing subject files).
///
/// `overrides` are `KEY=VALUE` strings applied to the document before it is read (`--set`):
/// KEY is a dotted path (`cuffs.forearm.stiffness`, `task.0.hold` or `task[0].hold`), VALUE is
/// YAML (`2`, `[4000, 4000, 4000]`, `{population: {seed: 1, index: 3}}`). Missing maps on the
/// path are created; list entries must exist. An error in an overridden value names
/// `--set KEY=VALUE` instead of the file. Relative subject files are relative to the scenario.
Scenario loadScenario(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});
Scenario loadScenarioString(const std::string& text, const std::string& sourceName,
                            const std::vector<std::string>& overrides = {});

/// One `controllers:` entry: a name, or {name, params, safety, policy} checked against the
/// registry (also used by the training configuration).
/// `numJoints`: the exo's (a per-joint parameter takes 1 number or one per joint).
ControllerSpec readControllerSpec(const YamlView& v, int numJoints = kNumJoints);

/// The initial exo posture q(0) [rad] after clipping into the exo joint ranges, and which
/// joints were clipped.
struct InitialState {
  Vector5 q{Vector5::Zero()}, qdot{Vector5::Zero()};
  std::array<bool, kNumJoints> clipped{};
};
InitialState resolveInitialState(const Scenario& s);

/// The human of the scenario: subjectParams when set, else the preset.
human::HumanParams resolveSubject(const Scenario& s);

/// The scenario with another subject (sweeps, training): subjectParams = p, subject = p.name.
Scenario withSubject(Scenario s, const human::HumanParams& p);

/// The plant exo of a run: the preset, anatomical lengths from the scenario or the subject, and
/// (co-simulation) the cuff frames where resolveCuffPlacement puts them; or the URDF exo. A cuff
/// with an exo_link gets a frame of its own name there (its exo_link's frame composed with its
/// pose).
ExoParams resolveExoParams(const Scenario& s);

/// Where the cuffs sit on the human (co-simulation): the explicit distances, else fraction x the
/// subject's segment length + a per-subject shift in +-spread (a stream seeded by the FNV-1a hash
/// of the subject's name), clipped to [0.04, L - 0.02] of the exo link [m].
struct CuffPlacement {
  double upperArm{0.14};  ///< upper-arm cuff centre below the shoulder centre [m]
  double forearm{0.16};   ///< forearm cuff centre below the elbow centre [m]
};
CuffPlacement resolveCuffPlacement(const Scenario& s);

/// The controllers' belief about the exo of a run: perturbParams(plant, s.nominalErrors).
ExoParams resolveNominalParams(const Scenario& s, const ExoParams& plant);

/// The settings as resolved (defaults filled in, the subject written out in full), for
/// summary.json. It is itself a valid scenario document: loadScenarioString(toJson(s).dump())
/// gives a scenario that runs to bit-identical numbers (tests/scenarios/test_roundtrip.cpp).
nlohmann::json toJson(const Scenario& s);
/// The faults as the scenario's `faults` key holds them (every key of the kind, defaults filled in;
/// a fault to the end of the run has no duration).
nlohmann::json faultsJson(const std::vector<coupling::FaultSpec>& faults);

/// What the loader derived and the run used: q(0), q'(0), clipped joints, exo link lengths.
nlohmann::json resolvedJson(const Scenario& s);

/// The column groups of the run CSV in file order, the names `output.columns` takes
/// (scenarios/reports/run_csv.h writes them).
const std::vector<std::string>& outputColumnGroups();

/// The spec for `name` from the file, or the registry defaults if the file does not list it.
ControllerSpec findControllerSpec(const Scenario& s, const std::string& name);

}  // namespace exo::scenarios
