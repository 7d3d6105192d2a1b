#include "scenarios/experiments/tune.h"

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>

#include "control/registry.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/version.h"
#include "human_model/population.h"
#include "human_model/subject_io.h"
#include "learning/cmaes.h"
#include "scenarios/format/scenario.h"
#include "scenarios/reports/metrics.h"
#include "scenarios/run/runner.h"

namespace exo::scenarios {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Every status a run can end with (RunResult::status), for the MPI exchange of run records.
const std::vector<std::string>& runStatuses() {
  static const std::vector<std::string> v = {"ok", "safety_stop", "human_off_intention", "non-finite state",
                                             "diverged", "integrator failed", "evaluation_limit", "not applicable"};
  return v;
}

/// Over MPI: every rank filled the run records and costs of its own runs (i % ranks == rank);
/// afterwards every rank holds all of them. Each run travels as five numbers (status, ISE, CE,
/// chattering, cost) summed over the ranks, where every other rank adds zeros: exact.
void gatherRuns(learning::Communicator& comm, const std::vector<Scenario>& runs, std::vector<json>& out,
                std::vector<double>& cost, std::size_t rank, std::size_t ranks) {
  constexpr std::size_t kWidth = 5;
  const auto& statuses = runStatuses();
  std::vector<double> buf(out.size() * kWidth, 0.0);
  for (std::size_t i = rank; i < out.size(); i += ranks) {
    const auto it = std::find(statuses.begin(), statuses.end(), out[i]["status"].get<std::string>());
    EXO_THROW_UNLESS(it != statuses.end(), "tune over MPI: run status '{}' has no code (add it to runStatuses)",
                     out[i]["status"].get<std::string>());
    double* b = &buf[i * kWidth];
    b[0] = static_cast<double>(it - statuses.begin());
    b[1] = out[i].value("ISE", 0.0);
    b[2] = out[i].value("CE", 0.0);
    b[3] = out[i].value("chattering", 0.0);
    b[4] = cost[i];
  }
  comm.allreduceSum(buf.data(), buf.size());
  const std::size_t nRuns = runs.size();
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double* b = &buf[i * kWidth];
    const Scenario& r = runs[i % nRuns];
    json m = {{"scenario", r.name}, {"subject", r.subject}, {"status", statuses.at(static_cast<std::size_t>(b[0]))}};
    if (b[0] == 0) m.update({{"ISE", b[1]}, {"CE", b[2]}, {"chattering", b[3]}});
    m["cost"] = b[4];
    cost[i] = b[4];
    out[i] = std::move(m);
  }
}

/// A linear coordinate spans this many units across its box (a log coordinate spans ln(hi/lo)),
/// so one sigma0 suits both kinds.
constexpr double kLinearWidth = 4.0;

/// The search box of one registry field (inside the table's valid range).
struct FieldBox {
  std::string key;
  std::string scale;  ///< log | log_above_one | linear
  double lo, hi;
};

double defaultOf(const control::ControllerInfo& info, const std::string& key) {
  for (const auto& f : info.fields)
    if (f.key == key) return f.defaults.at(0);
  EXO_THROW("tune: controller {} has no parameter '{}'", info.name, key);
}

