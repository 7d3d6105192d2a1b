#pragma once
/// The self-describing text container of policy files and checkpoints:
///   line 1:   "<magic> <version>"
///   then:     one "key value" line per entry (keys have no spaces; values no newlines);
///             real numbers are written as C99 hex floats, so a round trip is bit-exact
///   last:     "checksum fnv1a64 <16 hex digits>" over every byte before that line.
/// Errors from parse() and the getters are one line naming the file and what is wrong.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace exo::learning {

std::uint64_t fnv1a64(std::string_view bytes);

class KeyValueFile {
 public:
  KeyValueFile(std::string magic, int version) : m_magic(std::move(magic)), m_version(version) {}

  void set(const std::string& key, const std::string& value);
  void setInt(const std::string& key, std::int64_t v);
  void setReal(const std::string& key, double v);
  void setReals(const std::string& key, const double* v, std::int64_t n);
  template <typename Derived>
  void setVector(const std::string& key, const Eigen::MatrixBase<Derived>& v) {
    std::vector<double> tmp(static_cast<std::size_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) tmp[static_cast<std::size_t>(i)] = static_cast<double>(v(i));
    setReals(key, tmp.data(), static_cast<std::int64_t>(tmp.size()));
  }

  std::string serialize() const;
  /// Writes atomically (temporary file + rename).
  void write(const std::filesystem::path& path) const;

  /// Parses and verifies magic, version (must equal `version`) and checksum.
  static KeyValueFile parse(std::string_view text, const std::string& source,
                            const std::string& magic, int version);
  static KeyValueFile read(const std::filesystem::path& path, const std::string& magic,
                           int version);

  bool has(const std::string& key) const { return m_entries.count(key) != 0; }
  const std::string& get(const std::string& key) const;
  std::int64_t getInt(const std::string& key) const;
  double getReal(const std::string& key) const;
  /// expected < 0: any length.
  std::vector<double> getReals(const std::string& key, std::int64_t expected = -1) const;
  Eigen::VectorXd getVector(const std::string& key, std::int64_t expected = -1) const;
  /// Entries whose key starts with prefix, with the prefix removed.
  std::map<std::string, std::string> withPrefix(const std::string& prefix) const;
  const std::string& source() const { return m_source; }

 private:
  std::string m_magic, m_source;
  int m_version;
  std::map<std::string, std::string> m_entries;
  std::vector<std::string> m_order;
};

}  // namespace exo::learning
