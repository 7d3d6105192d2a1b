// The `exozero` command-line program. CLI11 lives only in this file: each subcommand parses its
// options here and calls the work in commands_*.cpp or a library; only main catches.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/distributed.h"
#include "control/registry.h"
#include "core/error.h"
#include "core/version.h"
#include "human_model/human_report.h"
#include "human_model/impedance.h"
#include "human_model/subject_io.h"
#include "meshes/assets.h"
#include "scenarios/reports/export_gltf.h"
#include "scenarios/reports/report_html.h"
#include "scenarios/experiments/tune.h"
#include "meshes/mesh_inertia.h"
#include "scenarios/experiments/compare.h"

namespace {

using namespace exo::app;

/// Option checks (issue 17): every wrong value is one line naming the option and saying why.
/// CLI11 puts the option's name in front ("--duration: expected ..."); main prints one line.
CLI::Validator numberIn(double lo, double hi, bool loOpen, const char* unit = "") {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
          return fmt::format("expected a number, got '{}'", s);
        if ((loOpen ? v <= lo : v < lo) || v > hi)
          return std::isinf(hi) ? fmt::format("expected a number {} {}{}, got {}", loOpen ? ">" : ">=", lo, unit, s)
                                : fmt::format("expected a number in {}{}, {}]{}, got {}", loOpen ? "(" : "[", lo, hi,
                                              unit, s);
        return "";
      },
      "");
}
CLI::Validator positive(const char* unit = "") { return numberIn(0, INFINITY, true, unit); }
CLI::Validator nonNegative(const char* unit = "") { return numberIn(0, INFINITY, false, unit); }
/// A whole number >= lo.
CLI::Validator countFrom(long lo) {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(s.c_str(), &end, 10);
        if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
          return fmt::format("expected a whole number, got '{}'", s);
        if (v < lo) return fmt::format("expected a whole number >= {}, got {}", lo, s);
        return "";
      },
      "");
}
/// Comma-separated controller names, each known to the registry.
CLI::Validator controllerNames(bool single) {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        std::vector<std::string> names, items;
        for (const auto& i : exo::control::controllerInfos()) names.push_back(i.name);
        std::string item;
        for (char c : s + ",") {
          if (c != ',') { if (c != ' ') item += c; continue; }
          if (!item.empty()) items.push_back(item);
          item.clear();
        }
        if (items.empty()) return "expected a controller name";
        if (single && items.size() > 1) return fmt::format("expected one controller, got '{}'", s);
        for (const auto& n : items)
          if (std::find(names.begin(), names.end(), n) == names.end())
            return fmt::format("unknown controller '{}'; expected {}: {}", n, single ? "one of" : "a list of",
                               fmt::join(names, ", "));
        return "";
      },
      "");
}
/// Comma-separated numbers > 0.
CLI::Validator positiveList(const char* unit) {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        std::string item;
        int n = 0;
        for (char c : s + ",") {
          if (c != ',') { if (c != ' ') item += c; continue; }
          if (item.empty()) continue;
          char* end = nullptr;
          const double v = std::strtod(item.c_str(), &end);
          if (end != item.c_str() + item.size() || !std::isfinite(v))
            return fmt::format("expected numbers separated by commas, got '{}'", item);
          if (v <= 0) return fmt::format("expected numbers > 0{}, got {}", unit, item);
          ++n;
          item.clear();
        }
        return n ? "" : "expected at least one number";
      },
      "");
}


/// `exozero info [--json]`
void addInfoCommand(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  auto exo = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("info", "Versions of the linked libraries and a model summary");
  cmd->add_flag("--json", *json, "Print one JSON object");
  cmd->add_option("--exo", *exo, "A FILE.urdf: print the serial chain read from it instead of the presets");
  cmd->callback([json, exo] { exo->empty() ? runInfo(*json) : runUrdfInfo(*exo, *json); });
}

/// `exozero kinematics --exo PRESET|FILE.urdf --q q0,...,qN-1 [--json]`
void addKinematicsCommand(CLI::App& app) {
  auto opt = std::make_shared<KinematicsOptions>();
  auto* cmd = app.add_subcommand(
      "kinematics", "Frame origins, end effector and its Jacobian at a configuration (a preset or a URDF chain)");
  cmd->add_option("--exo", opt->preset, "Kinematic preset (anatomical | seed-dh) or a FILE.urdf");
  cmd->add_option("--q", opt->qText, "Joint values q0,...,qN-1 [rad, m], one per movable joint (default 5 zeros)");
  cmd->add_flag("--json", opt->json, "Print one JSON object");
  cmd->callback([opt] { runKinematics(*opt); });
}

