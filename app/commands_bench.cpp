// `exozero bench world [--json] [--quick] [--duration S] [--scenario FILE]`: the speed of the
// world through the run path (plan + loop), judged where users look (docs/architecture.md "Design decisions").
//
//  1. The default world: the main job's scenario (scenarios/paper_scenario1.yaml, its human,
//     cuffs and sensors) with itsmc, compiled into a plan and run by the loop, best of 3 over
//     the scenario's duration: simulated time over process CPU time (one thread) =
//     default_realtime_factor, the wall-clock factor beside it.
//  2. default_metric_error: the largest relative difference of the comparison metrics (ISE and
//     each cuff's RMS force, for none, gravity and itsmc) between the default settings and a
//     full-fidelity reference (RK-Merson at 1e-9, the motor command every period, the Simbody
//     nominal model).
//  3. One row per configuration (integrator and accuracy, nominal model, motor command rate,
//     strap stiffness, exo alone): CPU and wall factors, integrator steps and
//     dynamics evaluations per period, the itsmc metrics' error against the reference of the
//     same world and the joint error at the end.
//  4. Simbody's floor: CPU time of one dynamics evaluation of the default world.
//  5. N default worlds on N threads (N = 1, 2).
// Wall time is noisy on a shared machine: compare the rows of one run; the CPU columns much
// less so.
#include <time.h>

#include <Eigen/Geometry>
#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/commands.h"
#include "control/registry.h"
#include "control/sliding_mode.h"
#include "coupling/world.h"
#include "human_model/motor_control.h"
#include "scenarios/reports/metrics.h"
#include "scenarios/run/episode.h"
#include "scenarios/run/plan.h"

namespace exo::app {

namespace {

using coupling::IntegratorKind;

double cpuSeconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double loadAverage() {
  std::ifstream in("/proc/loadavg");
  double l = -1;
  in >> l;
  return l;
}

/// A timed run of a plan through the loop (construction not timed).
struct Timed {
  double simulated{0}, wall{0}, cpu{0};
  std::uint64_t steps{0}, evaluations{0};
  long periods{0};
  ExoVector exoQ;
  Vector5 humanQ{Vector5::Zero()};
  scenarios::RunResult result;
};

Timed timePlan(scenarios::RunPlan plan, clockid_t clock) {
  scenarios::Episode e(std::move(plan));
  Timed r;
  const std::uint64_t s0 = e.world().integratorSteps(), ev0 = e.world().integratorEvaluations();
  const double cpu0 = cpuSeconds(clock), t0 = e.world().time();
  const auto wall0 = std::chrono::steady_clock::now();
  while (!e.finished()) e.advance();
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r.cpu = cpuSeconds(clock) - cpu0;
  r.simulated = e.world().time() - t0;
  r.periods = e.index();
  r.steps = e.world().integratorSteps() - s0;
  r.evaluations = e.world().integratorEvaluations() - ev0;
  r.exoQ = e.truth().exoQ;
  r.humanQ = e.truth().humanQ;
  r.result = e.takeResult();
  return r;
}

/// The comparison metrics of a run: ISE of the true E and each cuff's RMS force.
std::map<std::string, double> comparisonMetrics(const scenarios::RunResult& r) {
  std::map<std::string, double> m;
  const scenarios::RunSeries& s = r.series;
  if (!r.completed() || s.t.size() < 2) return m;
  m["ISE"] = scenarios::calcErrorMetrics(s.t, s.tauTrue).ise;
  for (std::size_t c = 0; c < s.cuffNames.size(); ++c)
    m["cuff_rms." + s.cuffNames[c]] = scenarios::calcForceMetrics(s.t, s.cuffForce[c]).rms;
  return m;
}

/// max over the metrics of |a - ref| / |ref|; infinite when a run did not complete.
double maxRelativeDifference(const std::map<std::string, double>& a, const std::map<std::string, double>& ref) {
  if (a.empty() || a.size() != ref.size()) return std::numeric_limits<double>::infinity();
  double e = 0;
  for (const auto& [k, v] : ref) e = std::max(e, std::abs(a.at(k) - v) / std::max(std::abs(v), 1e-300));
  return e;
}

nlohmann::json toJson(const std::map<std::string, double>& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : m) j[k] = v;
  return j;
}

enum class WorldKind { kFull, kExoAlone };

/// One bench configuration: a change of the default plan.
struct Config {
  WorldKind world{WorldKind::kFull};
  IntegratorKind integrator{IntegratorKind::kRungeKuttaMerson};
  double accuracy{1e-5};
  std::optional<coupling::Dynamics> dynamics;  ///< unset: by the integrator (coupling::resolveDynamics)
  NominalBackend nominal{control::ControllerConfig{}.nominal};
  int commandEvery{1};
  double stiffness{0};  ///< 0: the scenario's cuffs
  std::string label() const {
    std::string w = world == WorldKind::kFull ? "full world" : "exo alone (F_e at the handle)";
    if (stiffness > 0) w += fmt::format(", k={:.0e} N/m", stiffness);
    if (dynamics == coupling::Dynamics::kSimbody &&
        (integrator == IntegratorKind::kHeun || integrator == IntegratorKind::kMidpoint))
      w += ", Simbody dynamics";
    if (nominal == NominalBackend::kSimbody) w += ", Simbody nominal";
    if (commandEvery > 1) w += fmt::format(", motor command every {} ms", commandEvery);
    return w;
  }
  /// Same world (the reference of a row is per world).
  std::string worldKey() const { return fmt::format("{}|{}", static_cast<int>(world), stiffness); }
};

class Bench {
 public:
  Bench(const std::filesystem::path& file, double rowDuration, const std::vector<std::string>& sets = {})
      : m_T(rowDuration) {
    m_scenario = scenarios::loadScenario(file, sets);
    m_defaultIntegrator = coupling::parseIntegratorKind(m_scenario.integrator);
    m_defaultAccuracy = m_scenario.accuracy;
  }
  const scenarios::Scenario& scenario() const { return m_scenario; }
  Config defaults() const {
    Config c;
    c.integrator = m_defaultIntegrator;
    c.accuracy = m_defaultAccuracy;
    if (!m_scenario.dynamics.empty()) c.dynamics = coupling::parseDynamics(m_scenario.dynamics);
    return c;
  }
  static Config reference(Config c) {
    c.integrator = IntegratorKind::kRungeKuttaMerson;
    c.accuracy = 1e-9;
    c.dynamics = coupling::Dynamics::kSimbody;
    c.nominal = NominalBackend::kSimbody;
    c.commandEvery = 1;
    return c;
  }

