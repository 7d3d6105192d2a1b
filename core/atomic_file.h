#pragma once
/// Atomic output: a reader sees the old file or the complete new one, never a partial file.
/// Write to a temporary file in the same directory, fsync it, then rename over the target.
#include <filesystem>
#include <string_view>

namespace exo {

/// Writes `contents` to `path` atomically; creates parent directories. Throws exo::Error.
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents);

/// Reads a whole file; throws exo::Error naming the file when it cannot be read.
std::string readFile(const std::filesystem::path& path);

/// A directory filled under a temporary name and renamed into place by commit(). If the object
/// is destroyed without commit() the temporary directory is removed, so a failed run leaves no
/// partial output. An existing target is replaced only at commit().
class AtomicDirectory {
 public:
  explicit AtomicDirectory(std::filesystem::path target);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  /// The temporary directory to write into.
  const std::filesystem::path& path() const { return m_tmp; }
  const std::filesystem::path& target() const { return m_target; }
  void commit();

 private:
  std::filesystem::path m_target, m_tmp;
  bool m_committed{false};
};

}  // namespace exo