/// `exozero export-urdf --exo anatomical [--subject S] [--upper-arm-length L] [--forearm-length L] --out F.urdf`
void addExportUrdfCommand(CLI::App& app) {
  struct Args {
    ExportUrdfOptions opt;
    double upperArm{0}, forearm{0};
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("export-urdf", "The built-in exo as a URDF file (docs/urdf.md)");
  cmd->add_option("--exo", a->opt.preset, "anatomical (the only preset whose link frames are on its joint axes)")->required();
  cmd->add_option("--subject", a->opt.subject,
                  "fit the link lengths to this subject's segments, as a scenario does (preset | sample:SEED:INDEX | "
                  "FILE.yaml)");
  cmd->add_option("--upper-arm-length", a->upperArm, "shoulder to elbow centre [m] (default 0.28 or the subject's)")
      ->check(numberIn(0.15, 0.45, false, " m"));
  cmd->add_option("--forearm-length", a->forearm, "elbow to wrist centre [m] (default 0.26 or the subject's)")
      ->check(numberIn(0.15, 0.40, false, " m"));
  cmd->add_option("--out", a->opt.out, "the URDF file to write (atomically)")->required();
  cmd->callback([a, cmd] {
    if (cmd->count("--upper-arm-length")) a->opt.upperArmLength = a->upperArm;
    if (cmd->count("--forearm-length")) a->opt.forearmLength = a->forearm;
    runExportUrdf(a->opt);
  });
}

/// `exozero exo-sim ...`: the exo alone from an initial state.
void addExoSimCommand(CLI::App& app) {
  auto opt = std::make_shared<ExoSimOptions>();
  auto q = std::make_shared<std::string>("0,0,0,0,0");
  auto qd = std::make_shared<std::string>("0,0,0,0,0");
  auto* cmd = app.add_subcommand("exo-sim", "Simulate the exo alone from an initial state");
  cmd->add_option("--exo", opt->preset, "Kinematic preset: anatomical | seed-dh")
      ->check(CLI::IsMember({"anatomical", "seed-dh"}));
  cmd->add_option("--exo-file", opt->exoFile, "Exo parameter YAML file (instead of --exo)");
  cmd->add_option("--q", *q, "Initial joint angles [rad]");
  cmd->add_option("--qdot", *qd, "Initial joint velocities [rad/s]");
  cmd->add_option("--duration", opt->duration, "Simulated time [s]")->check(numberIn(0, 3600, true, " s"));
  cmd->add_option("--controller", opt->controller, "none | gravity (u = G^(q), nominal model)")
      ->check(CLI::IsMember({"none", "gravity"}));
  cmd->add_flag("--json", opt->json, "Print one JSON object");
  cmd->callback([opt, q, qd] {
    opt->q = parseVector5(*q, "--q");
    opt->qdot = parseVector5(*qd, "--qdot");
    runExoSim(*opt);
  });
}

/// `exozero export-gltf RUN --out FILE.glb [--controller NAME] [--pose T] [--fps F]`
void addExportGltfCommand(CLI::App& app) {
  struct Args {
    std::string run, out;
    exo::scenarios::GltfExportOptions opt;
    double pose{0};
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("export-gltf", "A recorded run as an animated glTF 2.0 binary (.glb)");
  cmd->add_option("RUN", a->run, "run directory written by compare / run --out")->required();
  cmd->add_option("--out", a->out, "output .glb file")->required();
  cmd->add_option("--controller", a->opt.controller, "which controller's run (default: the first)");
  cmd->add_option("--pose", a->pose, "export the single pose nearest this time [s] instead")->check(nonNegative(" s"));
  cmd->add_option("--fps", a->opt.frameRate, "animation key frames per second (default 50)")->check(positive(" 1/s"));
  cmd->callback([a, cmd] {
    if (cmd->count("--pose")) a->opt.poseTime = a->pose;
    std::cout << exo::scenarios::exportRunGltf(a->run, a->out, a->opt) << "\n";
  });
}

/// `exozero view DIR`: (re)writes DIR/report.html for a run, sweep or evaluation directory.
void addViewCommand(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("view", "Write DIR/report.html (tables, plots, 3D viewer) for a run, sweep or "
                                         "evaluation directory; open it in a browser");
  cmd->add_option("DIR", *dir, "directory written by compare / run / sweep / evaluate --out")->required();
  cmd->callback([dir] {
    const auto out = exo::scenarios::writeReport(*dir);
    std::cout << "wrote " << out.string() << " (open it in a browser; it loads nothing from the network)\n";
  });
}

/// `exozero tune --controller smc|itsmc|aitsmc|passivity --out DIR [--scenarios LIST] [--subjects N|LIST] ...`
void addTuneCommand(CLI::App& app, const std::string& commandLine) {
  auto o = std::make_shared<exo::scenarios::TuneOptions>();
  auto scen = std::make_shared<std::string>("scenarios/paper_scenario1.yaml,scenarios/paper_scenario2.yaml");
  auto subj = std::make_shared<std::string>("8");
  auto perJoint = std::make_shared<std::string>("shared");
  auto* cmd = app.add_subcommand("tune", "Best fixed parameters of a baseline (CMA-ES over a training population)");
  cmd->add_option("--controller", o->controller, "smc | itsmc | aitsmc (its fixed gains) | passivity")
      ->check(CLI::IsMember({"smc", "itsmc", "aitsmc", "passivity"}))->required();
  cmd->add_option("--scenarios", *scen, "comma-separated training scenario files (default paper scenarios 1, 2)");
  cmd->add_option("--subjects", *subj,
                  "N subjects sampled with --seed (default 8), or a comma-separated list (presets, sample:S:I, .yaml)");
  cmd->add_option("--seed", o->subjectSeed, "population seed of the training subjects (default 1000)")->check(countFrom(0));
  cmd->add_option("--duration", o->duration, "seconds per run (default 4)")->check(numberIn(0, 3600, true, " s"));
  cmd->add_option("--evaluations", o->maxEvaluations, "objective evaluations, the start point included (default 200)")
      ->check(countFrom(2));
  cmd->add_option("--threads", o->threads, "runs in parallel (default 2; the result does not depend on it)")
      ->check(countFrom(1));
  cmd->add_option("--search-seed", o->seed, "CMA-ES sampling seed (default 1)")->check(countFrom(0));
  cmd->add_option("--sigma", o->sigma0, "initial CMA-ES step in coordinate units (default 0.5)")->check(positive());
  cmd->add_option("--lambda", o->lambda, "CMA-ES population (default 4 + 3 ln n)")->check(countFrom(4));
  cmd->add_option("--per-joint", *perJoint, "per-joint fields: shared (one factor, default) | free (one per joint)")
      ->check(CLI::IsMember({"shared", "free"}));
  cmd->add_option("--ce-weight", o->ceWeight, "weight of CE in the objective (default 1e-3)")->check(nonNegative());
  cmd->add_option("--chattering-weight", o->chatteringWeight, "weight of chattering (default 1e-3)")->check(nonNegative());
  cmd->add_option("--failure-penalty", o->failurePenalty, "cost of a run that does not end ok (default 1e6)")
      ->check(positive());
  cmd->add_option("--out", o->out, "directory for tune_state.json (resumable), tune.json and tuned.json")->required();
  cmd->callback([o, scen, subj, perJoint, commandLine] {
    auto split = [](const std::string& s) {
      std::vector<std::string> v;
      std::stringstream ss(s);
      for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) v.push_back(item);
      return v;
    };
    o->scenarios.clear();
    for (const auto& f : split(*scen)) o->scenarios.emplace_back(f);
    const bool count = !subj->empty() && std::all_of(subj->begin(), subj->end(), [](char c) { return c >= '0' && c <= '9'; });
    if (count) {
      EXO_THROW_UNLESS(subj->size() <= 5 && std::stoi(*subj) >= 1, "--subjects: expected a whole number in [1, 10000] "
                       "or a list of subjects, got {}", *subj);
      o->subjects = std::stoi(*subj);
    } else {
      o->subjectList = split(*subj);
      EXO_THROW_UNLESS(!o->subjectList.empty(), "--subjects: expected a number or a list of subjects, got '{}'", *subj);
    }
    o->perJoint = *perJoint == "free" ? exo::scenarios::PerJointMode::kFree : exo::scenarios::PerJointMode::kShared;
    o->command = commandLine;
    o->commit = exo::scenarios::gitCommitOf(std::filesystem::current_path());
    const std::unique_ptr<exo::learning::Communicator> comm = exo::app::makeLaunchCommunicator();
    o->comm = comm.get();
    const auto r = exo::scenarios::runTune(*o, comm && comm->rank() != 0 ? nullptr : &std::cerr);
    if (comm && comm->rank() != 0) return;  // rank 0 reports
    std::cout << fmt::format("tune {}: J {:.6g} at the defaults -> {:.6g} tuned ({} evaluations); {}\n", o->controller,
                             r.startObjective, r.bestObjective, r.evaluations, r.tuned["params"].dump());
  });
}

/// `exozero bench world [--json] [--quick] [--duration S] [--scenario FILE] [--set KEY=VALUE]...`
void addBenchCommand(CLI::App& app) {
  auto o = std::make_shared<BenchWorldOptions>();
  auto* bench = app.add_subcommand("bench", "Built-in benchmarks");
  bench->require_subcommand(1);
  auto* world = bench->add_subcommand("world", "Real-time factors of the main job's world through the run path, "
                                               "per configuration, with the metric error of each");
  world->add_flag("--json", o->json, "One JSON object (default_realtime_factor, default_metric_error, one entry "
                                     "per configuration, the Simbody floor, thread scaling)");
  world->add_flag("--quick", o->quick, "default world over 2 s, rows of 0.5 s, no SUNDIALS or stiff-strap rows");
  world->add_option("--duration", o->duration, "simulated seconds per row (default 2, 0.5 with --quick)")
      ->check(numberIn(0, 3600, true, " s"));
  world->add_option("--scenario", o->scenario, "the default world's scenario (default scenarios/paper_scenario1.yaml)");
  world->add_flag("--default-only", o->defaultOnly, "only the default world and its metric error, as JSON");
  world->add_option("--set", o->sets, "override a key of every benchmarked scenario: KEY=VALUE (as for run), "
                                      "e.g. human.tendon=compliant")
      ->expected(1)
      ->take_all();
  world->callback([o] { runBenchWorld(*o); });
  auto m = std::make_shared<BenchMjcfOptions>();
  auto* mjcf = bench->add_subcommand("mjcf", "The default world as a MuJoCo MJCF model (for bench/world_vs_mujoco.sh)");
  mjcf->add_option("--stiffness", m->stiffness, "strap stiffness [N/m] (default: the scenario's cuffs)")
      ->check(nonNegative(" N/m"));
  mjcf->add_option("--scenario", m->scenario, "the scenario (default scenarios/paper_scenario1.yaml)");
  mjcf->callback([m] { runBenchMjcf(*m); });
}

/// `exozero human --subject SPEC [--impedance q0,...,q4 [--step H] [--cocontraction C]] [--json]`: the
/// arm model of one subject, or its static impedance holding a posture (at co-contraction level C).
void addHumanCommand(CLI::App& app) {
  auto subject = std::make_shared<std::string>("male50");
  auto json = std::make_shared<bool>(false);
  auto posture = std::make_shared<std::string>();
  auto step = std::make_shared<double>(0.02);
  auto cocontraction = std::make_shared<double>(0.0);
  auto* cmd = app.add_subcommand("human", "Print a subject's arm segments and muscles, or its impedance at a posture");
  cmd->add_option("--subject", *subject,
                  "male50 | female50 | female05 | male95 | ideal | stroke_mild | stroke_moderate | weak_shoulder | "
                  "elbow_contracture | spastic_elbow | sample:SEED:INDEX | FILE.yaml");
  cmd->add_option("--impedance", *posture,
                  "q0,...,q4 [rad]: the static joint and hand stiffness holding this posture");
  cmd->add_option("--step", *step, "perturbation of the stiffness measurement [rad] (default 0.02, ~1 deg)");
  CLI::Option* cocontractionOpt = cmd->add_option("--cocontraction", *cocontraction,
                  "co-contraction level in [0, 1] for --impedance (0: minimum effort; default: the subject's)");
  cmd->add_flag("--json", *json, "One JSON object instead of text");
  cmd->callback([subject, json, posture, step, cocontraction, cocontractionOpt] {
    exo::human::HumanParams p = exo::human::resolveSubject(*subject);
    if (cocontractionOpt->count() > 0) {
      EXO_THROW_UNLESS(*cocontraction >= 0 && *cocontraction <= 1,
                       "--cocontraction {}: expected a level in [0, 1]", *cocontraction);
      EXO_THROW_UNLESS(!posture->empty(), "--cocontraction: only with --impedance");
      p.cocontraction = *cocontraction;
    }
    if (posture->empty()) {
      std::cout << exo::human::formatHumanReport(p, *json);
      return;
    }
    EXO_THROW_UNLESS(*step > 0 && *step < 0.1, "--step {}: expected a perturbation in (0, 0.1) rad", *step);
    const exo::Vector5 q = parseVector5(*posture, "--impedance");
    std::cout << exo::human::formatImpedanceReport(exo::human::calcStaticImpedance(p, q, *step), *json);
  });
}

/// `exozero mesh-inertia FILE [--density RHO | --mass M] [--scale S] [--z-up] [--repair] [--json]`
void addMeshInertiaCommand(CLI::App& app) {
  struct Args {
    std::string file;
    double density{1000.0}, mass{0.0}, scale{1.0};
    bool zUp{false}, repair{false}, json{false};
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "mesh-inertia", "Volume, centre of mass and inertia of a closed mesh (any assimp format)");
  cmd->add_option("FILE", args->file, "mesh file")->required();
  auto* density = cmd->add_option("--density", args->density, "density [kg/m^3] (default 1000)")->check(positive(" kg/m^3"));
  cmd->add_option("--mass", args->mass, "total mass [kg] instead of a density")->excludes(density)->check(positive(" kg"));
  cmd->add_option("--scale", args->scale, "file units to metres, e.g. 0.001 for mm (default 1)")->check(positive());
  cmd->add_flag("--z-up", args->zUp, "the file is z-up: convert to exozero's y-up frames");
  cmd->add_flag("--repair", args->repair,
                "weld vertices, drop degenerate triangles, fix orientation instead of refusing");
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->callback([args, cmd] {
    exo::meshes::MeshInertiaOptions o;
    o.import.scale = args->scale;
    if (args->zUp) o.import.R_MF = exo::meshes::zUpToYUp();
    o.validation.repair = args->repair;
    o.mass = cmd->count("--mass") ? exo::meshes::MassSpec::mass(args->mass)
                                  : exo::meshes::MassSpec::density(args->density);
    const auto report = exo::meshes::calcMeshInertia(args->file, o);
    std::cout << (args->json ? formatJson(report) : formatText(report));
  });
}

/// `exozero mesh-gen [--out DIR] [dimension options]`: writes the default meshes/assets/*.stl.
void addMeshGenCommand(CLI::App& app) {
  auto out = std::make_shared<std::string>("meshes/assets");
  auto p = std::make_shared<exo::meshes::DefaultAssetParams>();
  CLI::App* cmd = app.add_subcommand("mesh-gen", "Write the exo link and human segment meshes (STL)");
  cmd->add_option("--out", *out, "output directory (default meshes/assets)");
  cmd->add_option("--exo-upper-arm", p->exoUpperArmLength, "exo upper-arm link length [m] (0.28)")->check(positive(" m"));
  cmd->add_option("--exo-forearm", p->exoForearmLength, "exo forearm link length [m] (0.25)")->check(positive(" m"));
  cmd->add_option("--upper-arm", p->upperArmLength, "human upper-arm length [m] (0.28)")->check(positive(" m"));
  cmd->add_option("--forearm", p->forearmLength, "human forearm length [m] (0.26)")->check(positive(" m"));
  cmd->add_option("--hand", p->handLength, "human hand length [m] (0.19)")->check(positive(" m"));
  cmd->callback([out, p] {
    std::cout << exo::meshes::writeAssets(*out, exo::meshes::makeDefaultAssets(*p));
  });
}

/// Splits "a,b,c" (empty items dropped).
std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (char c : text + ",") {
    if (c == ',') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else if (c != ' ') {
      item += c;
    }
  }
  return out;
}