  scenarios::RunPlan plan(const Config& c, const std::string& controller, std::optional<double> duration,
                          bool record) const {
    scenarios::Scenario s = m_scenario;
    if (c.world == WorldKind::kExoAlone) {
      s.mode = scenarios::RunMode::kExoOnly;
      s.task.clear();
      for (auto& d : s.disturbances) d.body = "exo_handle";
    }
    scenarios::PlanOptions po;
    po.controller = scenarios::findControllerSpec(s, controller);
    po.duration = duration;
    po.record = record;
    scenarios::RunPlan p = scenarios::compilePlan(s, std::move(po));
    p.world.integrator = {c.integrator, c.accuracy, c.dynamics};
    p.controller->config.nominal = c.nominal;
    if (c.stiffness > 0)
      for (auto& st : p.world.straps) st.stiffness = Vector3::Constant(c.stiffness);
    if (p.human) p.human->commandEvery = c.commandEvery;
    scenarios::validate(p);
    return p;
  }

  /// The reference run of a world (itsmc), computed once.
  const Timed& referenceRun(const Config& c) {
    const std::string key = c.worldKey();
    auto it = m_refs.find(key);
    if (it == m_refs.end()) it = m_refs.emplace(key, timePlan(plan(reference(c), "itsmc", m_T, true), CLOCK_THREAD_CPUTIME_ID)).first;
    return it->second;
  }

  nlohmann::json row(const Config& c) {
    const Timed r = timePlan(plan(c, "itsmc", m_T, true), CLOCK_THREAD_CPUTIME_ID);
    const Timed& ref = referenceRun(c);
    const double dq = std::max((r.exoQ - ref.exoQ).cwiseAbs().maxCoeff(), (r.humanQ - ref.humanQ).cwiseAbs().maxCoeff());
    const double n = static_cast<double>(std::max(1L, r.periods));
    return {{"configuration", c.label()},
            {"integrator", coupling::toString(c.integrator)},
            {"accuracy", c.accuracy},
            {"dynamics", coupling::toString(coupling::resolveDynamics({c.integrator, c.accuracy, c.dynamics}))},
            {"nominal_model", toString(c.nominal)},
            {"motor_command_every", c.commandEvery},
            {"strap_stiffness", c.stiffness > 0 ? nlohmann::json(c.stiffness) : nlohmann::json("scenario")},
            {"realtime_factor", r.simulated / r.wall},
            {"realtime_factor_cpu", r.simulated / r.cpu},
            {"steps_per_period", static_cast<double>(r.steps) / n},
            {"evaluations_per_period", static_cast<double>(r.evaluations) / n},
            {"cpu_us_per_period", 1e6 * r.cpu / n},
            {"metric_error", maxRelativeDifference(comparisonMetrics(r.result), comparisonMetrics(ref.result))},
            {"error_rad", dq},
            {"status", r.result.status}};
  }

