#include "scenarios/run/run_recorder.h"

namespace exo::scenarios {

RunRecorder::RunRecorder(RecordPlan plan, const RunLayout& layout, RunMetrics metrics, std::size_t plannedSamples)
    : m_plan(std::move(plan)), m_layout(layout), m_series(layout), m_preview(layout), m_metrics(std::move(metrics)) {
  if (m_plan.previewPoints > 0) m_stride = calcDecimationStride(plannedSamples, m_plan.previewPoints);
  if (!m_plan.humanTrace.empty()) m_trace = std::make_unique<HumanTraceWriter>(m_plan.humanTrace);
  if (m_plan.series) {
    const std::size_t n = plannedSamples;
    for (auto* v : {&m_series.exoQ, &m_series.uCommand, &m_series.uApplied, &m_series.tauTrue, &m_series.tauMeasured})
      v->reserve(n);
    for (auto* v : {&m_series.humanQ, &m_series.desiredQ}) v->reserve(n);
    m_series.t.reserve(n);
    m_series.activationSq.reserve(n);
  }
  for (const auto& sink : m_plan.sinks) sink->begin(m_layout);
}

void RunRecorder::add(const RunSample& s) {
  m_metrics.add(s);
  if (m_plan.series) m_series.append(s);
  else if (m_plan.strapSeries) m_series.appendCuffVectors(s);
  if (m_stride > 0) {
    m_lastPending = static_cast<std::size_t>(s.k) % m_stride != 0;
    if (m_lastPending) m_last = s;  // copied into storage sized once (the cuff vectors keep their capacity)
    else m_preview.append(s);
  }
  if (m_trace) m_trace->add(s.t, s.humanQ);
  for (const auto& sink : m_plan.sinks) sink->add(s);
}

void RunRecorder::finish(RunResult& r) {
  if (m_lastPending) m_preview.append(m_last);
  if (m_trace) m_trace->close();
  for (const auto& sink : m_plan.sinks) sink->finish();
  r.series = std::move(m_series);
  r.preview = std::move(m_preview);
  r.metrics = std::move(m_metrics);
  r.humanTrace = m_plan.humanTrace;
}

}  // namespace exo::scenarios
