#include "scenarios/run/recorder.h"

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace exo::scenarios {

std::size_t calcDecimationStride(std::size_t n, std::size_t maxPoints) {
  EXO_THROW_UNLESS(maxPoints >= 3, "decimation: at least 3 points per curve, got {}", maxPoints);
  return n <= maxPoints ? 1 : (n - 1 + maxPoints - 3) / (maxPoints - 2);
}

// ---- the human's trace ---------------------------------------------------------------------

namespace {
constexpr std::size_t kTraceDoubles = 6;  // t, q0..q4
}

HumanTraceWriter::HumanTraceWriter(const std::filesystem::path& file) : m_path(file) {
  m_file = std::fopen(file.c_str(), "wb");
  EXO_THROW_UNLESS(m_file != nullptr, "{}: cannot open for writing: {}", file.string(), std::strerror(errno));
}

HumanTraceWriter::~HumanTraceWriter() {
  if (m_file) std::fclose(m_file);
}

void HumanTraceWriter::add(double t, const Vector5& q) {
  const double row[kTraceDoubles] = {t, q[0], q[1], q[2], q[3], q[4]};
  EXO_THROW_UNLESS(std::fwrite(row, sizeof(double), kTraceDoubles, m_file) == kTraceDoubles, "{}: write failed: {}",
                   m_path.string(), std::strerror(errno));
}

void HumanTraceWriter::close() {
  if (!m_file) return;
  const bool ok = std::fclose(m_file) == 0;
  m_file = nullptr;
  EXO_THROW_UNLESS(ok, "{}: write failed", m_path.string());
}

HumanTraceReader::HumanTraceReader(const std::filesystem::path& file) {
  m_file = std::fopen(file.c_str(), "rb");
  EXO_THROW_UNLESS(m_file != nullptr, "{}: cannot open: {}", file.string(), std::strerror(errno));
}

HumanTraceReader::~HumanTraceReader() {
  if (m_file) std::fclose(m_file);
}

bool HumanTraceReader::next(double& t, Vector5& q) {
  double row[kTraceDoubles];
  if (std::fread(row, sizeof(double), kTraceDoubles, m_file) != kTraceDoubles) return false;
  t = row[0];
  q << row[1], row[2], row[3], row[4], row[5];
  return true;
}

}  // namespace exo::scenarios