 private:
  scenarios::Scenario m_scenario;
  IntegratorKind m_defaultIntegrator{IntegratorKind::kRungeKuttaMerson};
  double m_defaultAccuracy{1e-5};
  double m_T;
  std::map<std::string, Timed> m_refs;
};

/// CPU time of one dynamics evaluation of the default world at its initial state [s]: Simbody's
/// (realize to Acceleration, every stage recomputed) or the recursive engine's (its derivative).
double evaluationCost(scenarios::RunPlan p, coupling::Dynamics dynamics) {
  p.world.integrator.dynamics = dynamics;
  coupling::World w(p.world);
  w.reset(p.q0, p.qdot0, std::nullopt, std::nullopt, p.human ? p.human->activations0 : human::MuscleVector::Zero());
  SimTK::State s = w.state();
  coupling::RecursivePlant::Y y = w.plant() ? w.plant()->y() : coupling::RecursivePlant::Y(), ydot;
  const int n = 4000;
  double best = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    const double c0 = cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
    for (int k = 0; k < n; ++k) {
      const double d = k % 2 ? -1e-9 : 1e-9;  // every call a configuration other than the last
      if (w.plant()) {
        y[w.plant()->layout().qExo] += d;  // both chains: no cached kinematics
        y[w.plant()->layout().qHuman] += d;
        w.plant()->calcDerivative(y, ydot);
      } else {
        s.updQ()[0] += d;  // invalidates Position and every later stage
        w.system().realize(s, SimTK::Stage::Acceleration);
      }
    }
    best = std::min(best, (cpuSeconds(CLOCK_THREAD_CPUTIME_ID) - c0) / n);
  }
  return best;
}

}  // namespace

