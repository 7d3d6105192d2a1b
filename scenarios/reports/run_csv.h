#pragma once
/// The run CSV (`<controller>.csv`, `human_only.csv`): the header naming every column with its
/// unit, then one row per written sample. formatCsv() makes it from a series kept in memory;
/// CsvRunWriter streams it to disk while the run goes, through a bounded buffer, at the
/// scenario's output rate and with its columns (`output:`, docs/scenario_reference.md). Both
/// print a sample with the same functions, so the two files are the same bytes.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "scenarios/run/recorder.h"
#include "scenarios/run/run_result.h"

namespace exo::scenarios {

/// Which column groups (scenarios/format/scenario.h outputColumnGroups) are written: empty =
/// every group. `t` is always the first column.
struct CsvColumns {
  std::vector<std::string> groups;
  bool has(const std::string& group) const;
};

/// One column of a run's table: its name (the CSV header's without the unit), unit, and where its
/// value comes from in a sample.
struct RunColumnSpec {
  enum class Source {
    kT, kExoQ, kHumanQ, kIntendedQ, kUCommand, kUApplied, kTauTrue, kTauMeasured, kCuffF, kCuffFG, kCuffVG,
    kActivationSq, kTorqueActivationSq, kReserveSq, kCuffPressure, kCuffShear, kNullSpaceForce
  };
  std::string name, unit;
  Source source{Source::kT};
  std::size_t index{0};  ///< the joint or the cuff
  int axis{0};           ///< x, y, z of a cuff vector
};
/// The columns written for a run of this layout, in file order, `t` first.
std::vector<RunColumnSpec> runColumnSpecs(const RunLayout& layout, const CsvColumns& columns = {});
/// The column's value in a sample, in its unit (stresses in kPa).
double columnValue(const RunSample& s, const RunColumnSpec& c);

std::string formatCsvHeader(const std::vector<RunColumnSpec>& columns);
/// Appends the row of sample `s` (ending in '\n').
void appendCsvRow(std::string& out, const RunSample& s, const std::vector<RunColumnSpec>& columns);

/// One CSV with units in the header, every sample and column of the run's in-memory series.
std::string formatCsv(const RunResult& run);

/// Streams a run's CSV to `file` atomically (core/atomic_file.h AtomicFileWriter): the header
/// at begin(), every `stride`-th sample (k = 0, stride, 2 stride, ...) as it comes, through a
/// buffer flushed at kBufferBytes, renamed into place at finish().
class CsvRunWriter : public RowSink {
 public:
  static constexpr std::size_t kBufferBytes = 1 << 20;
  CsvRunWriter(std::filesystem::path file, long stride = 1, CsvColumns columns = {});
  void begin(const RunLayout& layout) override;
  void add(const RunSample& s) override;
  void finish() override;
  std::uint64_t bytesWritten() const { return m_out ? m_out->bytesWritten() : 0; }

 private:
  std::filesystem::path m_file;
  long m_stride;
  CsvColumns m_columns;
  std::vector<RunColumnSpec> m_specs;
  std::unique_ptr<AtomicFileWriter> m_out;
  std::string m_buffer;
};

}  // namespace exo::scenarios