/// `--set KEY=VALUE` (repeatable): overrides a scenario key by dotted path (scenario.h).
void addSetOption(CLI::App* cmd, std::vector<std::string>& sets) {
  cmd->add_option("--set", sets, "override a scenario key: KEY=VALUE, KEY a dotted path, VALUE YAML "
                                 "(repeatable; e.g. --set duration=2 --set cuffs.forearm.stiffness=[4000,4000,4000])")
      ->expected(1)
      ->take_all();
}

struct CompareArgs {
  std::string file, controllers, out;
  std::vector<std::string> sets;  ///< --set KEY=VALUE
  std::string outputPeriod;       ///< --output-period S (the scenario's output.period)
  std::string outputFormat;       ///< --output-format csv|hdf5|both (the scenario's output.format)
  double duration{0};
  int threads{1};
  bool json{false};
  bool noPlots{false};
};

exo::scenarios::Scenario loadCompareScenario(const CompareArgs& a) {
  return loadScenarioWithOutput(a.file, a.sets, a.outputPeriod, a.outputFormat);
}

void addOutputPeriodOption(CLI::App* cmd, std::string& value) {
  cmd->add_option("--output-period", value,
                  "seconds between written rows of the time series, a whole multiple of the control period (the "
                  "scenario's output.period; default every control period); metrics use every period");
}

