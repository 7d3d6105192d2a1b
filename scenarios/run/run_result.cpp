#include "scenarios/run/run_result.h"

#include <utility>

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

namespace {

// Each per-sample field beside its series, once for append() and sample().
template <class T>
using Field = std::pair<std::vector<T> RunSeries::*, T RunSample::*>;
const Field<ExoVector> kExoFields[] = {{&RunSeries::exoQ, &RunSample::exoQ},
                                       {&RunSeries::uCommand, &RunSample::uCommand},
                                       {&RunSeries::uApplied, &RunSample::uApplied},
                                       {&RunSeries::tauTrue, &RunSample::tauTrue},
                                       {&RunSeries::tauMeasured, &RunSample::tauMeasured}};
const Field<ExoVector> kGainFields[] = {
    {&RunSeries::gainK1, &RunSample::gainK1}, {&RunSeries::gainK2, &RunSample::gainK2}, {&RunSeries::gainK3, &RunSample::gainK3}};
const Field<Vector5> kHumanFields[] = {{&RunSeries::humanQ, &RunSample::humanQ}, {&RunSeries::desiredQ, &RunSample::desiredQ}};
const Field<double> kScalarFields[] = {{&RunSeries::activationSq, &RunSample::activationSq},
                                       {&RunSeries::torqueActivationSq, &RunSample::torqueActivationSq},
                                       {&RunSeries::reserveSq, &RunSample::reserveSq},
                                       {&RunSeries::reserveTorque, &RunSample::reserveTorque},
                                       {&RunSeries::humanTorque, &RunSample::humanTorque}};
// Per cuff: the series of each cuff beside the sample's per-cuff vector.
template <class T>
using CuffField = std::pair<std::vector<std::vector<T>> RunSeries::*, std::vector<T> RunSample::*>;
const CuffField<Vector3> kCuffVectorFields[] = {{&RunSeries::cuffForce, &RunSample::cuffForce},
                                                {&RunSeries::cuffForceG, &RunSample::cuffForceG},
                                                {&RunSeries::cuffVelocityG, &RunSample::cuffVelocityG}};
const CuffField<double> kCuffStressFields[] = {{&RunSeries::cuffPressure, &RunSample::cuffPressure},
                                               {&RunSeries::cuffShear, &RunSample::cuffShear}};

template <class Fields>
void appendFields(RunSeries& ser, const RunSample& s, const Fields& fields) {
  for (const auto& [series, field] : fields) (ser.*series).push_back(s.*field);
}

template <class Fields>
void appendCuffFields(RunSeries& ser, const RunSample& s, const Fields& fields) {
  for (const auto& [series, field] : fields)
    for (std::size_t c = 0; c < (s.*field).size() && c < (ser.*series).size(); ++c) (ser.*series)[c].push_back((s.*field)[c]);
}

template <class Fields>
void copyFields(const RunSeries& ser, std::size_t k, RunSample& s, const Fields& fields) {
  for (const auto& [series, field] : fields) s.*field = (ser.*series)[k];
}

template <class Fields>
void copyCuffFields(const RunSeries& ser, std::size_t k, RunSample& s, const Fields& fields) {
  for (const auto& [series, field] : fields)
    for (const auto& perCuff : ser.*series) (s.*field).push_back(perCuff[k]);
}

}  // namespace

void RunSeries::append(const RunSample& s) {
  appendCuffVectors(s);  // t and the cuff vectors
  if (s.hasGains) appendFields(*this, s, kGainFields);
  appendFields(*this, s, kExoFields);
  appendFields(*this, s, kHumanFields);
  appendFields(*this, s, kScalarFields);
  if (s.hasCuffs) {
    appendCuffFields(*this, s, kCuffStressFields);
    nullSpaceForce.push_back(s.nullSpaceForce);
  }
}

void RunSeries::appendCuffVectors(const RunSample& s) {
  t.push_back(s.t);
  if (s.hasCuffs) appendCuffFields(*this, s, kCuffVectorFields);
}

RunSample RunSeries::sample(std::size_t k) const {
  EXO_DEMAND(k < t.size(), "RunSeries::sample({}) of {} samples", k, t.size());
  RunSample s;
  s.k = static_cast<long>(k);
  s.t = t[k];
  copyFields(*this, k, s, kExoFields);
  copyFields(*this, k, s, kHumanFields);
  copyFields(*this, k, s, kScalarFields);
  s.hasCuffs = !cuffNames.empty() && k < nullSpaceForce.size();
  if (s.hasCuffs) {
    copyCuffFields(*this, k, s, kCuffVectorFields);
    copyCuffFields(*this, k, s, kCuffStressFields);
    s.nullSpaceForce = nullSpaceForce[k];
  }
  s.hasGains = k < gainK1.size();
  if (s.hasGains) copyFields(*this, k, s, kGainFields);
  return s;
}

}  // namespace exo::scenarios
