#include "scenarios/reports/run_columns.h"

#include <fmt/format.h>

#include "core/error.h"
#include "scenarios/reports/run_csv.h"

namespace exo::scenarios {

std::vector<RunColumn> runColumns(const RunResult& r) {
  const RunSeries& s = r.series;
  const std::size_t n = s.t.size();
  // The same columns as the run CSV (scenarios/reports/run_csv.h), in its order.
  const std::vector<RunColumnSpec> specs = runColumnSpecs(s.layout(r.controller));
  std::vector<RunColumn> out;
  for (const RunColumnSpec& c : specs) {
    out.push_back({c.name, c.unit, {}});
    out.back().values.reserve(n);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const RunSample x = s.sample(k);
    for (std::size_t i = 0; i < specs.size(); ++i) out[i].values.push_back(columnValue(x, specs[i]));
  }
  if (s.gainK1.size() == n && n > 0) {
    auto joints = [&](const std::vector<ExoVector>& v, const char* prefix, const char* unit) {
      for (std::size_t i = 0; i < s.exoJoints.size(); ++i) {
        RunColumn c{fmt::format("{}_{}", prefix, s.exoJoints[i]), unit, {}};
        c.values.reserve(n);
        for (const auto& x : v) c.values.push_back(x[static_cast<Eigen::Index>(i)]);
        out.push_back(std::move(c));
      }
    };
    joints(s.gainK1, "gain_k1", "N m");
    joints(s.gainK2, "gain_k2", "N^0.5 m^0.5");
    joints(s.gainK3, "gain_k3", "-");
  }
  return out;
}

std::vector<std::string> stoColumnNames(const std::vector<std::string>& available) {
  std::vector<std::string> out;
  // Joint columns (the exo's named by its joints), in the order given.
  for (const std::string prefix : {"exo_q_", "human_q_", "tau_int_true_", "tau_int_measured_"})
    for (const auto& a : available)
      if (a.rfind(prefix, 0) == 0) out.push_back(a);
  // Cuff forces: every cuff_<name>_f? and cuff_<name>_fG? column, in the order given.
  for (const char* tag : {"_f", "_fG"})
    for (const auto& a : available) {
      if (a.rfind("cuff_", 0) != 0) continue;
      const auto pos = a.rfind(tag);
      if (pos != std::string::npos && pos + std::string(tag).size() + 1 == a.size() &&
          std::string("xyz").find(a.back()) != std::string::npos)
        out.push_back(a);
    }
  return out;
}

std::string formatSto(const std::string& name, const std::vector<double>& time,
                      const std::vector<std::pair<std::string, const std::vector<double>*>>& columns) {
  for (const auto& [label, v] : columns)
    EXO_THROW_UNLESS(v != nullptr && v->size() == time.size(), ".sto column '{}' has {} values, expected {} (one per time)",
                     label, v ? v->size() : 0, time.size());
  std::string out = fmt::format("{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\ntime", name,
                                time.size(), columns.size() + 1);
  for (const auto& c : columns) out += "\t" + c.first;
  out += '\n';
  for (std::size_t k = 0; k < time.size(); ++k) {
    out += fmt::format("{:.17g}", time[k]);
    for (const auto& c : columns) out += fmt::format("\t{:.17g}", (*c.second)[k]);
    out += '\n';
  }
  return out;
}

std::string formatRunSto(const RunResult& run, const std::string& name) {
  const std::vector<RunColumn> cols = runColumns(run);
  std::vector<std::string> names;
  for (const auto& c : cols) names.push_back(c.name);
  std::vector<std::pair<std::string, const std::vector<double>*>> picked;
  for (const auto& n : stoColumnNames(names))
    for (const auto& c : cols)
      if (c.name == n) picked.emplace_back(n, &c.values);
  return formatSto(name, cols.front().values, picked);
}

}  // namespace exo::scenarios
