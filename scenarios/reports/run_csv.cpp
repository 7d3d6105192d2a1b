#include "scenarios/reports/run_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <tuple>

#include "core/error.h"

namespace exo::scenarios {

bool CsvColumns::has(const std::string& group) const {
  return groups.empty() || std::find(groups.begin(), groups.end(), group) != groups.end();
}

std::vector<RunColumnSpec> runColumnSpecs(const RunLayout& layout, const CsvColumns& columns) {
  using S = RunColumnSpec::Source;
  std::vector<RunColumnSpec> out = {{"t", "s", S::kT, 0, 0}};
  const bool exo = layout.withExo();  // the baseline has no exo columns
  const std::vector<std::string> humanJoints(kJointNames.begin(), kJointNames.end());
  // The joint-space groups: the exo's named by its joints, the human's by kJointNames.
  for (const auto& [group, unit, source, isExo] :
       {std::tuple{"exo_q", "rad", S::kExoQ, true}, std::tuple{"human_q", "rad", S::kHumanQ, false},
        std::tuple{"intended_q", "rad", S::kIntendedQ, false}, std::tuple{"u_command", "N m", S::kUCommand, true},
        std::tuple{"u_applied", "N m", S::kUApplied, true}, std::tuple{"tau_int_true", "N m", S::kTauTrue, true},
        std::tuple{"tau_int_measured", "N m", S::kTauMeasured, true}}) {
    if ((isExo && !exo) || !columns.has(group)) continue;
    const std::vector<std::string>& joints = isExo ? layout.exoJoints : humanJoints;
    for (std::size_t j = 0; j < joints.size(); ++j) out.push_back({fmt::format("{}_{}", group, joints[j]), unit, source, j, 0});
  }
  const std::vector<std::string>& cuffs = layout.cuffNames;
  for (const auto& [group, tag, unit, source] : {std::tuple{"cuff_f", "f", "N", S::kCuffF}, std::tuple{"cuff_fG", "fG", "N", S::kCuffFG},
                                                 std::tuple{"cuff_vG", "vG", "m/s", S::kCuffVG}}) {
    if (!columns.has(group)) continue;
    for (std::size_t c = 0; c < cuffs.size(); ++c)
      for (int a = 0; a < 3; ++a) out.push_back({fmt::format("cuff_{}_{}{}", cuffs[c], tag, "xyz"[a]), unit, source, c, a});
  }
  for (const auto& [group, source] : {std::pair{"activation_sq_sum", S::kActivationSq},
                                      std::pair{"torque_activation_sq_sum", S::kTorqueActivationSq},
                                      std::pair{"reserve_sq_sum", S::kReserveSq}})
    if (columns.has(group)) out.push_back({group, "-", source, 0, 0});
  // Added after the original columns (scripts that read by name or position keep working).
  if (!cuffs.empty()) {
    for (std::size_t c = 0; c < cuffs.size(); ++c) {
      if (columns.has("cuff_pressure")) out.push_back({fmt::format("cuff_{}_pressure", cuffs[c]), "kPa", S::kCuffPressure, c, 0});
      if (columns.has("cuff_shear")) out.push_back({fmt::format("cuff_{}_shear", cuffs[c]), "kPa", S::kCuffShear, c, 0});
    }
    if (columns.has("cuff_null_space_force")) out.push_back({"cuff_null_space_force", "N", S::kNullSpaceForce, 0, 0});
  }
  return out;
}

double columnValue(const RunSample& s, const RunColumnSpec& c) {
  using S = RunColumnSpec::Source;
  const auto j = static_cast<Eigen::Index>(c.index);
  switch (c.source) {
    case S::kT: return s.t;
    case S::kExoQ: return s.exoQ[j];
    case S::kHumanQ: return s.humanQ[j];
    case S::kIntendedQ: return s.desiredQ[j];
    case S::kUCommand: return s.uCommand[j];
    case S::kUApplied: return s.uApplied[j];
    case S::kTauTrue: return s.tauTrue[j];
    case S::kTauMeasured: return s.tauMeasured[j];
    case S::kCuffF: return s.cuffForce[c.index][c.axis];
    case S::kCuffFG: return s.cuffForceG[c.index][c.axis];
    case S::kCuffVG: return s.cuffVelocityG[c.index][c.axis];
    case S::kActivationSq: return s.activationSq;
    case S::kTorqueActivationSq: return s.torqueActivationSq;
    case S::kReserveSq: return s.reserveSq;
    case S::kCuffPressure: return s.cuffPressure[c.index] / 1000.0;
    case S::kCuffShear: return s.cuffShear[c.index] / 1000.0;
    case S::kNullSpaceForce: return s.nullSpaceForce;
  }
  return 0.0;
}

std::string formatCsvHeader(const std::vector<RunColumnSpec>& columns) {
  std::string out;
  for (const RunColumnSpec& c : columns) out += fmt::format("{}{} [{}]", out.empty() ? "" : ",", c.name, c.unit);
  out += "\n";
  return out;
}

void appendCsvRow(std::string& out, const RunSample& s, const std::vector<RunColumnSpec>& columns) {
  auto put = std::back_inserter(out);
  for (const RunColumnSpec& c : columns) {
    if (c.source == RunColumnSpec::Source::kT) fmt::format_to(put, "{:.6f}", s.t);
    else fmt::format_to(put, ",{:.9g}", columnValue(s, c));
  }
  out += '\n';
}

std::string formatCsv(const RunResult& r) {
  const std::vector<RunColumnSpec> columns = runColumnSpecs(r.series.layout(r.controller));
  std::string out = formatCsvHeader(columns);
  for (std::size_t k = 0; k < r.series.t.size(); ++k) appendCsvRow(out, r.series.sample(k), columns);
  return out;
}

CsvRunWriter::CsvRunWriter(std::filesystem::path file, long stride, CsvColumns columns)
    : m_file(std::move(file)), m_stride(stride), m_columns(std::move(columns)) {
  EXO_THROW_UNLESS(m_stride >= 1, "{}: output stride must be >= 1, got {}", m_file.string(), m_stride);
}

void CsvRunWriter::begin(const RunLayout& layout) {
  m_specs = runColumnSpecs(layout, m_columns);
  m_out = std::make_unique<AtomicFileWriter>(m_file);
  m_buffer = formatCsvHeader(m_specs);
  m_buffer.reserve(kBufferBytes + (1 << 14));
}

void CsvRunWriter::add(const RunSample& s) {
  if (s.k % m_stride != 0) return;
  appendCsvRow(m_buffer, s, m_specs);
  if (m_buffer.size() >= kBufferBytes) {
    m_out->write(m_buffer);
    m_buffer.clear();
  }
}

void CsvRunWriter::finish() {
  EXO_DEMAND(m_out != nullptr, "CsvRunWriter::finish before begin");
  m_out->write(m_buffer);
  m_buffer.clear();
  m_buffer.shrink_to_fit();
  m_out->commit();
}

}  // namespace exo::scenarios
