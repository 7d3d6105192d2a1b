#include "scenarios/experiments/compare.h"

#include <muParserDef.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iostream>
#include <mutex>
#include <ostream>
#include <sstream>
#include <thread>

#include "control/registry.h"
#include "core/atomic_file.h"
#include "core/parallel.h"
#include "core/simbody.h"
#include "core/version.h"
#include "scenarios/reports/fault_metrics.h"
#include "scenarios/reports/metrics.h"
#include "scenarios/reports/plots.h"
#include "scenarios/reports/report_html.h"
#include "scenarios/reports/run_csv.h"
#include "scenarios/reports/series_h5.h"

namespace exo::scenarios {

using nlohmann::json;

namespace {

json numberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json versions() {
  int smaj = 0, smin = 0, sbuild = 0;
  SimTK_version_simbody(&smaj, &smin, &sbuild);
  return {{"exozero", kVersion},
          {"simbody", fmt::format("{}.{}.{}", smaj, smin, sbuild)},
          {"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
          {"muparser", mu::ParserVersion},
          {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR,
                                        NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)}};
}

double ratio(double a, double b) { return b > 0 ? a / b : std::nan(""); }

/// A run's largest deviation from the intention in degrees, "-" when it has none.
std::string fmtDegrees(const json& run, int width) {
  if (!run.contains("intention_deviation") || !run["intention_deviation"]["max"].is_number())
    return fmt::format("{:>{}}", "-", width);
  return fmt::format("{:>{}.2f}", run["intention_deviation"]["max"].get<double>() * 180.0 / 3.14159265358979323846, width);
}

std::string fmtNum(const json& v, int width) {
  if (!v.is_number()) return fmt::format("{:>{}}", "-", width);
  return fmt::format("{:>{}.4g}", v.get<double>(), width);
}

}  // namespace

json metricDefinitions() {
  return {
      {"E", "interaction torque error E = tau_int - tau_d, tau_d = 0 (docs/architecture.md correction 4), 5-vector "
            "[N m] in exo joint order; ISE, ITSE, ACM use the TRUE tau_int from the straps "
            "(world truth); 'measured' holds the same metrics of the tau_int the controller saw"},
      {"ISE", "int_0^T E'E dt, trapezoidal rule over the control instants (eq. 49) [N^2 m^2 s]"},
      {"ITSE", "int_0^T t E'E dt, trapezoidal (eq. 50) [N^2 m^2 s^2]"},
      {"ACM", "eq. 51 as written with x_d = 0: RMS(|E|) = sqrt(ISE/T) [N m]; it measures error, "
              "not chattering (docs/architecture.md correction 6)"},
      {"CE", "int_0^T u'u dt of the torque applied at the joints (after the actuator model), "
             "zero-order hold (eq. 52) [N^2 m^2 s]"},
      {"chattering", "mean over control periods k of sum_i |u_i,k - u_i,k-1| / dt of the "
                     "controller's command u (after the safety layer), i.e. the mean absolute "
                     "rate of change of u summed over the 5 joints [N m/s]"},
      {"cuffs", "per cuff, the force part of the cuff wrench w_C (what the human applies to the "
                "exo), cuff frame, about the cuff origin: ISE = int |f|^2 dt [N^2 s], rms = "
                "sqrt(ISE/T) [N], peak = max |f| [N]"},
      {"effort", "human effort int (sum_m a_m^2 + sum_k a_k^2 + sum_j r_j^2) dt over every actuator "
                 "of the human, each activation normalised by that actuator's capacity: the six "
                 "arm26 muscles (a_m in [0,1] of F0), the four lumped torque actuators (a_k in "
                 "[-1,1] of their torque limit) and the five reserves (r_j in [-1,1] of "
                 "reserve_max_torque) [s]; effort_parts gives the three sums apart"},
      {"reserve_share", "int sum_j |tau_reserve,j| dt / int sum_j (|tau_muscles+actuators,j| + "
                        "|tau_reserve,j|) dt of the human's plan: the share of its joint torque "
                        "its weak reserve actuators carried; above 0.05 the run gets a warning "
                        "(the human could not do the task with its own muscles)"},
      {"intention_deviation", "the human's deviation from its own intended motion: rms = RMS over "
                              "time of |q_human - q_intended| (5-vector norm) [rad], max = largest "
                              "single-joint deviation [rad]; human_only has the same for the "
                              "human without the exo"},
      {"effort_ratio", "effort with the exo / effort of the same human doing the same task with "
                       "the same disturbances and no exo; 1.0 = transparent"},
      {"tracking_error", "RMS over time of |q_human - q_intended| (5-vector norm) [rad]"},
      {"tracking_ratio", "tracking_error with the exo / without the exo; 1.0 = transparent. Kept for "
                         "scripts; it can read below 1 without being better than transparent: use "
                         "tracking_deviation"},
      {"tracking_deviation", "RMS over time of |q_human(with the exo) - q_human(the same human alone)| "
                             "(5-vector norm) [rad]: how far the exo moves the human from what they do "
                             "alone; 0 = transparent, never below"},
      {"null_space_force", "cuff load the joint-space interaction torque cannot see: the part of the "
                           "stacked cuff wrench W = [w_c] (ground, about each cuff origin) in the null "
                           "space of J^T (J = stacked cuff Jacobians, tau_int = J^T W), with cuff torques "
                           "counted as forces at 0.1 m; rms (trapezoidal) and peak of its norm [N] "
                           "(e.g. misalignment forces squeezing the limb between cuffs)"},
      {"pressure", "per cuff, contact pressure = transverse force / (contact width x limb diameter) "
                   "[kPa]: rms, peak, and time above the scenario's comfort thresholds "
                   "(comfort.pressure_discomfort, comfort.pressure_pain) [s]"},
      {"shear", "per cuff, shear stress = sqrt(axial force^2 + (2 axial torque / diameter)^2) / "
                "(contact width x pi x diameter) [kPa]: rms, peak, time above comfort.shear_discomfort "
                "and comfort.shear_pain [s]"},
      {"params", "every parameter the controller ran with (registry defaults with the scenario's "
                 "overrides; per-joint parameters as lists with one value per exo joint), itself a valid params block"},
      {"tuning", "where the default parameters came from: method, evaluations, subjects, scenarios, "
                 "duration per run, conditions, objective, source, and for a tuned controller the rest of its "
                 "data file's record (subject_list, seed, scenario_files, date, commit, command); "
                 "'overridden' lists the scenario's changes"},
      {"initial_posture", "exo URDF runs whose cuffs are placed on the human by distance: the exo's solved initial "
                          "joint values (exo_q, by joint name), the straps' residual spring force [N] and torque "
                          "[N m] per cuff at it, their energy [J] and the solver's iterations"},
      {"safety", "the safety layer (docs/faults.md): state at the end (ok | degraded | protective_stop), "
                 "transitions [{t, from, to, cause, ramp_end}], events (each check that fired: {t, check, signal, "
                 "cause, reaction}) and margins (each check's largest statistic over the run as a share of its "
                 "threshold; 1 fires)"},
      {"faults", "runs with injected faults: per fault its kind, target, at, duration, detected, detection_latency "
                 "[s], detected_by, reaction, time_to_safe_state [s] and, over the 0.5 s after its onset, "
                 "peak_cuff_force, rms_cuff_force [N] (largest over the cuffs), peak/rms_interaction_torque [N m], "
                 "peak_pressure, peak_shear [kPa] and pressure_above, shear_above (none | discomfort | pain), "
                 "range_exceeded, intention_deviation [rad], cuff_force_trace (the largest cuff force from 0.1 s "
                 "before the onset, every 5 ms)"},
      {"status", "ok | safety_stop (the protective stop latched; the run went on in damping "
                 "mode, so its metrics mix control and damping mode: reported apart, see "
                 "protective_stops) | diverged | non-finite state | integrator failed | evaluation_limit (the "
                 "integrator used more than the scenario's max_evaluations_per_period) (the run "
                 "ended; its metrics are null)"},
      {"paper", "the paper's Tables 1-2 are not comparable in absolute value (there E = -J'F_e "
                "is fixed by the disturbance, docs/architecture.md correction 8); compare only ratios to SMC"},
  };
}

namespace {

constexpr double kReserveShareWarning = 0.05;

/// The run recorded its metrics over at least two instants.
bool measured(const RunResult& r) { return r.metrics.samples() >= 2; }

/// Reserve share, the deviation from the intention and the warnings of a run with a human.
void addHumanMetrics(json& j, const RunResult& r, bool human) {
  const RunMetrics& m = r.metrics;
  const double nan = std::nan("");
  // The deviation is reported for failed runs too: it says how far the human got from its plan.
  const bool any = r.withHuman && measured(r);
  const double share = human ? m.reserveShare() : nan;
  const IntentionDeviation d = any ? m.intentionDeviation() : IntentionDeviation{nan, nan};
  j["reserve_share"] = numberOrNull(share);
  j["intention_deviation"] = {{"rms", numberOrNull(d.rms)}, {"max", numberOrNull(d.max)}};
  json warnings = json::array();
  if (share > kReserveShareWarning)
    warnings.push_back(fmt::format("the human's reserve actuators carried {:.1f} % of its joint torque "
                                   "(> {:.0f} %): its muscles could not do the task",
                                   100 * share, 100 * kReserveShareWarning));
  j["warnings"] = warnings;
}

/// The whole series is in memory (RecordPlan::series).
bool hasSeries(const RunResult& r) {
  return r.metrics.samples() > 0 && r.series.t.size() == static_cast<std::size_t>(r.metrics.samples()) &&
         r.series.humanQ.size() == r.series.t.size();
}

}  // namespace

std::optional<double> calcTrackingDeviation(const RunResult& r, const RunResult& base) {
  RmsDifferenceAccumulator acc;
  if (hasSeries(r) && hasSeries(base)) {
    if (base.series.t != r.series.t) return std::nullopt;
    for (std::size_t k = 0; k < r.series.t.size(); ++k) acc.add(r.series.t[k], r.series.humanQ[k], base.series.humanQ[k]);
    return acc.result();
  }
  if (r.humanTrace.empty() || base.humanTrace.empty()) return std::nullopt;
  HumanTraceReader a(r.humanTrace), b(base.humanTrace);
  double ta = 0, tb = 0;
  Vector5 qa, qb;
  while (true) {
    const bool na = a.next(ta, qa), nb = b.next(tb, qb);
    if (na != nb) return std::nullopt;  // not the same instants
    if (!na) break;
    if (ta != tb) return std::nullopt;
    acc.add(ta, qa, qb);
  }
  return acc.result();
}

json humanOnlySummary(const RunResult& base) {
  const bool ok = base.completed() && measured(base);
  const double nan = std::nan("");
  json j = {{"status", base.status}, {"status_message", base.message},
            {"effort", numberOrNull(ok ? base.metrics.effort().total : nan)},
            {"tracking_error", numberOrNull(ok ? base.metrics.trackingError() : nan)}};
  if (base.status != "not applicable") addHumanMetrics(j, base, ok);
  return j;
}

json calcRunSummary(const RunResult& r, const RunResult& base) {
  const RunSeries& s = r.series;
  const RunMetrics& m = r.metrics;
  json j;
  j["status"] = r.status;
  j["status_message"] = r.message;
  j["safety_stop"] = r.stop ? json{{"t", r.stop->t}, {"cause", r.stop->cause}} : json(nullptr);
  if (!r.gainSource.empty()) j["gain_source"] = r.gainSource;
  if (r.initialPosture) {
    const coupling::ExoPostureFit& f = *r.initialPosture;
    json q = json::object(), force = json::object(), torque = json::object();
    for (int i = 0; i < f.q.size(); ++i) q[s.exoJoints[static_cast<std::size_t>(i)]] = f.q[i];
    for (std::size_t c = 0; c < f.force.size() && c < s.cuffNames.size(); ++c)
      force[s.cuffNames[c]] = f.force[c], torque[s.cuffNames[c]] = f.torque[c];
    j["initial_posture"] = {{"exo_q", q}, {"strap_force_residual", force}, {"strap_torque_residual", torque},
                            {"strap_energy", f.energy}, {"iterations", f.iterations}};
  }
  j["safety"] = safetySummary(r);
  if (!r.faults.empty()) j["faults"] = faultSummaries(r);
  j["simulated_time"] = m.span();
  j["wall_time"] = r.wallSeconds;
  const bool ok = r.completed() && measured(r);
  const double nan = std::nan("");
  const ErrorMetrics e = ok ? m.error() : ErrorMetrics{nan, nan, nan};
  const ErrorMetrics em = ok ? m.measuredError() : ErrorMetrics{nan, nan, nan};
  j["ISE"] = numberOrNull(e.ise);
  j["ITSE"] = numberOrNull(e.itse);
  j["ACM"] = numberOrNull(e.acm);
  j["CE"] = numberOrNull(ok ? m.controlEnergy() : nan);
  j["chattering"] = numberOrNull(ok ? m.chattering() : nan);
  j["measured"] = {{"ISE", numberOrNull(em.ise)}, {"ITSE", numberOrNull(em.itse)}, {"ACM", numberOrNull(em.acm)}};
  const bool baseOk = base.completed() && measured(base);
  const bool human = ok && r.withHuman;  // exo-only runs have no effort and no tracking error
  const EffortMetrics ef = human ? m.effort() : EffortMetrics{nan, nan, nan, nan};
  const double effort = ef.total;
  const double track = human ? m.trackingError() : nan;
  const double effort0 = baseOk ? base.metrics.effort().total : nan;
  const double track0 = baseOk ? base.metrics.trackingError() : nan;
  j["effort"] = numberOrNull(effort);
  j["effort_parts"] = {{"muscles", numberOrNull(ef.muscles)},
                       {"torque_actuators", numberOrNull(ef.torque_actuators)},
                       {"reserves", numberOrNull(ef.reserves)}};
  addHumanMetrics(j, r, human);
  j["tracking_error"] = numberOrNull(track);
  j["effort_ratio"] = numberOrNull(ratio(effort, effort0));
  j["tracking_ratio"] = numberOrNull(ratio(track, track0));
  // The same human alone, sample by sample (both runs share the control instants).
  const std::optional<double> dev = human && baseOk ? calcTrackingDeviation(r, base) : std::nullopt;
  j["tracking_deviation"] = numberOrNull(dev.value_or(nan));
  const bool cuffData = ok && !s.cuffNames.empty() && m.cuffForces().size() == s.cuffNames.size();
  if (cuffData) {
    const ForceMetrics n = m.nullSpaceForce();
    j["null_space_force"] = {{"rms", n.rms}, {"peak", n.peak}};
  } else {
    j["null_space_force"] = {{"rms", nullptr}, {"peak", nullptr}};
  }
  auto stressJson = [&](const StressAccumulator& x) {
    if (!ok)
      return json{{"rms", nullptr}, {"peak", nullptr}, {"time_above_discomfort", nullptr}, {"time_above_pain", nullptr}};
    const StressMetrics sm = x.result();
    return json{{"rms", sm.rms / 1000.0}, {"peak", sm.peak / 1000.0}, {"time_above_discomfort", sm.timeAboveDiscomfort},
                {"time_above_pain", sm.timeAbovePain}};
  };
  json cuffs = json::object();
  for (std::size_t c = 0; c < s.cuffNames.size(); ++c) {
    const bool have = ok && c < m.cuffForces().size();
    const ForceMetrics f = have ? m.cuffForces()[c].result() : ForceMetrics{nan, nan, nan};
    cuffs[s.cuffNames[c]] = {{"ISE", numberOrNull(f.ise)}, {"rms", numberOrNull(f.rms)}, {"peak", numberOrNull(f.peak)}};
    if (c < m.cuffPressures().size()) {
      cuffs[s.cuffNames[c]]["pressure"] = stressJson(m.cuffPressures()[c]);
      cuffs[s.cuffNames[c]]["shear"] = stressJson(m.cuffShears()[c]);
    } else if (c < s.cuffPressure.size()) {  // not recorded: as a failed run's
      cuffs[s.cuffNames[c]]["pressure"] = cuffs[s.cuffNames[c]]["shear"] =
          json{{"rms", nullptr}, {"peak", nullptr}, {"time_above_discomfort", nullptr}, {"time_above_pain", nullptr}};
    }
  }
  j["cuffs"] = cuffs;
  return j;
}

json describeController(const ControllerSpec& spec, const std::vector<std::string>& jointNames) {
  const control::ControllerInfo& info = control::findControllerInfo(spec.name);
  auto numbers = [](const control::ParamValues& p) {
    json j = json::object();
    for (const auto& [k, v] : p) j[k] = v.size() == 1 ? json(v[0]) : json(v);
    return j;
  };
  const control::TuningRecord& t = info.tuning;
  json overridden = json::array();
  for (const auto& [k, v] : spec.params) overridden.push_back(k);
  // The data file's whole record (seed, scenario files, date, commit, command, ...) under the
  // fields every controller has.
  json tuning = t.record.empty() ? json::object() : json::parse(t.record);
  tuning.update({{"method", t.method}, {"evaluations", t.evaluations}, {"subjects", t.subjects},
                 {"scenarios", t.scenarios}, {"duration", t.duration}, {"conditions", t.conditions},
                 {"objective", t.objective}, {"source", t.source}, {"overridden", overridden}});
  return {{"params", numbers(control::effectiveParams(info.fields, spec.params, jointNames))},
          {"safety_params", numbers(control::effectiveParams(control::safetyFields(), spec.safety))},
          {"tuning", tuning}};
}

namespace {

std::string formatTable(const Scenario& sc, const json& summary, const std::vector<std::string>& names) {
  std::ostringstream o;
  const json& cs = summary["controllers"];
  o << fmt::format("scenario {} ({}), {} s simulated, subject {}, control period {} s\n", sc.name,
                   sc.file, summary["scenario"]["duration"].get<double>(), sc.subject, sc.controlPeriod);
  o << "E = true interaction torque [N m]; ISE [N^2 m^2 s], ITSE [N^2 m^2 s^2], CE [N^2 m^2 s], "
       "ACM [N m] (eq. 51 as written = sqrt(ISE/T)), chatter = mean |du|/dt summed over joints "
       "[N m/s], cuff RMS [N], nullsp = RMS cuff force tau_int cannot see [N], effort ratio vs the "
       "human alone (1 = transparent), track_dev = RMS deviation from the human alone [rad] (0 = "
       "transparent)\n";
  std::string head = fmt::format("{:<10} {:>11} {:>11} {:>11} {:>11} {:>11}", "controller", "ISE",
                                 "ITSE", "CE", "ACM", "chatter");
  const auto cuffNames = summary["cuff_order"].get<std::vector<std::string>>();
  for (const auto& c : cuffNames) head += fmt::format(" {:>10}", c.substr(0, 10));
  head += fmt::format(" {:>8} {:>8} {:>9} {:>7}  {}", "nullsp", "effort_r", "track_dev", "dev_deg", "status");
  o << head << '\n' << std::string(head.size() + 10, '-') << '\n';
  auto row = [&](const std::string& n) {
    const json& c = cs[n];
    std::string line = fmt::format("{:<10} {} {} {} {} {}", n, fmtNum(c["ISE"], 11), fmtNum(c["ITSE"], 11),
                                   fmtNum(c["CE"], 11), fmtNum(c["ACM"], 11), fmtNum(c["chattering"], 11));
    for (const auto& cu : cuffNames) line += fmt::format(" {}", fmtNum(c["cuffs"][cu]["rms"], 10));
    const json& ns = c.contains("null_space_force") ? c["null_space_force"]["rms"] : json(nullptr);
    line += fmt::format(" {} {} {} {}  {}", fmtNum(ns, 8), fmtNum(c["effort_ratio"], 8),
                        fmtNum(c.value("tracking_deviation", json(nullptr)), 9), fmtDegrees(c, 7),
                        c["status"].get<std::string>());
    o << line << '\n';
  };
  // Runs that ended in a protective stop (or failed) are reported apart: after a stop the exo is
  // in damping mode, so their numbers do not measure the controller.
  std::vector<std::string> apart;
  for (const auto& n : names) {
    if (cs[n]["status"] == "ok") row(n);
    else apart.push_back(n);
  }
  if (!apart.empty()) {
    o << fmt::format("-- {} run(s) ended by a protective stop or a failure (not comparable with the rows "
                     "above):\n", apart.size());
    for (const auto& n : apart) row(n);
  }
  const json& h = summary["human_only"];
  o << fmt::format("{:<10} {:>67} {} {}  {}\n", "human_only", "(no exo)", fmtNum(h["effort"], 8),
                   fmtNum(h["tracking_error"], 8), fmtDegrees(h, 7) + "  " + h["status"].get<std::string>());
  o << "dev_deg = the human's largest deviation from its own intended motion [deg] (human_only: "
       "effort [s] and tracking error [rad] in the ratio columns)\n";
  for (const auto& w : h.value("warnings", json::array()))
    o << fmt::format("  warning: human_only: {}\n", w.get<std::string>());
  for (const auto& n : names) {
    const json& c = cs[n];
    for (const auto& w : c.value("warnings", json::array())) o << fmt::format("  warning: {}: {}\n", n, w.get<std::string>());
    if (c["status"] != "ok") o << fmt::format("  {}: {}\n", n, c["status_message"].get<std::string>());
    if (c.contains("gain_source")) o << fmt::format("  {}: {}\n", n, c["gain_source"].get<std::string>());
  }
  // Relative comparison with the paper (absolute values are not comparable, docs/architecture.md correction 8).
  if (!sc.paperTable.empty()) {
    o << fmt::format("\nRelative to smc (value / smc value), ours vs the paper's {}. The paper's "
                     "absolute numbers are NOT comparable with ours (there E is fixed by the "
                     "disturbance, docs/architecture.md correction 8); only these ratios are shown.\n",
                     sc.paperTableName);
    o << fmt::format("{:<10} {:>17} {:>17} {:>17} {:>17}\n", "controller", "ISE ours|paper",
                     "ITSE ours|paper", "CE ours|paper", "ACM ours|paper");
    const auto smcPaper = sc.paperTable.find("smc");
    const bool haveSmc = cs.contains("smc") && cs["smc"]["ISE"].is_number();
    for (const auto& n : names) {
      const auto p = sc.paperTable.find(n);
      if (p == sc.paperTable.end()) continue;
      auto cell = [&](const char* key, double paperValue, double paperSmc) {
        std::string ours = "-";
        if (haveSmc && cs[n][key].is_number())
          ours = fmt::format("{:.3g}", ratio(cs[n][key].get<double>(), cs["smc"][key].get<double>()));
        const std::string theirs = smcPaper != sc.paperTable.end() ? fmt::format("{:.3g}", ratio(paperValue, paperSmc)) : "-";
        return fmt::format("{:>17}", fmt::format("{} | {}", ours, theirs));
      };
      const PaperRow& s0 = smcPaper != sc.paperTable.end() ? smcPaper->second : p->second;
      o << fmt::format("{:<10} {} {} {} {}\n", n, cell("ISE", p->second.ise, s0.ise),
                       cell("ITSE", p->second.itse, s0.itse), cell("CE", p->second.ce, s0.ce),
                       cell("ACM", p->second.acm, s0.acm));
    }
  } else {
    o << "\nThe paper's absolute numbers are not comparable with ours (docs/architecture.md correction 8).\n";
  }
  return o.str();
}

}  // namespace

long outputStride(const Scenario& s) {
  if (s.outputPeriod <= 0) return 1;
  return std::max(1L, std::lround(s.outputPeriod / s.controlPeriod));
}

std::optional<AtomicDirectory> makeTraceScratch(const Scenario& s, const std::optional<AtomicDirectory>& out) {
  if (s.mode != RunMode::kCoSimulation) return std::nullopt;  // no human: no tracking deviation
  // A temporary directory that is never committed: removed with its files when reset. Inside the
  // output's temporary directory when there is one (the same disk as the run's other files).
  const std::filesystem::path parent = out ? out->path() : std::filesystem::temp_directory_path();
  return std::optional<AtomicDirectory>(std::in_place, parent / "human_traces");
}

CompareReport runCompare(const Scenario& sc, const CompareOptions& opt, std::ostream* progress) {
  std::vector<ControllerSpec> specs;
  if (opt.controllers.empty()) specs = sc.controllers;
  else
    for (const auto& n : opt.controllers) specs.push_back(findControllerSpec(sc, n));
  EXO_THROW_UNLESS(!specs.empty(), "compare: no controllers to run");
  for (std::size_t i = 0; i < specs.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      EXO_THROW_UNLESS(specs[i].name != specs[k].name, "compare: controller '{}' listed twice", specs[i].name);
  EXO_THROW_UNLESS(opt.threads >= 1 && opt.threads <= 64, "--threads must be in [1, 64], got {}", opt.threads);
  checkPlans(sc, specs, opt.duration);  // every policy verified before the human-alone baseline runs
  // Fail on an unwritable output before spending minutes simulating.
  std::optional<AtomicDirectory> dir;
  if (!opt.out.empty()) dir.emplace(opt.out);

  // Job 0 is the human alone; jobs 1.. the controllers. Each job owns its world: the results do
  // not depend on the thread count.
  // Each run streams its CSV into the directory as it goes (scenarios/reports/run_csv.h) and keeps
  // only its metrics, the figures' samples and, on disk, the human's posture for the tracking
  // deviation (docs/outputs.md "Streaming"); CompareOptions::keepRuns keeps the whole series.
  std::optional<AtomicDirectory> scratch = makeTraceScratch(sc, dir);
  const long stride = outputStride(sc);
  // output.format hdf5 or both: every run streams into one series.h5 (scenarios/reports/series_h5.h).
  std::optional<H5SeriesFile> h5;
  if (dir && sc.writesHdf5()) h5.emplace(dir->path() / kSeriesFile);
  auto recording = [&](std::size_t j, const std::string& name) {
    RecordPlan rec;
    rec.series = opt.keepRuns;
    rec.previewPoints = dir && opt.plots && j > 0 ? kMaxPlotPoints : 0;
    if (scratch && !opt.keepRuns) rec.humanTrace = scratch->path() / fmt::format("run{}.trace", j);
    if (dir && sc.writesCsv())
      rec.sinks.push_back(std::make_shared<CsvRunWriter>(dir->path() / (name + ".csv"), stride,
                                                         CsvColumns{sc.outputColumns}));
    if (h5)
      rec.sinks.push_back(h5->runWriter(name, stride, sc.controlPeriod, CsvColumns{sc.outputColumns}, sc.outputCompression));
    return rec;
  };
  std::vector<RunResult> results(specs.size() + 1);
  std::mutex mutex;
  parallelFor(results.size(), opt.threads, [&](std::size_t j) {
    results[j] = j == 0 ? runHumanOnly(sc, opt.duration, recording(j, "human_only"))
                        : runController(sc, specs[j - 1], opt.duration, recording(j, specs[j - 1].name));
    std::lock_guard<std::mutex> lock(mutex);
    if (progress)
      *progress << fmt::format("  {:<10} {:<12} {:6.1f} s wall\n", results[j].controller, results[j].status,
                               results[j].wallSeconds) << std::flush;
  });

  json summary;
  summary["scenario"] = toJson(sc);
  if (opt.duration) summary["scenario"]["duration"] = *opt.duration;
  summary["resolved"] = resolvedJson(sc);
  summary["seed"] = sc.seed;
  summary["versions"] = versions();
  summary["definitions"] = metricDefinitions();
  const RunResult& base = results[0];
  summary["human_only"] = humanOnlySummary(base);
  json controllers = json::object();
  std::vector<std::string> names;
  for (std::size_t i = 1; i < results.size(); ++i) {
    controllers[results[i].controller] = calcRunSummary(results[i], base);
    names.push_back(results[i].controller);
  }
  for (std::size_t i = 1; i < results.size(); ++i)
    controllers[results[i].controller].update(describeController(specs[i - 1], results[i].series.exoJoints));
  summary["controllers"] = controllers;
  // Protective stops, counted and listed apart (their metrics include the damping mode).
  json stopped = json::array(), failed = json::array();
  for (const auto& n : names) {
    if (controllers[n]["status"] == "safety_stop") stopped.push_back(n);
    else if (controllers[n]["status"] != "ok") failed.push_back(n);
  }
  summary["protective_stops"] = {{"count", stopped.size()}, {"controllers", stopped}, {"failed", failed}};
  summary["cuff_order"] = results.size() > 1 ? results[1].series.cuffNames : std::vector<std::string>{};
  summary["controller_order"] = names;
  if (!sc.paperTable.empty()) {
    json paper = {{"table", sc.paperTableName}, {"note", metricDefinitions()["paper"]}};
    for (const auto& [k, row] : sc.paperTable)
      paper["rows"][k] = {{"label", row.label}, {"ISE", row.ise}, {"ITSE", row.itse}, {"CE", row.ce}, {"ACM", row.acm}};
    summary["paper"] = paper;
  }
  scratch.reset();  // the traces are paired: removed

  if (dir) {
    PlotReport plots;
    if (opt.plots) {
      std::vector<const RunResult*> runs;
      for (std::size_t i = 1; i < results.size(); ++i) runs.push_back(&results[i]);
      plots = writeComparisonPlots(dir->path(), sc.name, runs);
      if (!plots.rendered) (progress ? *progress : std::cerr) << "plots not rendered: " << plots.reason << '\n';
    } else {
      plots.reason = "disabled (CompareOptions.plots = false)";
    }
    summary["plots"] = plots.toJson();
  }

  CompareReport rep;
  rep.summary = summary;
  rep.table = formatTable(sc, summary, names);
  if (dir) {
    writeFileAtomically(dir->path() / "table.txt", rep.table);
    writeFileAtomically(dir->path() / "summary.json", summary.dump(2) + "\n");
    if (h5) {
      h5->setAttribute("/", "scenario", summary["scenario"].dump(2));
      h5->setAttribute("/", "summary", summary.dump(2) + "\n");
      h5->commit();
    }
    // The page reads the files just written, as `exozero view` does, inside the same atomic directory.
    if (opt.report) writeReport(dir->path());
    dir->commit();
  }
  if (opt.keepRuns) rep.runs = std::move(results);
  return rep;
}

}  // namespace exo::scenarios
