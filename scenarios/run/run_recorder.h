#pragma once
/// The recorder of one run (scenarios/run/recorder.h): the loop hands it every sample; it feeds
/// the online metrics and what the plan's RecordPlan asks for, and fills a RunResult's series,
/// preview, metrics and human trace.
#include <memory>

#include "scenarios/run/recorder.h"
#include "scenarios/run/run_result.h"

namespace exo::scenarios {

class RunRecorder {
 public:
  /// `plannedSamples`: the samples of a run that reaches its end (the preview's stride).
  RunRecorder(RecordPlan plan, const RunLayout& layout, RunMetrics metrics, std::size_t plannedSamples);
  void add(const RunSample& s);
  /// Flushes the sinks and moves series, preview, metrics and trace into `r`.
  void finish(RunResult& r);

 private:
  RecordPlan m_plan;
  RunLayout m_layout;
  RunSeries m_series, m_preview;
  RunMetrics m_metrics;
  std::size_t m_stride{0};           ///< the preview's, 0 without one
  RunSample m_last;                  ///< the latest sample off the preview's stride
  bool m_lastPending{false};         ///< m_last is later than the preview's last sample
  std::unique_ptr<HumanTraceWriter> m_trace;
};

}  // namespace exo::scenarios
