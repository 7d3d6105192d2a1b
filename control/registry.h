#pragma once
/// The controller registry (docs/architecture.md "The libraries"): name -> documented parameter table -> built
/// controller. The scenario loader fills ParamValues from YAML and calls buildController; it
/// needs no knowledge of any controller's fields.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "control/controller.h"
#include "control/gain_policy.h"
#include "control/param_table.h"
#include "control/safety.h"
#include "exo_model/exo_params.h"
#include "exo_model/nominal_model.h"

namespace exo::control {

/// Where a controller's default parameters came from (docs/architecture.md "Design decisions": tuned values with
/// their provenance). The record of smc, itsmc, aitsmc and passivity is read from the controller's
/// data file `control/tuned/<name>.json` (its `tuning` object), together with the default values
/// themselves (its `params`), which override the table's compiled defaults (docs/controllers.md "Tuned
/// baselines").
struct TuningRecord {
  std::string method;     ///< e.g. "Nelder-Mead (exozero tune)", "hand-set", "none"
  int evaluations{0};     ///< objective evaluations of the search (0: not tuned)
  int subjects{0};        ///< training subjects the objective ran on
  int scenarios{0};       ///< training scenarios the objective ran on
  double duration{0};     ///< [s] per training run
  std::string conditions; ///< sensors and nominal model the tuning ran under
  std::string objective;  ///< what was minimised ("" when not tuned)
  std::string source;     ///< where it is written down
  /// The data file's whole `tuning` object as JSON text (seed, scenario files, date, commit,
  /// command, ...); "" for controllers without a data file.
  std::string record;
};

struct ControllerInfo {
  std::string name;
  std::string doc;
  std::vector<FieldSpec> fields;
  TuningRecord tuning;    ///< provenance of the defaults in `fields`
};

/// Every parameter the controller runs with on an exo with these joints: the table's defaults with
/// `overrides` (values as the loader reads them: 1 number, or one per joint for a per-joint field)
/// put over them; per-joint fields come out with one value per joint. A per-joint default (the
/// tuned files hold the anatomical exo's 5 joints) goes to another exo when its 5 values are equal,
/// else joint by joint by name (kJointNames); a joint of another name then needs the value given.
ParamValues effectiveParams(const std::vector<FieldSpec>& fields, const ParamValues& overrides,
                            const std::vector<std::string>& jointNames = {kJointNames.begin(), kJointNames.end()});

/// Every controller, in a stable order: none, gravity, smc, itsmc, aitsmc, passivity.
const std::vector<ControllerInfo>& controllerInfos();
const ControllerInfo& findControllerInfo(const std::string& name);  ///< throws for unknown names
std::vector<FieldSpec> safetyFields();

struct ControllerConfig {
  std::string name{"itsmc"};
  ParamValues values;        ///< controller parameters (defaults for the rest)
  ParamValues safety;        ///< safety-layer parameters
  /// How the nominal model computes (the same model; exo_model/nominal_model.h).
  NominalBackend nominal{NominalBackend::kRecursive};
};

/// A controller ready to run, owning its nominal model(s) and its safety layer.
class ControllerStack {
 public:
  Controller& controller() { return *m_safety; }
  SafetyLayer& safety() { return *m_safety; }
  const ExoDynamics& nominal() const { return *m_nominal; }

 private:
  friend std::unique_ptr<ControllerStack> buildController(const ControllerConfig&, const ExoParams&,
                                                          double, double, std::shared_ptr<GainPolicy>);
  friend std::unique_ptr<ControllerStack> buildControllerAround(
      const std::function<std::unique_ptr<Controller>(const ControllerSetup&)>&, const ControllerConfig&,
      const ExoParams&, double, double);
  std::shared_ptr<const ExoDynamics> m_nominal;
  std::unique_ptr<SafetyLayer> m_safety;
};

/// Builds the named controller on a nominal model of `nominalParams` (the controller's belief:
/// the plant parameters with the scenario's model errors already applied, see perturbParams).
/// `policy` feeds aitsmc; without one aitsmc uses its fixed gains k1, k2, k3 (say so in outputs).
std::unique_ptr<ControllerStack> buildController(const ControllerConfig& config,
                                                 const ExoParams& nominalParams,
                                                 double controlPeriod, double policyPeriod,
                                                 std::shared_ptr<GainPolicy> policy = nullptr);

/// A controller made outside the registry (`makeInner`, given the setup buildController would
/// give it) inside the same nominal model and safety layer (config.safety); config.name is not
/// used. The Python torque environment runs the policy's torque command through it.
std::unique_ptr<ControllerStack> buildControllerAround(
    const std::function<std::unique_ptr<Controller>(const ControllerSetup&)>& makeInner,
    const ControllerConfig& config, const ExoParams& nominalParams, double controlPeriod, double policyPeriod);

}  // namespace exo::control