void addOutputFormatOption(CLI::App* cmd, std::string& value) {
  cmd->add_option("--output-format", value,
                  "csv (one CSV per run, the default), hdf5 (one series.h5 for the directory) or both (the "
                  "scenario's output.format)");
}

/// Shared by `compare` and `run` (one controller).
void runCompareCommand(const CompareArgs& a, bool durationSet) {
  const exo::scenarios::Scenario sc = loadCompareScenario(a);
  exo::scenarios::CompareOptions o;
  o.plots = !a.noPlots;
  o.controllers = splitList(a.controllers);
  o.out = a.out;
  o.threads = a.threads;
  if (durationSet) {
    EXO_THROW_UNLESS(a.duration > 0 && a.duration <= 3600, "--duration must be in (0, 3600] s, got {}",
                     a.duration);
    o.duration = a.duration;
  }
  const auto rep = exo::scenarios::runCompare(sc, o, a.json ? nullptr : &std::cerr);
  if (a.json) std::cout << rep.summary.dump(2) << '\n';
  else std::cout << rep.table;
  if (!a.out.empty() && !a.json) {
    const std::string series = sc.outputFormat == "csv"    ? "one CSV per controller"
                               : sc.outputFormat == "hdf5" ? "series.h5"
                                                           : "one CSV per controller, series.h5";
    std::cout << "wrote " << a.out << "/summary.json, " << series
              << (a.noPlots ? "" : ", plots/ (PNG, SVG, gnuplot scripts)") << " and report.html\n";
  }
}