int runBenchWorld(const BenchWorldOptions& opt) {
  const std::filesystem::path file = opt.scenario.empty()
                                         ? std::filesystem::path(EXOZERO_SCENARIO_DIR) / "paper_scenario1.yaml"
                                         : std::filesystem::path(opt.scenario);
  const double T = opt.duration > 0 ? opt.duration : (opt.quick ? 0.5 : 2.0);
  Bench bench(file, T, opt.sets);
  const scenarios::Scenario& sc = bench.scenario();
  // The default world runs the scenario's duration (--quick: --duration, else 2 s).
  const double defaultT = opt.quick ? std::min(opt.duration > 0 ? opt.duration : 2.0, sc.duration) : sc.duration;
  const Config def = bench.defaults();
  const Config ref = Bench::reference(def);

  // 1. The default world, best of 3 (process CPU time: everything the run costs, one thread).
  double bestCpu = 1e300, bestWall = 1e300, simulated = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const Timed r = timePlan(bench.plan(def, "itsmc", defaultT, false), CLOCK_PROCESS_CPUTIME_ID);
    EXO_THROW_UNLESS(r.result.status == "ok", "bench world: the default world ended with {}: {}", r.result.status,
                     r.result.message);
    bestCpu = std::min(bestCpu, r.cpu);
    bestWall = std::min(bestWall, r.wall);
    simulated = r.simulated;
  }
  const double defaultRtf = simulated / bestCpu, defaultRtfWall = simulated / bestWall;

  // 1b. The shipped URDF exos, the same way (itsmc, the default world's settings, best of 3): the
  // 4-DOF, the self-aligning (a passive slider), and the exported anatomical exo on the default
  // scenario.
  nlohmann::json urdfRows = nlohmann::json::array();
  const std::filesystem::path scenarioDir(EXOZERO_SCENARIO_DIR);
  const std::vector<std::pair<std::filesystem::path, std::vector<std::string>>> urdfRuns = {
      {scenarioDir / "urdf_shoulder_elbow_4dof.yaml", {}},
      {scenarioDir / "urdf_self_aligning.yaml", {}},
      {scenarioDir / "paper_scenario1.yaml", {"exo={urdf: ../exos/anatomical.urdf}"}}};
  for (const auto& [urdfFile, sets] : opt.defaultOnly ? decltype(urdfRuns){} : urdfRuns) {
    std::vector<std::string> allSets = sets;
    allSets.insert(allSets.end(), opt.sets.begin(), opt.sets.end());
    const scenarios::Scenario us = scenarios::loadScenario(urdfFile, allSets);
    scenarios::PlanOptions po;
    po.controller = scenarios::findControllerSpec(us, "itsmc");
    po.duration = std::min(defaultT, us.duration);
    po.record = false;
    double best = 1e300, sim = 0;
    std::string status;
    for (int rep = 0; rep < 3; ++rep) {
      const Timed r = timePlan(scenarios::compilePlan(us, po), CLOCK_PROCESS_CPUTIME_ID);
      best = std::min(best, r.cpu);
      sim = r.simulated;
      status = r.result.status;
    }
    urdfRows.push_back({{"scenario", urdfFile.filename().string()},
                        {"set", sets},
                        {"exo", us.exoUrdfParams->source},
                        {"joints", us.exoUrdfParams->numJoints()},
                        {"simulated_seconds", sim},
                        {"realtime_factor_cpu", sim / best},
                        {"ratio_to_default", (sim / best) / defaultRtf},
                        {"status", status}});
    if (!opt.json)
      fmt::print("URDF exo {} ({} joints, {}): {:.1f}x real time (CPU), {:.2f} of the default world's\n",
                 us.exoUrdfParams->source, us.exoUrdfParams->numJoints(), urdfFile.filename().string(), sim / best,
                 (sim / best) / defaultRtf);
  }

  // 2. The comparison metrics against the full-fidelity reference.
  nlohmann::json metrics = nlohmann::json::object();
  double metricError = 0;
  for (const char* c : {"none", "gravity", "itsmc"}) {
    const Timed a = timePlan(bench.plan(def, c, defaultT, true), CLOCK_THREAD_CPUTIME_ID);
    const Timed b = timePlan(bench.plan(ref, c, defaultT, true), CLOCK_THREAD_CPUTIME_ID);
    const auto ma = comparisonMetrics(a.result), mb = comparisonMetrics(b.result);
    const double e = maxRelativeDifference(ma, mb);
    metricError = std::max(metricError, e);
    metrics[c] = {{"default", toJson(ma)}, {"reference", toJson(mb)}, {"max_relative_difference", e}};
  }

  if (opt.defaultOnly) {
    fmt::print("{}\n", nlohmann::json{{"default_realtime_factor", defaultRtf},
                                      {"default_realtime_factor_wall", defaultRtfWall},
                                      {"default_metric_error", metricError},
                                      {"default", fmt::format("{} ({}), itsmc, {} {:.0e}, {} s", sc.name, file.string(),
                                                              coupling::toString(def.integrator), def.accuracy, defaultT)},
                                      {"reference", "Simbody dynamics, rk-merson 1e-9, motor command every period, Simbody nominal model"},
                                      {"default_metrics", metrics}}.dump(2));
    return 0;
  }

  // 3. Configurations.
  std::vector<Config> configs;
  struct Integ {
    IntegratorKind kind;
    double accuracy;
  };
  std::vector<Integ> integrators = {{IntegratorKind::kRungeKuttaMerson, 1e-5}, {IntegratorKind::kRungeKutta3, 1e-3},
                                    {IntegratorKind::kVerlet, 1e-3},           {IntegratorKind::kSemiExplicitEuler2, 1e-3},
                                    {IntegratorKind::kHeun, 1e-3},             {IntegratorKind::kMidpoint, 1e-3},
                                    {IntegratorKind::kArkodeHeun, 1e-3}};
  if (!opt.quick)
    for (IntegratorKind k : {IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams, IntegratorKind::kArkodeErk})
      integrators.push_back({k, 1e-6});
  for (const Integ& i : integrators) {
    Config c = def;
    c.integrator = i.kind;
    c.accuracy = i.accuracy;
    configs.push_back(c);
    if (i.kind == IntegratorKind::kHeun || i.kind == IntegratorKind::kMidpoint) {
      c.dynamics = coupling::Dynamics::kSimbody;  // the same scheme on the Simbody system
      configs.push_back(c);
    }
  }
  {  // the levers one at a time from the default
    Config c = def;
    c.nominal = NominalBackend::kSimbody;
    configs.push_back(c);
    for (int every : {5, 10}) {
      c = def;
      c.commandEvery = every;
      configs.push_back(c);
    }
    c = def;
    c.world = WorldKind::kExoAlone;
    configs.push_back(c);
  }
  if (!opt.quick)
    for (double k : {2e4, 2e5})
      for (const Integ& i : {Integ{IntegratorKind::kRungeKuttaMerson, 1e-5}, Integ{def.integrator, def.accuracy}}) {
        Config c = def;
        c.stiffness = k;
        c.integrator = i.kind;
        c.accuracy = i.accuracy;
        configs.push_back(c);
      }
  nlohmann::json rows = nlohmann::json::array();
  if (!opt.json) {
    fmt::print("configuration (itsmc, T = {} s)                         integrator             acc   x real   x real  steps/  evals/    us/  metric     max|dq|  status\n", T);
    fmt::print("{:<56} {:<20} {:>5} {:>8} {:>8} {:>7} {:>7} {:>6} {:>7} {:>11}\n", "", "", "", "(wall)", "(cpu)", "period",
               "period", "period", "error", "rad");
  }
  for (const Config& c : configs) {
    const nlohmann::json r = bench.row(c);
    rows.push_back(r);
    if (!opt.json)
      fmt::print("{:<56} {:<20} {:>5.0e} {:>8.2f} {:>8.2f} {:>7.2f} {:>7.2f} {:>6.1f} {:>7.1e} {:>11.2e}  {}\n",
                 r["configuration"].get<std::string>(), r["integrator"].get<std::string>(), c.accuracy,
                 r["realtime_factor"].get<double>(), r["realtime_factor_cpu"].get<double>(),
                 r["steps_per_period"].get<double>(), r["evaluations_per_period"].get<double>(),
                 r["cpu_us_per_period"].get<double>(), r["metric_error"].get<double>(), r["error_rad"].get<double>(),
                 r["status"].get<std::string>());
  }

  // 4. The engines' floors: one evaluation of each.
  const double evalCost = evaluationCost(bench.plan(def, "itsmc", T, false), coupling::Dynamics::kSimbody);
  const double evalCostRecursive = evaluationCost(bench.plan(def, "itsmc", T, false), coupling::Dynamics::kRecursive);
  auto floorJson = [&](double cost) {
    return nlohmann::json{{"cpu_us_per_evaluation", 1e6 * cost},
                          {"realtime_factor_at_1_evaluation_per_period", sc.controlPeriod / cost},
                          {"realtime_factor_at_2_evaluations_per_period", sc.controlPeriod / (2 * cost)},
                          {"note", "integration alone, nothing else in the period (no sensors, controller or "
                                   "motor control): an upper bound of the real-time factor"}};
  };
  const nlohmann::json floor = floorJson(evalCost), floorRecursive = floorJson(evalCostRecursive);

  // 5. N independent default worlds on N threads.
  nlohmann::json scaling = nlohmann::json::array();
  double aggregate1 = 0;
  for (int n : {1, 2}) {
    std::vector<scenarios::RunPlan> plans;
    for (int i = 0; i < n; ++i) plans.push_back(bench.plan(def, "itsmc", T, false));
    std::vector<Timed> runs(static_cast<std::size_t>(n));
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int i = 0; i < n; ++i)
      threads.emplace_back([&, i] {
        runs[static_cast<std::size_t>(i)] = timePlan(std::move(plans[static_cast<std::size_t>(i)]), CLOCK_THREAD_CPUTIME_ID);
      });
    for (auto& t : threads) t.join();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double sim = 0, cpu = 0;
    for (const auto& r : runs) sim += r.simulated, cpu += r.cpu;
    const double aggregate = sim / wall;
    if (n == 1) aggregate1 = aggregate;
    scaling.push_back({{"threads", n}, {"aggregate_realtime_factor", aggregate}, {"speedup_vs_1", aggregate / aggregate1},
                       {"efficiency", aggregate / aggregate1 / n}, {"cpu_realtime_factor_per_thread", sim / cpu}});
    if (!opt.json)
      fmt::print("{} world(s) on {} thread(s): {:.2f} simulated s per wall s in all, speed-up {:.2f} (efficiency {:.0f}%), "
                 "{:.2f} per CPU s per thread\n", n, n, aggregate, aggregate / aggregate1, 100 * aggregate / aggregate1 / n,
                 sim / cpu);
  }

  const unsigned cores = std::thread::hardware_concurrency();
  const double load = loadAverage();
  const std::string defName = fmt::format(
      "{} ({}), itsmc, {} {:.0e}, {} dynamics, nominal model {}, motor command every period, {} s", sc.name,
      file.string(), coupling::toString(def.integrator), def.accuracy,
      coupling::toString(coupling::resolveDynamics({def.integrator, def.accuracy, def.dynamics})), toString(def.nominal),
      defaultT);
  if (opt.json) {
    fmt::print("{}\n", nlohmann::json{{"default_realtime_factor", defaultRtf},
                                      {"default_realtime_factor_wall", defaultRtfWall},
                                      {"default_metric_error", metricError},
                                      {"default", defName},
                                      {"reference", "Simbody dynamics, rk-merson 1e-9, motor command every period, Simbody nominal model"},
                                      {"default_metrics", metrics},
                                      {"simulated_seconds_per_row", T},
                                      {"quick", opt.quick},
                                      {"hardware_threads", cores},
                                      {"load_average_1min", load},
                                      {"configurations", rows},
                                      {"urdf_exos", urdfRows},
                                      {"simbody_floor", floor},
                                      {"recursive_floor", floorRecursive},
                                      {"thread_scaling", scaling}}.dump(2));
  } else {
    for (const auto& [name, cost] : {std::pair{"Simbody", evalCost}, std::pair{"recursive", evalCostRecursive}})
      fmt::print("{} floor: one dynamics evaluation of the default world {:.2f} us CPU: at most {:.0f}x real time "
                 "at 1 evaluation per period, {:.0f}x at 2, before any control work\n",
                 name, 1e6 * cost, sc.controlPeriod / cost, sc.controlPeriod / (2 * cost));
    fmt::print("comparison metrics vs the reference (ISE and cuff RMS of none, gravity, itsmc): largest relative "
               "difference {:.2e}\n", metricError);
    fmt::print("machine: {} hardware threads, 1-min load average {:.2f} at the end\n", cores, load);
    fmt::print("default ({}): default_realtime_factor={:.2f} (CPU, best of 3), wall {:.2f}, default_metric_error={:.2e}\n",
               defName, defaultRtf, defaultRtfWall, metricError);
  }
  return 0;
}

