#include "coupling/sensors.h"

#include <cmath>

#include "core/error.h"

namespace exo::coupling {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
double lowPassAlpha(double cutoffHz, double dt) {
  return cutoffHz > 0 ? 1.0 - std::exp(-kTwoPi * cutoffHz * dt) : 1.0;
}
}  // namespace

Vector5 calcInteractionTorque(const NominalModel& kin, const Vector5& q,
                              const std::vector<std::string>& cuffs, const std::vector<Vector6>& w_C) {
  Vector5 tau = Vector5::Zero();
  for (std::size_t c = 0; c < cuffs.size(); ++c) {
    const int f = kin.params().findFrame(cuffs[c]);
    EXO_DEMAND(f >= 0, "cuff frame {}", cuffs[c]);
    const Matrix3 R = kin.calcLinkRotation(q, kin.params().frames[static_cast<std::size_t>(f)].link);
    Vector6 w_G;
    w_G << R * w_C[c].head<3>(), R * w_C[c].tail<3>();
    tau += kin.calcFrameJacobian(q, cuffs[c]).transpose() * w_G;
  }
  return tau;
}

SensorModel::SensorModel(const SensorParams& p, std::vector<std::string> cuffNames,
                         std::vector<int> cuffLinks, double controlPeriod, std::uint64_t seed)
    : m_p(p), m_names(std::move(cuffNames)), m_links(std::move(cuffLinks)), m_dt(controlPeriod),
      m_velAlpha(lowPassAlpha(p.encoder.velocityCutoffHz, controlPeriod)),
      m_cellAlpha(lowPassAlpha(p.loadCell.bandwidthHz, controlPeriod)),
      m_delaySteps(static_cast<int>(std::lround(p.loadCell.delay / controlPeriod))),
      m_rng(makeRng(seed, 0x5E45)) {
  EXO_THROW_UNLESS(p.encoder.resolution >= 0, "sensors.encoder.resolution must be >= 0 rad");
  EXO_THROW_UNLESS(p.loadCell.forceNoiseSd >= 0 && p.loadCell.torqueNoiseSd >= 0,
                   "sensors.load_cell noise must be >= 0");
}

void SensorModel::reset(const Vector5& q, const Vector5& qdot, const std::vector<Vector6>& w) {
  m_prevQ = q;
  m_qdot = qdot;
  m_filtered = w;
  m_delay.assign(w.size(), {});
  for (std::size_t c = 0; c < w.size(); ++c)
    m_delay[c].assign(static_cast<std::size_t>(m_delaySteps), w[c]);
}

Observation SensorModel::measure(double t, const Vector5& qTrue, const std::vector<Vector6>& w,
                                 const NominalModel& kin) {
  Observation o;
  o.t = t;
  const double res = m_p.encoder.resolution;
  for (int i = 0; i < 5; ++i) o.q[i] = res > 0 ? res * std::round(qTrue[i] / res) : qTrue[i];
  m_qdot += m_velAlpha * ((o.q - m_prevQ) / m_dt - m_qdot);
  m_prevQ = o.q;
  o.qdot = m_qdot;
  std::vector<Vector6> meas(w.size());
  for (std::size_t c = 0; c < w.size(); ++c) {
    Vector6 x = w[c] + m_p.loadCell.bias;
    for (int k = 0; k < 3; ++k) x[k] += m_p.loadCell.torqueNoiseSd * sampleNormal(m_rng);
    for (int k = 3; k < 6; ++k) x[k] += m_p.loadCell.forceNoiseSd * sampleNormal(m_rng);
    if (m_delaySteps > 0) {
      m_delay[c].push_back(x);
      x = m_delay[c].front();
      m_delay[c].pop_front();
    }
    m_filtered[c] += m_cellAlpha * (x - m_filtered[c]);
    meas[c] = m_filtered[c];
    o.cuffs.push_back(CuffMeasurement{m_names[c], m_links[c], meas[c]});
  }
  o.tauInt = calcInteractionTorque(kin, o.q, m_names, meas);
  return o;
}

}  // namespace exo::coupling