/// `exozero compare SCENARIO.yaml [--controllers LIST] [--out DIR] [--duration S] [--threads N] [--json]`
void addCompareCommand(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Run controllers on one scenario and subject; metrics table, summary.json, CSVs");
  cmd->add_option("SCENARIO", a->file, "scenario YAML file")->required();
  cmd->add_option("--controllers", a->controllers,
                  "comma-separated list (default: the scenario's, else none,gravity,smc,itsmc,passivity,aitsmc)")
      ->check(controllerNames(false));
  cmd->add_option("--out", a->out, "output directory (written atomically); none = print only");
  cmd->add_option("--duration", a->duration, "simulated time [s] (default: the scenario's)")
      ->check(numberIn(0, 3600, true, " s"));
  cmd->add_option("--threads", a->threads, "runs in parallel (default 1)")->check(countFrom(1));
  addSetOption(cmd, a->sets);
  cmd->add_flag("--json", a->json, "print summary.json instead of the table");
  cmd->add_flag("--no-plots", a->noPlots, "do not write plots/");
  addOutputPeriodOption(cmd, a->outputPeriod);
  addOutputFormatOption(cmd, a->outputFormat);
  cmd->callback([a, cmd] { runCompareCommand(*a, cmd->count("--duration") > 0); });
}

