#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "core/error.h"

namespace exo {
namespace fs = std::filesystem;

namespace {

std::string uniqueSuffix() {
  static thread_local std::mt19937_64 gen{std::random_device{}()};
  return fmt::format(".tmp-{}-{:x}", static_cast<long>(::getpid()), gen());
}

void fsyncPath(const fs::path& p, int flags) {
  const int fd = ::open(p.c_str(), flags);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

fs::path temporaryPathFor(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return dir / (path.filename().string() + uniqueSuffix());
}

void renameIntoPlace(const fs::path& tmp, const fs::path& path) {
  fsyncPath(tmp, O_RDONLY);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    EXO_THROW("{}: cannot rename temporary file into place: {}", path.string(), ec.message());
  }
  fsyncPath(path.has_parent_path() ? path.parent_path() : fs::path("."), O_RDONLY | O_DIRECTORY);
}

void writeFileAtomically(const fs::path& path, std::string_view contents) {
  AtomicFileWriter out(path);
  out.write(contents);
  out.commit();
}

AtomicFileWriter::AtomicFileWriter(fs::path path) : m_path(std::move(path)) {
  const fs::path dir = m_path.has_parent_path() ? m_path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  EXO_THROW_UNLESS(!ec, "{}: cannot create directory: {}", dir.string(), ec.message());
  m_tmp = temporaryPathFor(m_path);
  m_file = std::fopen(m_tmp.c_str(), "wb");
  EXO_THROW_UNLESS(m_file != nullptr, "{}: cannot open for writing: {}", m_tmp.string(), std::strerror(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (m_file) {
    std::fclose(m_file);
    std::error_code ec;
    fs::remove(m_tmp, ec);
  }
}

void AtomicFileWriter::write(std::string_view bytes) {
  EXO_DEMAND(m_file != nullptr, "AtomicFileWriter::write after commit");
  EXO_THROW_UNLESS(std::fwrite(bytes.data(), 1, bytes.size(), m_file) == bytes.size(), "{}: write failed: {}",
                   m_path.string(), std::strerror(errno));
  m_bytes += bytes.size();
}

void AtomicFileWriter::commit() {
  EXO_DEMAND(m_file != nullptr, "AtomicFileWriter committed twice");
  const bool flushed = std::fflush(m_file) == 0;
  const bool closed = std::fclose(m_file) == 0;
  m_file = nullptr;
  if (!flushed || !closed) {
    std::error_code ec;
    fs::remove(m_tmp, ec);
    EXO_THROW("{}: write failed", m_path.string());
  }
  renameIntoPlace(m_tmp, m_path);
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXO_THROW_UNLESS(in.good(), "{}: cannot open file: {}", path.string(), std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  EXO_THROW_UNLESS(!in.bad(), "{}: read failed", path.string());
  return ss.str();
}

AtomicDirectory::AtomicDirectory(fs::path target) : m_target(std::move(target)) {
  if (m_target.filename().empty()) m_target = m_target.parent_path();
  const fs::path parent = m_target.has_parent_path() ? m_target.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  EXO_THROW_UNLESS(!ec, "{}: cannot create directory: {}", parent.string(), ec.message());
  m_tmp = parent / (m_target.filename().string() + uniqueSuffix());
  fs::create_directory(m_tmp, ec);
  EXO_THROW_UNLESS(!ec, "{}: cannot create directory: {}", m_tmp.string(), ec.message());
}

AtomicDirectory::~AtomicDirectory() {
  if (!m_committed) {
    std::error_code ec;
    fs::remove_all(m_tmp, ec);
  }
}

void AtomicDirectory::commit() {
  EXO_DEMAND(!m_committed, "AtomicDirectory committed twice");
  std::error_code ec;
  fs::path old;
  if (fs::exists(m_target)) {
    // rename(2) cannot replace a non-empty directory: move the old one aside first.
    old = m_target.parent_path() / (m_target.filename().string() + uniqueSuffix() + ".old");
    fs::rename(m_target, old, ec);
    EXO_THROW_UNLESS(!ec, "{}: cannot move the old output aside: {}", m_target.string(),
                     ec.message());
  }
  fs::rename(m_tmp, m_target, ec);
  EXO_THROW_UNLESS(!ec, "{}: cannot rename output into place: {}", m_target.string(),
                   ec.message());
  m_committed = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace exo
