#include "scenarios/reports/fault_metrics.h"

#include <algorithm>
#include <cmath>

#include "coupling/cuff_loads.h"

namespace exo::scenarios {

using nlohmann::json;

namespace {

json numberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// Whether an event of the safety layer can be the detection of fault f: the checks on its own
/// signal, and the limits (a fault's effects on the motion and the cuff forces) for any fault.
bool detects(const control::SafetyEvent& e, const coupling::FaultSpec& f, const RunResult& r) {
  if (e.t < f.at - 1e-9) return false;
  static const std::vector<std::string> limits = {"velocity_limit", "range_limit", "cuff_force_limit"};
  if (std::find(limits.begin(), limits.end(), e.check) != limits.end()) return true;
  using coupling::FaultClass;
  switch (coupling::faultClass(f.kind)) {
    case FaultClass::kNone: return false;
    case FaultClass::kTiming:
    case FaultClass::kStrap:
    case FaultClass::kHuman: return true;
    case FaultClass::kLoadCell: {
      if (e.check.rfind("load_cell", 0) != 0) return false;
      const std::string& cuff = f.target.front();
      if (e.signal == cuff) return true;
      for (std::size_t c = 0; c < r.series.cuffNames.size() && c < r.cuffFrames.size(); ++c)
        if (r.series.cuffNames[c] == cuff && r.cuffFrames[c] == e.signal) return true;
      return false;
    }
    // An encoder's or a drive's own checks, or the momentum observer on its joint (the observer
    // checks the joint's encoder, drive and model against each other).
    case FaultClass::kEncoder:
      return (e.check.rfind("encoder", 0) == 0 || e.check == "momentum_residual") && e.signal == f.target.front();
    case FaultClass::kActuator:
      return (e.check.rfind("actuator", 0) == 0 || e.check == "momentum_residual") && e.signal == f.target.front();
  }
  return false;
}

}  // namespace

json faultSummaries(const RunResult& r) {
  json out = json::array();
  const RunSeries& s = r.series;
  const std::vector<FaultWindow>& windows = r.metrics.faultWindows();
  for (std::size_t fi = 0; fi < r.faults.size(); ++fi) {
    const coupling::FaultSpec& f = r.faults[fi];
    json e = {{"kind", coupling::toString(f.kind)}, {"at", f.at},
              {"duration", std::isfinite(f.duration) ? json(f.duration) : json(nullptr)}};
    e["target"] = f.target.empty() ? json(nullptr)
                  : f.target.size() == 1 && coupling::faultClass(f.kind) != coupling::FaultClass::kHuman
                      ? json(f.target.front()) : json(f.target);
    const control::SafetyEvent* hit = nullptr;
    for (const control::SafetyEvent& ev : r.safetyEvents)
      if (detects(ev, f, r)) {
        hit = &ev;
        break;
      }
    e["detected"] = hit != nullptr;
    e["detection_latency"] = hit ? json(hit->t - f.at) : json(nullptr);
    e["detected_by"] = hit ? json{{"check", hit->check}, {"signal", hit->signal}, {"cause", hit->cause}} : json(nullptr);
    e["reaction"] = hit ? json(control::toString(hit->reaction)) : json(nullptr);
    const control::SafetyTransition* tr = nullptr;
    for (const control::SafetyTransition& x : r.safetyTransitions)
      if (x.t >= f.at - 1e-9) {
        tr = &x;
        break;
      }
    e["time_to_safe_state"] = tr ? json(tr->rampEnd - f.at) : json(nullptr);
    // The wearer's side over [at, at + window] (RunMetrics accumulated it).
    static const FaultWindow kNone{};
    const FaultWindow& w = fi < windows.size() ? windows[fi] : kNone;
    const double peakF = w.peakF, sumF2 = w.sumF2, peakT = w.peakT, sumT2 = w.sumT2, peakP = w.peakP,
                 peakS = w.peakS, dev = w.dev;
    const bool range = w.range;
    const long n = w.n;
    const bool cuffs = !s.cuffNames.empty() && !s.cuffForce.empty();
    const double nan = std::nan("");
    const bool have = n > 0;
    e["peak_cuff_force"] = numberOrNull(have && cuffs ? peakF : nan);
    e["rms_cuff_force"] = numberOrNull(have && cuffs ? std::sqrt(sumF2 / static_cast<double>(n)) : nan);
    e["peak_interaction_torque"] = numberOrNull(have ? peakT : nan);
    e["rms_interaction_torque"] = numberOrNull(have ? std::sqrt(sumT2 / static_cast<double>(n)) : nan);
    e["peak_pressure"] = numberOrNull(have && cuffs ? peakP / 1000.0 : nan);
    e["peak_shear"] = numberOrNull(have && cuffs ? peakS / 1000.0 : nan);
    const coupling::ComfortThresholds& th = r.comfort;
    e["pressure_above"] = !(have && cuffs) ? json(nullptr)
                          : peakP > th.pressurePain ? json("pain") : peakP > th.pressureDiscomfort ? json("discomfort")
                                                                                                 : json("none");
    e["shear_above"] = !(have && cuffs) ? json(nullptr)
                       : peakS > th.shearPain ? json("pain") : peakS > th.shearDiscomfort ? json("discomfort")
                                                                                       : json("none");
    e["range_exceeded"] = have ? json(range) : json(nullptr);
    e["intention_deviation"] = numberOrNull(have && r.withHuman ? dev : nan);
    // The largest cuff force around the onset, for the campaign's figure.
    json trace = json::array();
    for (const double x : w.trace) trace.push_back(std::isnan(x) ? json(nullptr) : json(x));
    e["cuff_force_trace"] = {{"t0", f.at - kFaultTraceBefore}, {"dt", kFaultTraceStep}, {"peak_cuff_force", trace}};
    out.push_back(e);
  }
  return out;
}

json safetySummary(const RunResult& r) {
  json tr = json::array(), ev = json::array();
  for (const control::SafetyTransition& t : r.safetyTransitions)
    tr.push_back({{"t", t.t}, {"from", control::toString(t.from)}, {"to", control::toString(t.to)}, {"cause", t.cause},
                  {"ramp_end", t.rampEnd}});
  for (const control::SafetyEvent& e : r.safetyEvents)
    ev.push_back({{"t", e.t}, {"check", e.check}, {"signal", e.signal}, {"cause", e.cause},
                  {"reaction", control::toString(e.reaction)}});
  json margins = nullptr;
  if (r.safetyMargins) {
    const control::SafetyMargins& m = *r.safetyMargins;
    margins = {{"load_cell_rate", m.loadCellRate}, {"sample_age", m.sampleAge}, {"frozen", m.frozen},
               {"encoder_mismatch", m.encoderMismatch}, {"velocity_mismatch", m.velocityMismatch},
               {"torque_mismatch", m.torqueMismatch},
               {"momentum_residual", m.momentumResidual}};
  }
  return {{"state", r.safetyState}, {"transitions", tr}, {"events", ev}, {"margins", margins}};
}

}  // namespace exo::scenarios
