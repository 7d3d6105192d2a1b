// docs/controller_parameters.md is the user's reference of every controller's and the safety
// layer's parameters. Each of its rows is read here and compared, field by field (key, unit,
// valid range, default), with the registry's tables, in both directions: a field the page does
// not list, a row the registry does not know, or a range, unit or default that differs fails.
// A range moved in the code therefore fails here until the page says so too.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <sstream>

#include "control/registry.h"

namespace exo::control {
namespace {

const char* kPage = EXOZERO_SOURCE_DIR "/docs/controller_parameters.md";

std::string formatDefault(const std::vector<double>& d) {
  if (d.size() == 1) return fmt::format("{}", d[0]);
  return fmt::format("[{}]", fmt::join(d, ", "));
}

/// The row the page must hold for one field: | table | key | unit | min | max | default | doc |
std::string rowOf(const std::string& table, const FieldSpec& f) {
  return fmt::format("| {} | `{}` | {} | {} | {} | {} | {} |", table, f.key, f.unit, f.lo, f.hi, formatDefault(f.defaults), f.doc);
}

std::map<std::string, std::string> expectedRows() {
  std::map<std::string, std::string> rows;
  for (const ControllerInfo& info : controllerInfos())
    for (const FieldSpec& f : info.fields) rows[info.name + "." + f.key] = rowOf(info.name, f);
  for (const FieldSpec& f : safetyFields()) rows["safety." + f.key] = rowOf("safety", f);
  return rows;
}

TEST(ParameterDocs, EveryRegistryFieldIsOnThePageWithItsUnitRangeAndDefault) {
  std::ifstream in(kPage);
  ASSERT_TRUE(in.good()) << kPage;
  std::map<std::string, std::string> found;  // "table.key" -> the page's row
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| ", 0) != 0 || line.find("| `") == std::string::npos) continue;
    const std::size_t a = line.find('|', 1), k0 = line.find('`'), k1 = line.find('`', k0 + 1);
    ASSERT_NE(k1, std::string::npos) << line;
    std::string table = line.substr(2, a - 3);
    found[table + "." + line.substr(k0 + 1, k1 - k0 - 1)] = line;
  }
  const auto expected = expectedRows();
  ASSERT_GE(expected.size(), 30u);  // every controller's fields and the safety layer's
  std::string missing;
  for (const auto& [name, row] : expected) {
    const auto it = found.find(name);
    if (it == found.end()) {
      missing += row + "\n";
      continue;
    }
    EXPECT_EQ(it->second, row) << name << ": the page's row differs from the registry";
  }
  EXPECT_TRUE(missing.empty()) << "rows missing from " << kPage << ":\n" << missing;
  for (const auto& [name, row] : found) EXPECT_TRUE(expected.count(name)) << "the registry has no field " << name << ": " << row;
}

}  // namespace
}  // namespace exo::control