/// `exozero run SCENARIO.yaml [--controller NAME] [--out DIR] [--duration S] [--json]`
void addRunCommand(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  auto name = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("run", "Run one controller on a scenario (same outputs as compare)");
  cmd->add_option("SCENARIO", a->file, "scenario YAML file")->required();
  cmd->add_option("--controller", *name, "controller (default: the scenario's first)")->check(controllerNames(true));
  cmd->add_option("--out", a->out, "output directory (written atomically)");
  cmd->add_option("--duration", a->duration, "simulated time [s] (default: the scenario's)")
      ->check(numberIn(0, 3600, true, " s"));
  addSetOption(cmd, a->sets);
  cmd->add_flag("--json", a->json, "print summary.json instead of the table");
  cmd->add_flag("--no-plots", a->noPlots, "do not write plots/");
  addOutputPeriodOption(cmd, a->outputPeriod);
  addOutputFormatOption(cmd, a->outputFormat);
  cmd->callback([a, name, cmd] {
    CompareArgs b = *a;
    b.controllers = name->empty() ? loadCompareScenario(*a).controllers.front().name : *name;
    runCompareCommand(b, cmd->count("--duration") > 0);
  });
}

/// Parses "a,b,c" of numbers; throws naming `what`.
std::vector<double> parseNumbers(const std::string& text, const std::string& what) {
  std::vector<double> out;
  for (const auto& item : splitList(text)) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    EXO_THROW_UNLESS(end == item.c_str() + item.size() && std::isfinite(v), "{}: expected numbers separated by "
                     "commas, got '{}'", what, item);
    out.push_back(v);
  }
  EXO_THROW_UNLESS(!out.empty(), "{}: expected at least one number", what);
  return out;
}

/// `exozero sweep SCENARIO.yaml --subjects N|FILE [--threads K] [--out DIR] ...`
void addSweepCommand(CLI::App& app) {
  auto o = std::make_shared<SweepCommandOptions>();
  auto ctrl = std::make_shared<std::string>();
  auto freqs = std::make_shared<std::string>();
  auto num = std::make_shared<std::array<double, 3>>();  // duration, threshold, cutoff
  CLI::App* cmd = app.add_subcommand("sweep", "One scenario over a population of subjects, in parallel; "
                                              "metric distributions, per-subject CSV, resumable");
  cmd->add_option("SCENARIO", o->scenario, "scenario YAML file")->required();
  cmd->add_option("--subjects", o->subjects, "N sampled subjects (PopulationSampler, --seed) or a file listing "
                                             "presets / sample:SEED:INDEX / subject .yaml, one per line")->required();
  cmd->add_option("--seed", o->seed, "population seed for --subjects N (default 1)")->check(countFrom(0));
  cmd->add_option("--threads", o->threads, "worker threads (default 1; the numbers do not depend on it)")->check(countFrom(1));
  cmd->add_option("--out", o->out, "output directory: summary.json, subjects.csv, table.txt, checkpoints/");
  cmd->add_option("--controllers", *ctrl, "comma-separated list (default: the scenario's)")->check(controllerNames(false));
  cmd->add_option("--duration", (*num)[0], "simulated time per run [s] (default: the scenario's)")
      ->check(numberIn(0, 3600, true, " s"));
  cmd->add_option("--frequencies", *freqs, "f1,f2,... [Hz]: every sinusoid task segment at each frequency "
                                           "(apparent-impedance sweep)")->check(positiveList(" Hz"));
  cmd->add_option("--threshold", (*num)[1], "comfort threshold on |f| for the strap analysis [N] (default 10)")
      ->check(nonNegative(" N"));
  cmd->add_option("--cutoff", (*num)[2], "cut-off of the high-frequency power share [Hz] (default 5)")->check(positive(" Hz"));
  addSetOption(cmd, o->sets);
  cmd->add_flag("--resume", o->resume, "resume an interrupted sweep from DIR/checkpoints (also automatic)");
  cmd->add_flag("--keep-series", o->keepSeries, "keep every run's time series in DIR/series.h5, one group per "
                                                "subject and run, at the output rate (needs --out)");
  cmd->add_option("--repeats", o->repeats, "runs per subject (and frequency), each with the human's motor noise "
                                           "reseeded (needs human.motor_noise > 0 to differ); default 1")
      ->check(CLI::Range(1, 1000));
  addOutputPeriodOption(cmd, o->outputPeriod);
  cmd->add_flag("--json", o->json, "print summary.json instead of the table");
  cmd->callback([o, ctrl, freqs, num, cmd] {
    SweepCommandOptions x = *o;
    x.controllers = splitList(*ctrl);
    if (!freqs->empty()) x.frequencies = parseNumbers(*freqs, "--frequencies");
    if (cmd->count("--duration")) x.duration = (*num)[0];
    if (cmd->count("--threshold")) x.threshold = (*num)[1];
    if (cmd->count("--cutoff")) x.cutoff = (*num)[2];
    runSweepCommand(x);
  });
}

