#pragma once
/// HDF5 time series (`output.format: hdf5 | both`, docs/outputs.md "HDF5"): one `series.h5` per
/// run directory, a group per run (`/<controller>`, `/human_only`; a sweep's or evaluation's
/// kept series `/<subject>/<controller>`) holding a 1-D float64 dataset per column of the run
/// CSV (the same names, scenarios/reports/run_csv.h runColumnSpecs; aitsmc adds its gains as
/// scenarios/reports/run_columns.h names them) with its unit as the attribute `unit`, chunked
/// and compressed (shuffle + deflate, `output.compression`). The file's root holds the attributes `format`
/// ("exozero-series 1"), `exozero_version`, `scenario` (the resolved scenario, JSON) and
/// `summary` (summary.json's text), as variable-length UTF-8 strings; each run group `rows`,
/// `stride` (samples between rows) and `control_period` [s].
///
/// The file is written under a temporary name and renamed into place by commit(), like every
/// other output. HDF5 calls from any thread go through one lock: runs in parallel threads can
/// stream into one file.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/reports/csv_table.h"
#include "scenarios/reports/run_columns.h"
#include "scenarios/reports/run_csv.h"
#include "scenarios/run/recorder.h"

namespace exo::scenarios {

/// The series file of a run directory.
inline constexpr const char* kSeriesFile = "series.h5";
inline constexpr const char* kSeriesFormat = "exozero-series 1";

/// A series file being written.
class H5SeriesFile {
 public:
  /// Rows per chunk of every dataset (and per write): 4096 doubles, 32 KiB.
  static constexpr std::size_t kChunkRows = 4096;
  /// Creates the parent directories and the temporary file. Throws exo::Error.
  explicit H5SeriesFile(std::filesystem::path file);
  /// Without commit(): closes and removes the temporary file.
  ~H5SeriesFile();
  H5SeriesFile(const H5SeriesFile&) = delete;
  H5SeriesFile& operator=(const H5SeriesFile&) = delete;

  /// A sink writing one run into group `group` ("itsmc", "male50/itsmc"; parents created): every
  /// `stride`-th sample, the column groups `columns`, each chunk shuffled and deflated at
  /// `compression` (zlib level 1-9; 0: neither filter). The file must outlive the run.
  std::shared_ptr<RowSink> runWriter(const std::string& group, long stride, double controlPeriod,
                                     CsvColumns columns = {}, int compression = kDefaultCompression);
  static constexpr int kDefaultCompression = 1;
  /// A text (variable-length UTF-8 string) or number attribute of the object at `path` ("/",
  /// "male50", ...). Throws exo::Error.
  void setAttribute(const std::string& path, const std::string& name, const std::string& text);
  void setAttribute(const std::string& path, const std::string& name, double value);
  /// Copies group `sourceGroup` of the series file `source` (every dataset and attribute) to
  /// `group` of this file (parents created).
  void copyGroup(const std::filesystem::path& source, const std::string& sourceGroup, const std::string& group);
  /// Flushes, closes and renames the file into place. Throws exo::Error.
  void commit();
  const std::filesystem::path& path() const { return m_path; }

 private:
  std::filesystem::path m_path, m_tmp;
  std::int64_t m_file{-1};
};

/// One job's series (`sweep` / `evaluate --keep-series`): the runs it wrote into its own file,
/// to become group `group` of the merged series.h5.
struct SeriesPart {
  std::filesystem::path file;  ///< the job's series file; when it is missing, `group` of the
                               ///< previous merged file (a resumed command) is taken instead
  std::string group;           ///< e.g. "male50" (sweep), "paper_scenario1/sample:7:3" (evaluate)
  std::string fingerprint;     ///< the job's identity, kept as the group's attribute `fingerprint`
  std::vector<std::pair<std::string, std::string>> text;  ///< more text attributes of the group
};
/// True when the part's runs are on disk: its own file, or its group with the same fingerprint
/// in the merged file `merged` (a command run before).
bool haveSeriesPart(const SeriesPart& part, const std::filesystem::path& merged);
/// Writes `merged` atomically: each part's runs under its group (from its file, else from the
/// previous `merged`), the root attributes `scenario` and `summary`; then removes the parts'
/// files. Returns the file's size in bytes.
std::uint64_t mergeSeriesParts(const std::filesystem::path& merged, const std::vector<SeriesPart>& parts,
                               const std::string& scenarioJson, const std::string& summaryJson);

/// Reading a series file back. Every function throws exo::Error naming the file and the object
/// when it is missing, unreadable or not what is expected.
/// The groups (or datasets) directly under `group`, in creation order.
std::vector<std::string> h5Children(const std::filesystem::path& file, const std::string& group);
bool h5Exists(const std::filesystem::path& file, const std::string& path);
/// A text attribute; nullopt when the object has no attribute `name`.
std::optional<std::string> h5TextAttribute(const std::filesystem::path& file, const std::string& path,
                                           const std::string& name);
/// Every column of run group `group`, in file order, with its unit.
std::vector<RunColumn> readH5Columns(const std::filesystem::path& file, const std::string& group);
/// The run group as a CsvTable (header "name [unit]", as a run CSV's), keeping the rows for
/// which keep(k, t) holds (every row without `keep`), read a block of rows at a time.
CsvTable readH5Table(const std::filesystem::path& file, const std::string& group,
                     const std::function<bool(std::size_t, double)>& keep = {});
CsvScan scanH5Table(const std::filesystem::path& file, const std::string& group);

/// A run directory's series of run `name` (a controller, "human_only"): `<name>.csv` when the
/// directory has it, else group `/<name>` of its series.h5. Throws exo::Error when neither holds it.
CsvTable readRunTable(const std::filesystem::path& dir, const std::string& name,
                      const std::function<bool(std::size_t, double)>& keep = {});
CsvScan scanRunTable(const std::filesystem::path& dir, const std::string& name);
/// The file the run's series come from (for messages).
std::filesystem::path runTableSource(const std::filesystem::path& dir, const std::string& name);

}  // namespace exo::scenarios
