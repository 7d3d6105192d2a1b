#pragma once
/// Atomic output: a reader sees the old file or the complete new one, never a partial file.
/// Write to a temporary file in the same directory, fsync it, then rename over the target.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace exo {

/// Writes `contents` to `path` atomically; creates parent directories. Throws exo::Error.
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents);

/// A unique temporary name in `path`'s directory (`NAME.tmp-PID-RANDOM`), for a file that a
/// library writes itself before renameIntoPlace().
std::filesystem::path temporaryPathFor(const std::filesystem::path& path);
/// Fsyncs the finished file `tmp`, renames it over `path` and fsyncs the directory; on failure
/// removes `tmp` and throws exo::Error.
void renameIntoPlace(const std::filesystem::path& tmp, const std::filesystem::path& path);

/// A file written piece by piece under a temporary name in its directory (the same name, fsync
/// and rename as writeFileAtomically) and renamed into place by commit(): a streamed output (a
/// run's CSV written while it runs) is complete or absent, never partial. Destroyed without
/// commit(), the temporary file is removed. Writes are buffered by stdio.
class AtomicFileWriter {
 public:
  /// Creates the parent directories and opens the temporary file. Throws exo::Error.
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::string_view bytes);  ///< throws exo::Error when the write fails
  /// Flushes, fsyncs, renames the file into place and fsyncs the directory. Throws exo::Error.
  void commit();
  std::uint64_t bytesWritten() const { return m_bytes; }
  const std::filesystem::path& path() const { return m_path; }

 private:
  std::filesystem::path m_path, m_tmp;
  std::FILE* m_file{nullptr};
  std::uint64_t m_bytes{0};
};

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
