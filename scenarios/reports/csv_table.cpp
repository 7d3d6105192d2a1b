#include "scenarios/reports/csv_table.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace exo::scenarios {

namespace fs = std::filesystem;

int CsvTable::findColumn(const std::string& prefix) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i].rfind(prefix, 0) == 0) return static_cast<int>(i);
  return -1;
}

int CsvTable::column(const std::string& prefix, const fs::path& file) const {
  const int c = findColumn(prefix);
  EXO_THROW_UNLESS(c >= 0, "{}: no column '{}'", file.string(), prefix);
  return c;
}

const std::vector<double>& CsvTable::row(std::size_t k) const {
  if (index.empty()) {
    EXO_THROW_UNLESS(k < rows.size(), "CSV row {} of {}", k, rows.size());
    return rows[k];
  }
  const auto it = std::lower_bound(index.begin(), index.end(), k);
  EXO_THROW_UNLESS(it != index.end() && *it == k, "CSV row {} was not read", k);
  return rows[static_cast<std::size_t>(it - index.begin())];
}

namespace {

/// Reads the file line by line: the header, then for each non-empty line its row index, its
/// first cell and the line itself.
template <class OnRow>
std::vector<std::string> forEachCsvRow(const fs::path& file, OnRow&& onRow) {
  std::ifstream in(file, std::ios::binary);
  EXO_THROW_UNLESS(in.good(), "{}: cannot open file: {}", file.string(), std::strerror(errno));
  std::vector<std::string> header;
  std::string line;
  EXO_THROW_UNLESS(static_cast<bool>(std::getline(in, line)), "{}: empty file", file.string());
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
  int lineNo = 1;
  std::size_t k = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty()) continue;
    // Cells: as getline(',') splits them (a trailing comma adds none).
    std::size_t cells = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (line.back() == ',') --cells;
    EXO_THROW_UNLESS(cells == header.size(), "{}:{}: expected {} columns, got {}", file.string(), lineNo,
                     header.size(), cells);
    char* end = nullptr;
    double first = std::strtod(line.c_str(), &end);
    if (end == line.c_str() || (*end != ',' && *end != '\0')) first = std::nan("");
    onRow(k++, first, line);
  }
  EXO_THROW_UNLESS(!in.bad(), "{}: read failed", file.string());
  return header;
}

std::vector<double> parseRow(const std::string& line) {
  std::vector<double> row;
  std::stringstream ls(line);
  for (std::string cell; std::getline(ls, cell, ',');) {
    char* end = nullptr;
    row.push_back(std::strtod(cell.c_str(), &end));
    if (end == cell.c_str()) row.back() = std::nan("");
  }
  return row;
}

}  // namespace

CsvTable readCsvTable(const fs::path& file, const std::function<bool(std::size_t, double)>& keep) {
  CsvTable csv;
  bool all = true;
  csv.header = forEachCsvRow(file, [&](std::size_t k, double first, const std::string& line) {
    ++csv.totalRows;
    if (keep && !keep(k, first)) {
      all = false;
      return;
    }
    csv.rows.push_back(parseRow(line));
    csv.index.push_back(k);
  });
  EXO_THROW_UNLESS(csv.totalRows > 0, "{}: no samples", file.string());
  if (all) csv.index.clear();
  return csv;
}

CsvTable readCsvTable(const fs::path& file) { return readCsvTable(file, nullptr); }

CsvScan scanCsv(const fs::path& file) {
  CsvScan scan;
  scan.header = forEachCsvRow(file, [&](std::size_t, double first, const std::string&) {
    ++scan.rows;
    scan.lastFirst = first;
  });
  EXO_THROW_UNLESS(scan.rows > 0, "{}: no samples", file.string());
  return scan;
}

}  // namespace exo::scenarios
