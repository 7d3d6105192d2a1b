#pragma once
/// What the loop records of each control instant, and where it goes (docs/outputs.md "Streaming").
/// The loop (scenarios/run/episode.h) fills one RunSample per instant t_k and hands it, once its
/// applied torque is known, to the run's recorder: the metrics accumulated online
/// (scenarios/run/run_metrics.h), and, as the plan's RecordPlan asks, the whole RunSeries in
/// memory (the Python API, tests), a decimated copy for the figures, the cuff series the strap
/// analysis needs, the human's posture on disk (the tracking deviation pairs two runs) and any
/// RowSink (the run CSV streamed to disk). None of them but the whole series grows with the run.
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/types.h"

namespace exo::scenarios {

/// One control instant t_k. State fields are the state at t_k; uCommand and uApplied are held
/// over [t_k, t_k+1) (the last instant's are computed but never applied).
struct RunSample {
  long k{0};                                 ///< the instant's index
  double t{0};                               ///< [s]
  ExoVector exoQ;                            ///< exo joint angles (truth) [rad]; zeros without an exo
  Vector5 humanQ{Vector5::Zero()};           ///< [rad]; zeros without a human
  Vector5 desiredQ{Vector5::Zero()};         ///< the human's intended posture (exo alone: q(0)) [rad]
  ExoVector uCommand, uApplied;              ///< [N m]
  ExoVector tauTrue, tauMeasured;            ///< [N m]
  bool hasCuffs{false};                      ///< exo and human: the cuff fields are set
  std::vector<Vector3> cuffForce, cuffForceG, cuffVelocityG;  ///< per cuff [N], [N], [m/s]
  std::vector<double> cuffPressure, cuffShear;                ///< per cuff [Pa]
  double nullSpaceForce{0};                  ///< [N]
  double activationSq{0}, torqueActivationSq{0}, reserveSq{0};  ///< [-]
  double reserveTorque{0}, humanTorque{0};   ///< [N m]
  bool hasGains{false};                      ///< aitsmc: the gains are set
  ExoVector gainK1, gainK2, gainK3;
};

/// What a run's columns are named after, known when the run starts.
struct RunLayout {
  std::string controller;              ///< registry name, or "human_only"
  std::vector<std::string> exoJoints;  ///< the exo's joint names
  std::vector<std::string> cuffNames;  ///< empty without an exo or without a human
  bool withExo() const { return controller != "human_only"; }
};

/// Receives every sample of a run, in order. begin() is called once before the first sample,
/// finish() once after the last (not when the run throws: the sink's output is then discarded).
class RowSink {
 public:
  virtual ~RowSink() = default;
  virtual void begin(const RunLayout& layout) = 0;
  virtual void add(const RunSample& sample) = 0;
  virtual void finish() = 0;
};

/// What a run keeps of its samples besides the online metrics (RunPlan::recording).
struct RecordPlan {
  /// The whole RunSeries in memory (RunResult::series): the Python API and the tests. Off, the
  /// series holds only the joint and cuff names.
  bool series{true};
  /// > 0: RunResult::preview keeps the samples the figures draw: every sample whose index is a
  /// multiple of the stride calcDecimation gives a run of the planned length at this many
  /// points, and the last sample.
  std::size_t previewPoints{0};
  /// t and the cuff vectors of every sample in RunResult::series (the strap analysis of a sweep:
  /// its spectrum needs the whole |f|). Ignored when `series` keeps everything.
  bool strapSeries{false};
  /// Non-empty: t and the human's posture of every sample are written there, binary
  /// (HumanTraceReader), for the tracking deviation against another run.
  std::filesystem::path humanTrace;
  std::vector<std::shared_ptr<RowSink>> sinks;
};

/// The stride of calcDecimation (scenarios/reports/plots.h): samples 0, s, 2s, ... and n - 1 of
/// n samples are at most maxPoints (>= 3).
std::size_t calcDecimationStride(std::size_t n, std::size_t maxPoints);

/// t and the human's q of every sample, as doubles in native byte order (t, q0..q4 per sample),
/// through a fixed buffer.
class HumanTraceWriter {
 public:
  explicit HumanTraceWriter(const std::filesystem::path& file);  ///< throws exo::Error
  ~HumanTraceWriter();
  HumanTraceWriter(const HumanTraceWriter&) = delete;
  HumanTraceWriter& operator=(const HumanTraceWriter&) = delete;
  void add(double t, const Vector5& q);
  void close();  ///< flushes; throws exo::Error when a write failed

 private:
  std::FILE* m_file{nullptr};
  std::filesystem::path m_path;
};

class HumanTraceReader {
 public:
  explicit HumanTraceReader(const std::filesystem::path& file);  ///< throws exo::Error
  ~HumanTraceReader();
  HumanTraceReader(const HumanTraceReader&) = delete;
  HumanTraceReader& operator=(const HumanTraceReader&) = delete;
  /// The next sample; false at the end of the file.
  bool next(double& t, Vector5& q);

 private:
  std::FILE* m_file{nullptr};
};

}  // namespace exo::scenarios