/// Every tunable field of the controller's table with its search box (docs/controllers.md "Tuned baselines"
/// lists them). Not tuned: the policy safety bounds k1_max..k3_max (they bound the K boxes
/// instead), and for aitsmc the parameters its gain policy is pinned to (alpha1, alpha2, gamma,
/// s0, boundary_layer) and those that change the dynamics it was trained on (kappa,
/// accel_cutoff_hz): its fixed gains K1..K3 are what `policy: fixed` runs and what the policy's
/// action bounds are centred on when it is trained.
std::vector<FieldBox> boxesFor(const std::string& controller) {
  if (controller == "smc")
    return {{"alpha1", "log", 1e-2, 1e3}, {"k1", "log", 1e-3, 1e3}, {"boundary_layer", "log", 1e-3, 1e3},
            {"kappa", "linear", 0.0, 0.9}, {"accel_cutoff_hz", "log", 1.0, 500.0}};
  if (controller == "itsmc" || controller == "aitsmc") {
    const control::ControllerInfo& info = control::findControllerInfo(controller);
    const double k1Max = std::min(100.0, defaultOf(info, "k1_max"));
    const double k2Max = std::min(100.0, defaultOf(info, "k2_max"));
    const double k3Max = std::min(10.0, defaultOf(info, "k3_max"));
    std::vector<FieldBox> gains = {{"k1", "log", 1e-3, k1Max}, {"k2", "log", 1e-5, k2Max},
                                   {"k3", "log_above_one", 1.001, k3Max}};
    if (controller == "aitsmc") return gains;
    std::vector<FieldBox> b = {{"alpha1", "log", 1e-2, 1e3}, {"alpha2", "log", 1e-2, 1e3},
                               {"gamma", "linear", 0.05, 1.95}, {"s0", "log", 1e-2, 100.0}};
    b.insert(b.end(), gains.begin(), gains.end());
    b.push_back({"boundary_layer", "log", 1e-3, 100.0});
    b.push_back({"kappa", "linear", 0.0, 0.9});
    b.push_back({"accel_cutoff_hz", "log", 1.0, 500.0});
    return b;
  }
  if (controller == "passivity")
    return {{"admittance_inertia", "log", 1e-4, 10.0}, {"admittance_damping", "log", 1e-3, 100.0},
            {"lambda", "log", 1e-2, 1e3},               {"kd", "log", 1e-3, 1e3},
            {"adaptation_gain", "log", 1e-3, 1e3},      {"theta_min", "linear", 0.0, 0.99},
            {"theta_max", "log", 1.01, 100.0},          {"friction_compensation", "linear", 0.0, 1.0}};
  EXO_THROW("--controller: expected smc, itsmc, aitsmc or passivity, got '{}'", controller);
}

const control::FieldSpec& fieldOf(const control::ControllerInfo& info, const std::string& key) {
  for (const auto& f : info.fields)
    if (f.key == key) return f;
  EXO_THROW("tune: controller {} has no parameter '{}'", info.name, key);
}

/// FNV-1a 64 of a text (tells saved searches apart; not a security hash).
std::string fingerprint(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

// Exact serialisation of the CMA-ES state: every double as its 64-bit pattern.
json bits(double x) { return std::bit_cast<std::uint64_t>(x); }
double unbits(const json& j) { return std::bit_cast<double>(j.get<std::uint64_t>()); }
json bits(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(bits(v[i]));
  return a;
}
Eigen::VectorXd unbitsVector(const json& a) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) v[static_cast<Eigen::Index>(i)] = unbits(a[i]);
  return v;
}

json saveCmaes(const learning::CmaesState& s) {
  json c = json::array();
  for (Eigen::Index i = 0; i < s.C.rows(); ++i)
    for (Eigen::Index k = 0; k < s.C.cols(); ++k) c.push_back(bits(s.C(i, k)));
  json h = json::array();
  for (double x : s.history) h.push_back(bits(x));
  return {{"n", s.n}, {"restart", s.restart}, {"lambda", s.lambda}, {"generation", s.generation},
          {"evaluations", s.evaluations}, {"mean", bits(s.mean)}, {"pc", bits(s.pc)}, {"ps", bits(s.ps)},
          {"C", c}, {"sigma", bits(s.sigma)}, {"history", h}, {"best_x", bits(s.bestX)},
          {"best_f", bits(s.bestF)}, {"has_best", s.hasBest}, {"finished", s.finished}};
}

learning::CmaesState loadCmaes(const json& j) {
  learning::CmaesState s;
  s.n = j.at("n").get<int>();
  s.restart = j.at("restart").get<int>();
  s.lambda = j.at("lambda").get<int>();
  s.generation = j.at("generation").get<int>();
  s.evaluations = j.at("evaluations").get<long>();
  s.mean = unbitsVector(j.at("mean"));
  s.pc = unbitsVector(j.at("pc"));
  s.ps = unbitsVector(j.at("ps"));
  const Eigen::VectorXd c = unbitsVector(j.at("C"));
  EXO_THROW_UNLESS(c.size() == static_cast<Eigen::Index>(s.n) * s.n, "key 'cmaes.C': expected {} numbers", s.n * s.n);
  s.C.resize(s.n, s.n);
  for (int i = 0; i < s.n; ++i)
    for (int k = 0; k < s.n; ++k) s.C(i, k) = c[i * s.n + k];
  s.sigma = unbits(j.at("sigma"));
  for (const auto& x : j.at("history")) s.history.push_back(unbits(x));
  s.bestX = unbitsVector(j.at("best_x"));
  s.bestF = unbits(j.at("best_f"));
  s.hasBest = j.at("has_best").get<bool>();
  s.finished = j.at("finished").get<bool>();
  return s;
}

