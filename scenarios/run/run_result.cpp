#include "scenarios/run/run_result.h"

#include "core/error.h"

namespace exo::scenarios {

RunSeries::RunSeries(const RunLayout& layout) : exoJoints(layout.exoJoints), cuffNames(layout.cuffNames) {
  const std::size_t n = cuffNames.size();
  cuffForce.resize(n);
  cuffForceG.resize(n);
  cuffVelocityG.resize(n);
  cuffPressure.resize(n);
  cuffShear.resize(n);
}

void RunSeries::append(const RunSample& s) {
  appendCuffVectors(s);  // t and the cuff vectors
  if (s.hasGains) {
    gainK1.push_back(s.gainK1);
    gainK2.push_back(s.gainK2);
    gainK3.push_back(s.gainK3);
  }
  exoQ.push_back(s.exoQ);
  humanQ.push_back(s.humanQ);
  desiredQ.push_back(s.desiredQ);
  uCommand.push_back(s.uCommand);
  uApplied.push_back(s.uApplied);
  tauTrue.push_back(s.tauTrue);
  tauMeasured.push_back(s.tauMeasured);
  if (s.hasCuffs) {
    for (std::size_t c = 0; c < s.cuffPressure.size() && c < cuffPressure.size(); ++c) {
      cuffPressure[c].push_back(s.cuffPressure[c]);
      cuffShear[c].push_back(s.cuffShear[c]);
    }
    nullSpaceForce.push_back(s.nullSpaceForce);
  }
  activationSq.push_back(s.activationSq);
  torqueActivationSq.push_back(s.torqueActivationSq);
  reserveSq.push_back(s.reserveSq);
  reserveTorque.push_back(s.reserveTorque);
  humanTorque.push_back(s.humanTorque);
}

void RunSeries::appendCuffVectors(const RunSample& s) {
  t.push_back(s.t);
  if (!s.hasCuffs) return;
  for (std::size_t c = 0; c < s.cuffForce.size() && c < cuffForce.size(); ++c) {
    cuffForce[c].push_back(s.cuffForce[c]);
    cuffForceG[c].push_back(s.cuffForceG[c]);
    cuffVelocityG[c].push_back(s.cuffVelocityG[c]);
  }
}

RunSample RunSeries::sample(std::size_t k) const {
  EXO_DEMAND(k < t.size(), "RunSeries::sample({}) of {} samples", k, t.size());
  RunSample s;
  s.k = static_cast<long>(k);
  s.t = t[k];
  s.exoQ = exoQ[k];
  s.humanQ = humanQ[k];
  s.desiredQ = desiredQ[k];
  s.uCommand = uCommand[k];
  s.uApplied = uApplied[k];
  s.tauTrue = tauTrue[k];
  s.tauMeasured = tauMeasured[k];
  s.hasCuffs = !cuffNames.empty() && k < nullSpaceForce.size();
  if (s.hasCuffs) {
    for (std::size_t c = 0; c < cuffNames.size(); ++c) {
      s.cuffForce.push_back(cuffForce[c][k]);
      s.cuffForceG.push_back(cuffForceG[c][k]);
      s.cuffVelocityG.push_back(cuffVelocityG[c][k]);
      s.cuffPressure.push_back(cuffPressure[c][k]);
      s.cuffShear.push_back(cuffShear[c][k]);
    }
    s.nullSpaceForce = nullSpaceForce[k];
  }
  s.activationSq = activationSq[k];
  s.torqueActivationSq = torqueActivationSq[k];
  s.reserveSq = reserveSq[k];
  s.reserveTorque = reserveTorque[k];
  s.humanTorque = humanTorque[k];
  s.hasGains = k < gainK1.size();
  if (s.hasGains) {
    s.gainK1 = gainK1[k];
    s.gainK2 = gainK2[k];
    s.gainK3 = gainK3[k];
  }
  return s;
}

}  // namespace exo::scenarios