/// `exozero faults SCENARIO.yaml [--subjects N|FILE] [--controllers ...] [--out DIR] ...`
void addFaultsCommand(CLI::App& app) {
  auto o = std::make_shared<FaultsCommandOptions>();
  auto ctrl = std::make_shared<std::string>();
  auto kinds = std::make_shared<std::string>();
  auto onsets = std::make_shared<std::string>();
  auto duration = std::make_shared<double>();
  CLI::App* cmd = app.add_subcommand("faults", "Fault campaign: every fault kind at several onsets against the "
                                               "no-fault run, per controller; detection, reaction and the cuff "
                                               "forces the wearer felt (docs/faults.md); resumable");
  cmd->add_option("SCENARIO", o->scenario, "scenario YAML file")->required();
  cmd->add_option("--subjects", o->subjects, "N sampled subjects or a subject list file, as for sweep "
                                             "(default: the scenario's subject)");
  cmd->add_option("--seed", o->seed, "population seed for --subjects N (default 1)")->check(countFrom(0));
  cmd->add_option("--threads", o->threads, "worker threads (default 1; the numbers do not depend on it)")->check(countFrom(1));
  cmd->add_option("--out", o->out, "output directory: summary.json, faults.csv, table.txt, plots/, checkpoints/");
  cmd->add_option("--controllers", *ctrl, "comma-separated list (default: aitsmc,itsmc)")->check(controllerNames(false));
  cmd->add_option("--kinds", *kinds, "comma-separated fault kinds (default: all)");
  cmd->add_option("--onsets", *onsets, "t1,t2,... onset times [s] (default: 0.35 and 0.65 of the duration)");
  cmd->add_option("--cuff", o->cuff, "the load cell and strap faults' cuff (default forearm)");
  cmd->add_option("--joint", o->joint, "the encoder and actuator faults' joint (default elbow_flexion)");
  cmd->add_option("--duration", *duration, "simulated time per run [s] (default: the scenario's)")
      ->check(numberIn(0, 3600, true, " s"));
  addSetOption(cmd, o->sets);
  cmd->add_flag("--resume", o->resume, "resume an interrupted campaign from DIR/checkpoints (also automatic)");
  cmd->add_flag("--json", o->json, "print summary.json instead of the table");
  cmd->add_flag("--no-plots", o->noPlots, "skip the figures");
  cmd->callback([o, ctrl, kinds, onsets, duration, cmd] {
    FaultsCommandOptions x = *o;
    x.controllers = splitList(*ctrl);
    x.kinds = splitList(*kinds);
    if (!onsets->empty()) x.onsets = parseNumbers(*onsets, "--onsets");
    if (cmd->count("--duration")) x.duration = *duration;
    runFaultsCommand(x);
  });
}

/// `exozero analyze RUN_OR_SWEEP_DIR [--threshold N] [--cutoff HZ] [--json]`
void addAnalyzeCommand(CLI::App& app) {
  auto o = std::make_shared<AnalyzeCommandOptions>();
  auto num = std::make_shared<std::array<double, 2>>();
  CLI::App* cmd = app.add_subcommand("analyze", "Strap-force analysis of a run or sweep directory "
                                                "(RMS, peak, time above threshold, spectrum, correlations, impedance)");
  cmd->add_option("DIR", o->dir, "directory written by run / compare / sweep --out")->required();
  cmd->add_option("--threshold", (*num)[0], "comfort threshold on |f| [N] (default 10)")->check(nonNegative(" N"));
  cmd->add_option("--cutoff", (*num)[1], "cut-off of the high-frequency power share [Hz] (default 5)")->check(positive(" Hz"));
  cmd->add_flag("--json", o->json, "print analysis.json instead of the table");
  cmd->add_flag("--no-plots", o->noPlots, "do not write analysis/plots/");
  cmd->callback([o, num, cmd] {
    AnalyzeCommandOptions x = *o;
    if (cmd->count("--threshold")) x.threshold = (*num)[0];
    if (cmd->count("--cutoff")) x.cutoff = (*num)[1];
    runAnalyzeCommand(x);
  });
}