json valuesJson(const control::ParamValues& v) {
  json j = json::object();
  for (const auto& [k, x] : v) j[k] = x.size() == 1 ? json(x[0]) : json(x);
  return j;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// The first key where two option objects differ ("" if none), as a dotted path.
std::string firstDifference(const json& a, const json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      if (!b.contains(k)) return path + "." + k;
      const std::string d = firstDifference(v, b.at(k), path + "." + k);
      if (!d.empty()) return d;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k)) return path + "." + k;
    return "";
  }
  return a == b ? "" : path;
}

}  // namespace

std::vector<TuneCoordinate> tuneSpace(const std::string& controller, PerJointMode mode) {
  const std::vector<FieldBox> boxes = boxesFor(controller);
  const control::ControllerInfo& info = control::findControllerInfo(controller);
  std::vector<TuneCoordinate> space;
  for (const FieldBox& b : boxes) {
    const control::FieldSpec& f = fieldOf(info, b.key);
    EXO_DEMAND(b.lo >= f.lo && b.hi <= f.hi && b.lo < b.hi, "tune box of {} outside its table range", b.key);
    const bool aboveOne = b.scale == "log_above_one";
    const double shift = aboveOne ? 1.0 : 0.0;
    for (double d : f.defaults)
      EXO_THROW_UNLESS(d >= b.lo && d <= b.hi,
                       "tune: the registry default of {}.{} ({}) is outside its search box [{}, {}]; the start "
                       "point must lie in the box", controller, b.key, d, b.lo, b.hi);
    if (f.defaults.size() == 5 && mode == PerJointMode::kShared) {
      EXO_DEMAND(b.scale != "linear", "per-joint field {} must be on a log scale", b.key);
      // One log factor c on the start profile: v_j = shift + (d_j - shift) e^c.
      double lo = -INFINITY, hi = INFINITY;
      for (double d : f.defaults) {
        lo = std::max(lo, std::log((b.lo - shift) / (d - shift)));
        hi = std::min(hi, std::log((b.hi - shift) / (d - shift)));
      }
      space.push_back({b.key, -1, aboveOne ? "shared_log_above_one" : "shared_log", lo, hi, 0.0});
      continue;
    }
    for (std::size_t j = 0; j < f.defaults.size(); ++j) {
      const double d = f.defaults[j];
      const int joint = f.defaults.size() == 5 ? static_cast<int>(j) : -1;
      if (b.scale == "linear")
        space.push_back({b.key, joint, "linear", 0.0, kLinearWidth, kLinearWidth * (d - b.lo) / (b.hi - b.lo)});
      else
        space.push_back({b.key, joint, b.scale, std::log(b.lo - shift), std::log(b.hi - shift), std::log(d - shift)});
    }
  }
  return space;
}

control::ParamValues tuneValues(const std::string& controller, const std::vector<TuneCoordinate>& space,
                                const std::vector<double>& x) {
  EXO_DEMAND(x.size() == space.size(), "{} coordinates for a space of {}", x.size(), space.size());
  const control::ControllerInfo& info = control::findControllerInfo(controller);
  const std::vector<FieldBox> boxes = boxesFor(controller);
  control::ParamValues v;
  for (std::size_t i = 0; i < space.size(); ++i) {
    const TuneCoordinate& c = space[i];
    const double y = std::clamp(x[i], c.lo, c.hi);  // callers pass box points; round-off only
    const control::FieldSpec& f = fieldOf(info, c.key);
    const FieldBox& b = *std::find_if(boxes.begin(), boxes.end(), [&](const FieldBox& fb) { return fb.key == c.key; });
    std::vector<double>& out = v[c.key];
    if (out.empty()) out.assign(f.defaults.size(), 0.0);
    auto inBox = [&](double value) { return std::clamp(value, b.lo, b.hi); };  // exp/log round-off only
    if (c.scale == "shared_log" || c.scale == "shared_log_above_one") {
      const double shift = c.scale == "shared_log" ? 0.0 : 1.0;
      for (std::size_t j = 0; j < 5; ++j) out[j] = inBox(shift + (f.defaults[j] - shift) * std::exp(y));
      continue;
    }
    double value = 0;
    if (c.scale == "linear") value = b.lo + (b.hi - b.lo) * y / kLinearWidth;
    else if (c.scale == "log") value = std::exp(y);
    else value = 1.0 + std::exp(y);
    out[c.joint < 0 ? 0 : static_cast<std::size_t>(c.joint)] = inBox(value);
  }
  return v;
}

