#pragma once
/// A numeric CSV file read back (the run CSVs of compare/run: a header line naming the columns
/// with units, then one row of numbers per sample). Non-numeric cells read as NaN. A run CSV can
/// be gigabytes: scanCsv() and the `keep` form of readCsvTable() read it line by line and keep
/// only the rows asked for.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace exo::scenarios {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  /// The file's row index of each kept row, increasing (readCsvTable with `keep`); empty when
  /// every row was kept.
  std::vector<std::size_t> index;
  std::size_t totalRows{0};  ///< rows in the file
  /// Index of the first column whose name starts with `prefix`; throws naming `file`.
  int column(const std::string& prefix, const std::filesystem::path& file) const;
  /// -1 when there is none.
  int findColumn(const std::string& prefix) const;
  /// The file's row k (kept); throws exo::Error when it was not kept.
  const std::vector<double>& row(std::size_t k) const;
};

/// Throws exo::Error on a missing or empty file or a row with the wrong number of cells.
CsvTable readCsvTable(const std::filesystem::path& file);
/// The same, keeping only the rows k (0-based, in file order) for which keep(k, first cell)
/// holds; every row's cell count is still checked.
CsvTable readCsvTable(const std::filesystem::path& file, const std::function<bool(std::size_t, double)>& keep);

/// Header, row count and the last row's first cell (t), without keeping any row.
struct CsvScan {
  std::vector<std::string> header;
  std::size_t rows{0};
  double lastFirst{0};
};
CsvScan scanCsv(const std::filesystem::path& file);

}  // namespace exo::scenarios