namespace {

std::string vec(const SimTK::Vec3& v) { return fmt::format("{:.9g} {:.9g} {:.9g}", v[0], v[1], v[2]); }
std::string vec(const Vector3& v) { return fmt::format("{:.9g} {:.9g} {:.9g}", v[0], v[1], v[2]); }
std::string quat(const SimTK::Rotation& R) {
  const SimTK::Quaternion q = R.convertRotationToQuaternion();
  return fmt::format("{:.12g} {:.12g} {:.12g} {:.12g}", q[0], q[1], q[2], q[3]);
}
template <class V>
std::string list(const V& v, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += fmt::format("{}{:.9g}", i ? " " : "", v[i]);
  return out;
}

}  // namespace

/// Paper scenario 1's hand force F_e(t), which bench/mujoco/world_mujoco.cc implements itself.
const std::array<std::string, 3> kPaperScenario1HandForce{"sin(t)*step(t-2)", "0.1*cos(t)*step(t-1)",
                                                          "0.2*sin(t)*step(t)"};

int runBenchMjcf(const BenchMjcfOptions& opt) {
  // The default world (the main job's scenario through the plan), built in Simbody, read back at
  // the zero posture (body frames, axes) and at the strap-on posture q(0) (human-side cuff
  // frames): the MJCF is the same model by construction. The MuJoCo timing program implements
  // the scenario's hand force F_e(t) itself, so only paper scenario 1's is accepted.
  const std::filesystem::path file = opt.scenario.empty()
                                         ? std::filesystem::path(EXOZERO_SCENARIO_DIR) / "paper_scenario1.yaml"
                                         : std::filesystem::path(opt.scenario);
  const scenarios::Scenario sc = scenarios::loadScenario(file);
  EXO_THROW_UNLESS(sc.mode == scenarios::RunMode::kCoSimulation && sc.disturbances.size() == 1 &&
                       sc.disturbances[0].body == "human_hand" && sc.disturbances[0].point.norm() == 0 &&
                       sc.disturbances[0].force == kPaperScenario1HandForce,
                   "bench mjcf: {}: the MuJoCo program implements paper scenario 1's hand force only", file.string());
  scenarios::PlanOptions po;
  po.controller = scenarios::findControllerSpec(sc, "itsmc");
  const scenarios::RunPlan plan = scenarios::compilePlan(sc, std::move(po));
  coupling::WorldParams p = plan.world;
  p.loads.clear();
  if (opt.stiffness > 0)
    for (auto& st : p.straps) st.stiffness = Vector3::Constant(opt.stiffness);
  coupling::World w(p);
  w.reset(Vector5::Zero(), Vector5::Zero());
  const SimTK::State& s0 = w.state();
  w.system().realize(s0, SimTK::Stage::Position);
  const ExoBuilder& exo = w.exo();
  const auto& matter = exo.matter();
  const auto& H = w.human();
  const human::HumanParams& hp = p.human;

  std::string x;
  x += "<mujoco model=\"exozero_default_world\">\n";
  x += "  <!-- Generated by `exozero bench mjcf` from exozero's ExoParams/HumanParams (male50, anatomical\n"
       "       exo adjusted to him, 3 cuffs at the neutral posture). Straps, joint friction and the human's\n"
       "       passive joints are applied by the timing program's mjcb_passive from the custom numerics. -->\n";
  x += "  <compiler angle=\"radian\" autolimits=\"true\"/>\n";
  x += fmt::format("  <option timestep=\"0.001\" gravity=\"{}\" integrator=\"RK4\">\n"
                   "    <flag contact=\"disable\"/>\n  </option>\n", vec(p.exo.gravity));
  x += "  <worldbody>\n";
  // Exo chain: body k's frame = link k's frame; its joint at the Pin's axis.
  SimTK::Transform X_Gparent;
  std::string indent = "    ";
  for (int k = 0; k < kNumJoints; ++k) {
    const SimTK::Transform X_GL = exo.getLinkPose(s0, k);
    const SimTK::Transform X_PL = ~X_Gparent * X_GL;
    const Matrix65 J = exo.calcFrameJacobian(s0, k, Vector3::Zero());
    const Vector3 a = J.col(k).head<3>(), v = J.col(k).tail<3>();
    const Vector3 r = v.cross(a);  // o - p for a point p on the axis (a unit)
    const SimTK::Vec3 a_L = ~X_GL.R() * toVec3(a), p_L = ~X_GL.R() * toVec3(-r);
    const LinkInertia& L = p.exo.links[static_cast<std::size_t>(k)];
    const ActuatorParams& act = p.exo.actuators[static_cast<std::size_t>(k)];
    const JointRange& lim = p.exo.limits[static_cast<std::size_t>(k)];
    x += fmt::format("{}<body name=\"exo_link{}\" pos=\"{}\" quat=\"{}\">\n", indent, k, vec(X_PL.p()), quat(X_PL.R()));
    x += fmt::format("{}  <joint name=\"exo_{}\" type=\"hinge\" pos=\"{}\" axis=\"{}\" armature=\"{:.9g}\" range=\"{:.9g} {:.9g}\" limited=\"false\"/>\n",
                     indent, kJointNames[static_cast<std::size_t>(k)], vec(p_L), vec(a_L), act.reflectedInertia(), lim.lower, lim.upper);
    const Matrix3& I = L.inertiaCom;
    x += fmt::format("{}  <inertial pos=\"{}\" mass=\"{:.9g}\" fullinertia=\"{:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\"/>\n",
                     indent, vec(L.com), L.mass, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    for (const ExoFrameSpec& f : p.exo.frames)
      if (f.link == k && (f.name == "upper_arm" || f.name == "forearm" || f.name == "handle"))
        x += fmt::format("{}  <site name=\"exo_{}\" pos=\"{}\"/>\n", indent, f.name, vec(f.p_L));
    X_Gparent = X_GL;
    indent += "  ";
  }
  for (int k = kNumJoints - 1; k >= 0; --k) {
    indent.resize(indent.size() - 2);
    x += indent + "</body>\n";
  }
  // Human: shoulder as three hinges in one body in the Gimbal's body-fixed order (flexion about
  // z, abduction about -x, rotation about y: the convention angles are the MuJoCo qpos), elbow
  // and pronation hinges.
  const SimTK::Transform X_GU = matter.getMobilizedBody(H.upper_arm).getBodyTransform(s0);
  const SimTK::Transform X_GF = matter.getMobilizedBody(H.forearm).getBodyTransform(s0);
  const SimTK::Transform X_GHd = matter.getMobilizedBody(H.hand).getBodyTransform(s0);
  // Cuff frames on the human at the strap-on posture (the same pose as the exo cuff frames then).
  SimTK::State ss = w.state();
  exo.setQ(ss, p.strapPosture);
  H.setJointAngles(ss, p.strapPosture);
  w.system().realize(ss, SimTK::Stage::Position);
  std::map<std::string, SimTK::Transform> humanSite;
  std::map<std::string, int> humanSiteBody;  // 0 upper arm, 1 forearm, 2 hand
  for (const coupling::Strap& st : w.straps()) {
    const SimTK::Transform X_GC = st.exoBody().getBodyTransform(ss) * st.exoFrame();
    humanSite[st.params().name] = ~st.humanBody().getBodyTransform(ss) * X_GC;
    const auto hb = st.humanBody().getMobilizedBodyIndex();
    humanSiteBody[st.params().name] = hb == H.upper_arm ? 0 : (hb == H.forearm ? 1 : 2);
  }
  const human::MuscleGeometry& geo = H.model().geometry;
  auto segmentXml = [&](int seg, const human::SegmentParams& sp, const std::string& in) {
    std::string out = fmt::format("{}  <inertial pos=\"{}\" mass=\"{:.9g}\" diaginertia=\"{}\"/>\n", in, vec(sp.com), sp.mass, vec(sp.inertia));
    for (const auto& [name, X] : humanSite)
      if (humanSiteBody[name] == seg)
        out += fmt::format("{}  <site name=\"hum_{}\" pos=\"{}\" quat=\"{}\"/>\n", in, name, vec(X.p()), quat(X.R()));
    for (int m = 0; m < human::kNumMuscles; ++m) {
      const auto& pts = geo.path(m).points;
      for (std::size_t i = 0; i < pts.size(); ++i)
        if (pts[i].body == seg + 1)
          out += fmt::format("{}  <site name=\"{}_{}\" pos=\"{}\"/>\n", in, human::kMuscleNames[static_cast<std::size_t>(m)], i, vec(pts[i].p_B));
    }
    if (seg == 0 && geo.path(3).wrap) {
      const auto& wc = *geo.path(3).wrap;
      out += fmt::format("{}  <geom name=\"tri_wrap\" type=\"cylinder\" pos=\"{}\" size=\"{:.9g} 0.05\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n",
                         in, vec(wc.centre_U), wc.radius);
    }
    return out;
  };
  for (int m = 0; m < human::kNumMuscles; ++m) {
    const auto& pts = geo.path(m).points;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (pts[i].body == human::kGround)
        x += fmt::format("    <site name=\"{}_{}\" pos=\"{}\"/>\n", human::kMuscleNames[static_cast<std::size_t>(m)], i, vec(pts[i].p_B));
  }
  x += fmt::format("    <body name=\"human_upper_arm\" pos=\"{}\">\n", vec(X_GU.p()));
  x += "      <joint name=\"human_shoulder_flexion\" type=\"hinge\" axis=\"0 0 1\"/>\n";
  x += "      <joint name=\"human_shoulder_abduction\" type=\"hinge\" axis=\"-1 0 0\"/>\n";
  x += "      <joint name=\"human_shoulder_rotation\" type=\"hinge\" axis=\"0 1 0\"/>\n";
  x += segmentXml(0, hp.upper_arm, "      ");
  x += fmt::format("      <body name=\"human_forearm\" pos=\"{}\">\n", vec((~X_GU * X_GF).p()));
  x += "        <joint name=\"human_elbow_flexion\" type=\"hinge\" axis=\"0 0 1\"/>\n";
  x += segmentXml(1, hp.forearm, "        ");
  x += fmt::format("        <body name=\"human_hand\" pos=\"{}\">\n", vec((~X_GF * X_GHd).p()));
  x += "          <joint name=\"human_pronation\" type=\"hinge\" axis=\"0 1 0\"/>\n";
  x += segmentXml(2, hp.hand, "          ");
  x += "        </body>\n      </body>\n    </body>\n  </worldbody>\n";
  // Muscles: arm26 paths as spatial tendons (the elbow cylinder wraps the triceps and
  // brachialis), MuJoCo's own muscle model at the same F0. Length ranges from our paths.
  x += "  <tendon>\n";
  for (int m = 0; m < human::kNumMuscles; ++m) {
    const auto& spec = geo.path(m);
    x += fmt::format("    <spatial name=\"{}\">\n", human::kMuscleNames[static_cast<std::size_t>(m)]);
    for (std::size_t i = 0; i < spec.points.size(); ++i) {
      x += fmt::format("      <site site=\"{}_{}\"/>\n", human::kMuscleNames[static_cast<std::size_t>(m)], i);
      if (spec.wrap && static_cast<std::size_t>(spec.wrap->segment) == i) x += "      <geom geom=\"tri_wrap\"/>\n";
    }
    x += "    </spatial>\n";
  }
  x += "  </tendon>\n  <actuator>\n";
  for (int k = 0; k < kNumJoints; ++k)
    x += fmt::format("    <motor name=\"exo_{0}\" joint=\"exo_{0}\"/>\n", kJointNames[static_cast<std::size_t>(k)]);
  for (int k = 0; k < kNumJoints; ++k)
    x += fmt::format("    <motor name=\"human_{0}\" joint=\"human_{0}\"/>\n", kJointNames[static_cast<std::size_t>(k)]);
  for (int m = 0; m < human::kNumMuscles; ++m) {
    double lo = 1e9, hi = 0;
    for (double qs = -0.5; qs <= 1.6; qs += 0.1)
      for (double qe = 0; qe <= 2.6; qe += 0.1) {
        const double L = geo.calcPath(m, geo.posesForFlexion(qs, qe)).length;
        lo = std::min(lo, L), hi = std::max(hi, L);
      }
    x += fmt::format("    <muscle name=\"m_{0}\" tendon=\"{0}\" force=\"{1:.9g}\" lengthrange=\"{2:.9g} {3:.9g}\"/>\n",
                     human::kMuscleNames[static_cast<std::size_t>(m)], H.model().max_force[m], lo, hi);
  }
  x += "  </actuator>\n  <custom>\n";
  for (const coupling::Strap& st : w.straps()) {
    const auto& sp = st.params();
    x += fmt::format("    <numeric name=\"strap_{}\" data=\"{:.9g} {:.9g} {:.9g} {:.9g}\"/>\n", sp.name, sp.stiffness[0],
                     sp.damping[0], sp.rotationalStiffness.mean(), sp.rotationalDamping);
  }
  Vector5 b, fc, v0, tl, hk, hr, hd;
  for (int k = 0; k < kNumJoints; ++k) {
    const ActuatorParams& a = p.exo.actuators[static_cast<std::size_t>(k)];
    b[k] = a.viscous, fc[k] = a.coulomb, v0[k] = a.coulombVelocity, tl[k] = a.torqueLimit;
    const human::JointParams& j = hp.joints[static_cast<std::size_t>(k)];
    hk[k] = j.stiffness, hr[k] = j.rest, hd[k] = j.damping;
  }
  x += fmt::format("    <numeric name=\"exo_friction\" data=\"{} {} {}\"/>\n", list(b, 5), list(fc, 5), list(v0, 5));
  x += fmt::format("    <numeric name=\"exo_torque_limit\" data=\"{}\"/>\n", list(tl, 5));
  x += fmt::format("    <numeric name=\"human_passive\" data=\"{} {} {}\"/>\n", list(hk, 5), list(hr, 5), list(hd, 5));
  // The human holds q(0) (the scenario's task); exo and human start aligned at q(0), q'(0).
  x += fmt::format("    <numeric name=\"neutral\" data=\"{}\"/>\n", list(plan.q0, 5));
  x += fmt::format("    <numeric name=\"initial\" data=\"{} {}\"/>\n", list(plan.q0, 5), list(plan.qdot0, 5));
  const control::ItsmcParams ip = scenarios::itsmcParams(scenarios::findControllerSpec(sc, "itsmc"));
  // alpha1 alpha2 gamma, then per joint s0, K1, K2, K3, phi (5 each).
  x += fmt::format("    <numeric name=\"itsmc\" data=\"{:.9g} {:.9g} {:.9g} {} {} {} {} {}\"/>\n", ip.alpha1, ip.alpha2,
                   ip.gamma, list(ip.s0, 5), list(ip.k1, 5), list(ip.k2, 5), list(ip.k3, 5), list(ip.boundaryLayer, 5));
  x += "  </custom>\n</mujoco>\n";
  fmt::print("{}", x);
  return 0;
}

}  // namespace exo::app