std::string gitCommitOf(const fs::path& dir) {
  std::error_code ec;
  for (fs::path d = fs::absolute(dir, ec); !d.empty(); d = d.parent_path()) {
    const fs::path git = d / ".git";
    if (fs::is_directory(git, ec)) {
      auto firstLine = [](const fs::path& f) {
        std::ifstream in(f);
        std::string line;
        std::getline(in, line);
        return line;
      };
      std::string head = firstLine(git / "HEAD");
      if (head.rfind("ref: ", 0) != 0) return head.empty() ? "unknown" : head;
      const std::string ref = head.substr(5);
      if (fs::exists(git / ref, ec)) return firstLine(git / ref);
      std::ifstream packed(git / "packed-refs");
      for (std::string line; std::getline(packed, line);)
        if (line.size() > 41 && line.substr(41) == ref) return line.substr(0, 40);
      return "unknown";
    }
    if (d == d.parent_path()) break;
  }
  return "unknown";
}

TuneResult runTune(const TuneOptions& o, std::ostream* progress) {
  const std::vector<TuneCoordinate> space = tuneSpace(o.controller, o.perJoint);
  const control::ControllerInfo& info = control::findControllerInfo(o.controller);
  EXO_THROW_UNLESS(!o.scenarios.empty(), "--scenarios: at least one training scenario is needed");
  EXO_THROW_UNLESS(o.duration > 0 && std::isfinite(o.duration), "--duration: expected a number > 0 s, got {}", o.duration);
  EXO_THROW_UNLESS(o.maxEvaluations >= 2, "--evaluations: expected a whole number >= 2 (the start point and one "
                   "candidate), got {}", o.maxEvaluations);
  EXO_THROW_UNLESS(o.threads >= 1 && o.threads <= 64, "--threads: expected a whole number in [1, 64], got {}", o.threads);
  EXO_THROW_UNLESS(o.sigma0 > 0 && std::isfinite(o.sigma0), "--sigma: expected a number > 0, got {}", o.sigma0);
  EXO_THROW_UNLESS(o.lambda == 0 || o.lambda >= 4, "--lambda: expected 0 (default) or a whole number >= 4, got {}", o.lambda);
  EXO_THROW_UNLESS(o.ceWeight >= 0 && o.chatteringWeight >= 0 && o.failurePenalty > 0,
                   "tune: the objective weights must be >= 0 and the failure penalty > 0");

  // Training subjects and runs (subject-major within each scenario).
  std::vector<human::HumanParams> subjects;
  if (!o.subjectList.empty())
    for (const std::string& s : o.subjectList) subjects.push_back(human::resolveSubject(s));
  else {
    EXO_THROW_UNLESS(o.subjects >= 1 && o.subjects <= 10000, "--subjects: expected a whole number in [1, 10000] "
                     "or a list of subjects, got {}", o.subjects);
    const human::PopulationSampler sampler(o.subjectSeed);
    for (int i = 0; i < o.subjects; ++i) subjects.push_back(sampler.sample(static_cast<std::uint64_t>(i)));
  }
  std::vector<Scenario> runs;
  json scenarioJson = json::array(), conditions = json::array();
  std::vector<std::string> scenarioFiles, subjectNames;
  for (const auto& s : subjects) subjectNames.push_back(s.name);
  bool defaultConditions = true;
  const json defaults = toJson(Scenario{});
  for (const fs::path& f : o.scenarios) {
    const Scenario base = loadScenario(f);
    EXO_THROW_UNLESS(base.mode == RunMode::kCoSimulation, "--scenarios: {} is exo-only; tuning needs co-simulation "
                     "scenarios (the training subjects wear the exo)", f.string());
    const json bj = toJson(base);
    scenarioFiles.push_back(f.string());
    scenarioJson.push_back(bj);
    conditions.push_back({{"scenario", base.name}, {"sensors", bj.at("sensors")},
                          {"nominal_model_errors", bj.at("nominal_model_errors")}});
    defaultConditions = defaultConditions && bj.at("sensors") == defaults.at("sensors") &&
                        bj.at("nominal_model_errors") == defaults.at("nominal_model_errors");
    for (const auto& subj : subjects) runs.push_back(withSubject(base, subj));
  }
  const std::string conditionText =
      defaultConditions
          ? fmt::format("scenario defaults: realistic sensors (load-cell force noise {} N, delay {} s) and realistic "
                        "nominal-model errors (mass {}, friction {})",
                        defaults["sensors"]["load_cell"].value("force_noise", json()).dump(),
                        defaults["sensors"]["load_cell"].value("delay", json()).dump(),
                        defaults["nominal_model_errors"].value("mass", json()).dump(),
                        defaults["nominal_model_errors"].value("friction", json()).dump())
          : "the training scenarios' own sensors and nominal-model errors, not all the defaults (tune.json "
            "'conditions')";
  const std::string objectiveText = fmt::format(
      "mean over runs of ISE(E) + {} CE + {} chattering; {} per run that does not end ok", o.ceWeight,
      o.chatteringWeight, o.failurePenalty);
  const std::string method =
      fmt::format("CMA-ES (mu/mu_w, lambda) with IPOP restarts, exozero tune, per-joint {}",
                  o.perJoint == PerJointMode::kShared ? "shared factor" : "free");

  json spaceJson = json::array();
  for (const auto& c : space)
    spaceJson.push_back({{"key", c.key}, {"joint", c.joint}, {"scale", c.scale}, {"lo", c.lo}, {"hi", c.hi},
                         {"start", c.start}});
  // Everything the numbers depend on (not the thread count, the output directory or the command).
  const json optionsJson = {
      {"controller", o.controller}, {"scenarios", scenarioJson}, {"subjects", subjectNames},
      {"subject_seed", o.subjectList.empty() ? json(o.subjectSeed) : json(nullptr)},
      {"duration", o.duration}, {"ce_weight", o.ceWeight}, {"chattering_weight", o.chatteringWeight},
      {"failure_penalty", o.failurePenalty}, {"evaluations", o.maxEvaluations}, {"seed", o.seed},
      {"sigma0", o.sigma0}, {"lambda", o.lambda},
      {"per_joint", o.perJoint == PerJointMode::kShared ? "shared" : "free"}, {"space", spaceJson},
      {"exozero", kVersion}};
  const std::string signature = fingerprint(optionsJson.dump());

  learning::CmaesOptions copt;
  copt.mean0.resize(static_cast<Eigen::Index>(space.size()));
  for (std::size_t i = 0; i < space.size(); ++i) copt.mean0[static_cast<Eigen::Index>(i)] = space[i].start;
  copt.sigma0 = o.sigma0;
  copt.lambda0 = o.lambda;
  copt.seed = o.seed;
  learning::BoxTransform box;
  box.lo.resize(copt.mean0.size());
  box.hi.resize(copt.mean0.size());
  for (std::size_t i = 0; i < space.size(); ++i) {
    box.lo[static_cast<Eigen::Index>(i)] = space[i].lo;
    box.hi[static_cast<Eigen::Index>(i)] = space[i].hi;
  }

  // Saved state (resume).
  const fs::path stateFile = o.out.empty() ? fs::path() : o.out / "tune_state.json";
  json points = json::array();
  int generations = 0;
  std::optional<learning::Cmaes> cma;
  if (!stateFile.empty() && fs::exists(stateFile)) {
    json st;
    try {
      st = json::parse(readFile(stateFile));
    } catch (const json::exception& e) {
      EXO_THROW("{}: unreadable tune state ({}); remove it to start again", stateFile.string(), e.what());
    }
    if (st.value("signature", "") != signature) {
      const std::string d = st.contains("options") ? firstDifference(st["options"], optionsJson, "options") : "";
      EXO_THROW("{}: key '{}': the saved tune used other options; use the same options, another --out, or remove "
                "the file", stateFile.string(), d.empty() ? "signature" : d.substr(0));
    }
    try {
      points = st.at("points");
      generations = st.at("generations").get<int>();
      cma.emplace(copt, loadCmaes(st.at("cmaes")));
    } catch (const json::exception& e) {
      EXO_THROW("{}: damaged tune state ({}); remove it to start again", stateFile.string(), e.what());
    }
  } else {
    cma.emplace(copt);
  }

  const std::size_t rank = o.comm ? static_cast<std::size_t>(o.comm->rank()) : 0;
  const std::size_t ranks = o.comm ? static_cast<std::size_t>(o.comm->size()) : 1;
  const auto started = std::chrono::steady_clock::now();
  TuneResult result;
  const std::size_t nRuns = runs.size();
  const control::ParamValues startValues = [&] {
    control::ParamValues v;  // the registry defaults of the tuned fields, exactly
    for (const auto& c : space) v[c.key] = fieldOf(info, c.key).defaults;
    return v;
  }();
  // Evaluates points (one job per point and run, in parallel); appends them to `points`.
  auto evaluate = [&](const std::vector<control::ParamValues>& values, int generation, int restart) {
    std::vector<json> out(values.size() * nRuns);
    std::vector<double> cost(out.size(), 0.0);
    parallelFor(out.size(), o.threads, [&](std::size_t i) {
      if (i % ranks != rank) return;  // another rank's run
      const std::size_t p = i / nRuns, r = i % nRuns;
      const ControllerSpec spec{o.controller, values[p], {}, o.controller == "aitsmc" ? "fixed" : ""};
      const RunResult rr = runController(runs[r], spec, o.duration);
      json m = {{"scenario", runs[r].name}, {"subject", runs[r].subject}, {"status", rr.status}};
      if (rr.status == "ok") {
        const double ise = calcErrorMetrics(rr.series.t, rr.series.tauTrue).ise;
        const double ce = calcControlEnergy(rr.series.t, rr.series.uApplied);
        const double ch = calcChatteringIndex(rr.series.t, rr.series.uCommand);
        cost[i] = ise + o.ceWeight * ce + o.chatteringWeight * ch;
        m.update({{"ISE", ise}, {"CE", ce}, {"chattering", ch}});
      } else {
        cost[i] = o.failurePenalty;
      }
      m["cost"] = cost[i];
      out[i] = std::move(m);
    });
    if (ranks > 1) gatherRuns(*o.comm, runs, out, cost, rank, ranks);
    std::vector<double> objective(values.size(), 0.0);
    for (std::size_t p = 0; p < values.size(); ++p) {
      json perRun = json::array();
      int failed = 0;
      for (std::size_t r = 0; r < nRuns; ++r) {
        objective[p] += cost[p * nRuns + r];
        failed += out[p * nRuns + r]["status"] != "ok";
        perRun.push_back(std::move(out[p * nRuns + r]));
      }
      objective[p] /= static_cast<double>(nRuns);
      points.push_back({{"index", points.size()}, {"generation", generation}, {"restart", restart},
                        {"params", valuesJson(values[p])}, {"objective", objective[p]}, {"failed_runs", failed},
                        {"runs", perRun}});
    }
    result.simulated += static_cast<int>(values.size());
    return objective;
  };
  auto save = [&] {
    if (stateFile.empty() || rank != 0) return;
    writeFileAtomically(stateFile, json{{"format", "exozero tune state 1"}, {"signature", signature},
                                        {"options", optionsJson}, {"generations", generations},
                                        {"cmaes", saveCmaes(cma->state())}, {"points", points}}
                                       .dump(1));
  };
  auto bestIndex = [&] {
    std::size_t b = 0;
    for (std::size_t i = 1; i < points.size(); ++i)
      if (points[i]["objective"].get<double>() < points[b]["objective"].get<double>()) b = i;
    return b;
  };

  const auto budget = static_cast<std::size_t>(o.maxEvaluations);
  if (points.empty()) {  // evaluation 0: the start point, the registry defaults
    evaluate({startValues}, -1, 0);
    save();
  }
  int thisCall = 0;
  while (points.size() < budget && !cma->finished()) {
    const int restart = cma->state().restart, lambda = cma->lambda();
    const std::vector<Eigen::VectorXd> xs = cma->ask();
    const std::size_t take = std::min<std::size_t>(static_cast<std::size_t>(lambda), budget - points.size());
    std::vector<control::ParamValues> values;
    for (std::size_t k = 0; k < take; ++k) {
      const Eigen::VectorXd y = box.apply(xs[k]);
      values.push_back(tuneValues(o.controller, space, std::vector<double>(y.data(), y.data() + y.size())));
    }
    const std::vector<double> f = evaluate(values, generations, restart);
    if (take == static_cast<std::size_t>(lambda)) cma->tell(f);  // a cut last generation only counts for the best
    ++generations;
    save();
    if (progress && rank == 0) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const double eta = result.simulated > 0 ? elapsed / result.simulated * static_cast<double>(budget - points.size()) : 0.0;
      *progress << fmt::format("tune {}: generation {} (restart {}, lambda {}), evaluations {}/{}, generation best "
                               "J = {:.6g}, best J = {:.6g}, sigma = {:.3g}, {:.0f} s, ETA {:.0f} s\n",
                               o.controller, generations, restart, lambda, points.size(), budget,
                               *std::min_element(f.begin(), f.end()), points[bestIndex()]["objective"].get<double>(),
                               cma->state().sigma, elapsed, eta)
                << std::flush;
    }
    if (o.stopAfterGenerations > 0 && ++thisCall >= o.stopAfterGenerations && points.size() < budget) break;
  }

  const std::size_t b = bestIndex();
  for (const auto& [k, v] : points[b]["params"].items())
    result.best[k] = v.is_array() ? v.get<std::vector<double>>() : std::vector<double>{v.get<double>()};
  result.bestObjective = points[b]["objective"].get<double>();
  result.startObjective = points[0]["objective"].get<double>();
  result.evaluations = static_cast<int>(points.size());
  result.complete = points.size() >= budget || cma->finished();
  if (!result.complete) return result;

  const std::string date = utcNow();
  const json tuning = {
      {"method", method},
      {"evaluations", result.evaluations},
      {"subjects", static_cast<int>(subjects.size())},
      {"subject_list", subjectNames},
      {"seed", o.subjectList.empty() ? json(o.subjectSeed) : json(nullptr)},
      {"scenarios", static_cast<int>(o.scenarios.size())},
      {"scenario_files", scenarioFiles},
      {"duration", o.duration},
      {"conditions", conditionText},
      {"objective", objectiveText},
      {"date", date},
      {"commit", o.commit.empty() ? "unknown" : o.commit},
      {"command", o.command},
      {"source", fmt::format("control/tuned/{}.json (OUT/tuned.json of the command)", o.controller)},
      {"cmaes_seed", o.seed},
      {"objective_start", result.startObjective},
      {"objective_best", result.bestObjective},
      {"best_evaluation", b}};
  result.tuned = {{"controller", o.controller}, {"params", points[b]["params"]}, {"tuning", tuning}};
  const auto& st = cma->state();
  result.report = {{"controller", o.controller},
                   {"objective", objectiveText},
                   {"method", method},
                   {"weights", {{"CE", o.ceWeight}, {"chattering", o.chatteringWeight}}},
                   {"failure_penalty", o.failurePenalty},
                   {"scenarios", scenarioFiles},
                   {"subjects", subjectNames},
                   {"subject_seed", o.subjectList.empty() ? json(o.subjectSeed) : json(nullptr)},
                   {"duration", o.duration},
                   {"conditions", conditions},
                   {"conditions_summary", conditionText},
                   {"space", spaceJson},
                   {"best", points[b]["params"]},
                   {"best_objective", result.bestObjective},
                   {"best_evaluation", b},
                   {"best_runs", points[b]["runs"]},
                   {"start", points[0]["params"]},
                   {"start_objective", result.startObjective},
                   {"start_runs", points[0]["runs"]},
                   {"evaluations", result.evaluations},
                   {"budget", o.maxEvaluations},
                   {"generations", generations},
                   {"restarts", st.restart},
                   {"final_sigma", st.sigma},
                   {"cmaes_seed", o.seed},
                   {"date", date},
                   {"commit", o.commit.empty() ? "unknown" : o.commit},
                   {"command", o.command}};
  if (!o.out.empty() && rank == 0) {
    writeFileAtomically(o.out / "tune.json", result.report.dump(2));
    writeFileAtomically(o.out / "tuned.json", result.tuned.dump(2) + "\n");
  }
  return result;
}

}  // namespace exo::scenarios
