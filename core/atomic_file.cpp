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

void writeFileAtomically(const fs::path& path, std::string_view contents) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  EXO_THROW_UNLESS(!ec, "{}: cannot create directory: {}", dir.string(), ec.message());
  const fs::path tmp = dir / (path.filename().string() + uniqueSuffix());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    EXO_THROW_UNLESS(out.good(), "{}: cannot open for writing: {}", tmp.string(),
                     std::strerror(errno));
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out.good()) {
      out.close();
      fs::remove(tmp, ec);
      EXO_THROW("{}: write failed", path.string());
    }
  }
  fsyncPath(tmp, O_RDONLY);
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    EXO_THROW("{}: cannot rename temporary file into place: {}", path.string(), ec.message());
  }
  fsyncPath(dir, O_RDONLY | O_DIRECTORY);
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