/// `exozero scenario check FILE...`: load and compile every plan (policy files verified) without running.
void addScenarioCommand(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand("scenario", "Scenario files");
  cmd->require_subcommand(1);
  CLI::App* check = cmd->add_subcommand("check", "Validate scenario files without running them");
  auto sets = std::make_shared<std::vector<std::string>>();
  check->add_option("FILE", *files, "scenario YAML files")->required();
  addSetOption(check, *sets);
  check->callback([files, sets] {
    for (const auto& f : *files) {
      const auto sc = exo::scenarios::loadScenario(f, *sets);
      exo::scenarios::checkPlans(sc, sc.controllers);
      std::cout << f << ": ok (" << sc.name << ", "
                << (sc.mode == exo::scenarios::RunMode::kExoOnly ? "exo only, " : "") << sc.duration << " s, "
                << sc.controllers.size() << " controllers, subject " << sc.subject << ")\n";
    }
  });
}

/// `exozero train CONFIG.yaml [--out DIR] [--resume] [--updates N] [--workers K]`
void addTrainCommand(CLI::App& app, int& exitCode) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train", "Train the aitsmc gain policy with PPO (mpirun -np N exozero train ... for MPI ranks)");
  cmd->add_option("CONFIG", a->config, "training configuration YAML (e.g. policies/aitsmc_default.train.yaml)")
      ->required();
  cmd->add_option("--out", a->out, "output directory (default runs/train_<config name>)");
  cmd->add_flag("--resume", a->resume, "continue from OUT/checkpoint.ckpt");
  cmd->add_option("--updates", a->updates, "PPO updates in all (default: the config's)")->check(countFrom(1));
  cmd->add_option("--workers", a->workers, "rollout worker threads per process (default: the config's)")->check(countFrom(1));
  cmd->callback([a, &exitCode] { exitCode = runTrain(*a); });
}

/// `exozero evaluate --policy FILE --scenarios A,B --subjects N [--seed S] ...`
void addEvaluateCommand(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Every controller on held-out subjects: metric distributions, paired differences, wins");
  cmd->add_option("--policy", a->policy, "aitsmc gain policy (default policies/aitsmc_default.policy)");
  cmd->add_option("--scenarios", a->scenarios, "scenario files")->delimiter(',')->required();
  cmd->add_option("--subjects", a->subjects, "subjects sampled from the population with --seed (default 8)")->check(countFrom(0));
  cmd->add_option("--seed", a->seed, "population seed of the held-out subjects (default 9000; training uses 1000)")
      ->check(countFrom(0));
  cmd->add_flag("--no-presets", a->noPresets, "without the four preset subjects");
  cmd->add_option("--controllers", a->controllers, "comma-separated (default none,gravity,smc,itsmc,passivity,aitsmc)")
      ->check(controllerNames(false));
  cmd->add_option("--duration", a->duration, "simulated time per run [s] (default: each scenario's)")
      ->check(numberIn(0, 3600, true, " s"));
  cmd->add_option("--threads", a->threads, "parallel runs (default 1)")->check(countFrom(1));
  cmd->add_option("--out", a->out, "output directory: summary.json, jobs/ (an interrupted run resumes)");
  cmd->add_flag("--keep-series", a->keepSeries, "keep every run's time series in DIR/series.h5, one group per "
                                                "scenario, subject and run, at each scenario's output rate");
  cmd->add_option("--repeats", a->repeats, "runs per scenario and subject, each with the human's motor noise "
                                           "reseeded (needs human.motor_noise > 0 to differ); default 1")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--json", a->json, "print summary.json instead of the table");
  cmd->callback([a] { runEvaluateCommand(*a); });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exozero: zero-force (transparent) control of upper-limb exoskeletons"};
  app.set_version_flag("--version", std::string("exozero ") + exo::kVersion);
  app.require_subcommand(1);
  addInfoCommand(app);
  addKinematicsCommand(app);
  addExportUrdfCommand(app);
  addExoSimCommand(app);
  addHumanCommand(app);
  addBenchCommand(app);
  addExportGltfCommand(app);
  addViewCommand(app);
  std::string commandLine = "exozero";  // for provenance records (tune)
  for (int i = 1; i < argc; ++i) commandLine += std::string(" ") + argv[i];
  addTuneCommand(app, commandLine);
  addMeshInertiaCommand(app);
  addMeshGenCommand(app);
  addCompareCommand(app);
  addRunCommand(app);
  addScenarioCommand(app);
  addSweepCommand(app);
  addFaultsCommand(app);
  addAnalyzeCommand(app);
  int exitCode = 0;
  addTrainCommand(app, exitCode);
  addEvaluateCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const std::exception& e) {  // only main catches: one line, non-zero exit
    std::string m = e.what();          // a bad option (CLI11) or a bad file or value (exo::Error)
    std::replace(m.begin(), m.end(), '\n', ' ');
    std::cerr << "exozero: error: " << m << '\n';
    return 1;
  }
  return exitCode;
}
