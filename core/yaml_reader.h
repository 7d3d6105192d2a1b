#pragma once
/// Checked reading of YAML configuration (scenarios, exo and subject parameter files). Every
/// error is one line: `FILE:LINE:COL: key 'a.b[2].c': expected ..., got ...`. Loaders are the
/// only code that opens files; they use this to fill plain parameter structs.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/types.h"

namespace exo {

/// Index of the first byte that is not valid UTF-8 (RFC 3629: no overlong forms, surrogates or
/// code points above U+10FFFF), or npos.
std::size_t findInvalidUtf8(const std::string& text);

/// A node of a YAML document together with where it came from (file, key path) so that every
/// check can say which file, line and key was wrong.
class YamlView {
 public:
  YamlView(YAML::Node node, std::string file, std::string keyPath)
      : m_node(std::move(node)), m_file(std::move(file)), m_path(std::move(keyPath)) {}

  /// Parses a file; syntax errors name the file, line and column.
  static YamlView loadFile(const std::filesystem::path& path);
  /// Parses text; `sourceName` stands in for the file name in messages.
  static YamlView loadString(const std::string& text, const std::string& sourceName);

  const YAML::Node& node() const { return m_node; }
  const std::string& file() const { return m_file; }
  const std::string& keyPath() const { return m_path; }
  bool isMap() const { return m_node.IsMap(); }
  bool isSequence() const { return m_node.IsSequence(); }
  bool isScalar() const { return m_node.IsScalar(); }
  bool has(const std::string& key) const { return m_node.IsMap() && m_node[key]; }
  std::size_t size() const { return m_node.size(); }

  /// Child by key; throws if it is missing.
  YamlView at(const std::string& key) const;
  /// Child by key, or nullopt if absent.
  std::optional<YamlView> find(const std::string& key) const;
  /// Element of a sequence.
  YamlView at(std::size_t index) const;
  /// Keys of a map in file order.
  std::vector<std::string> keys() const;

  /// Fails on any key not in `allowed` (catches typos such as `stifness`).
  void requireKnownKeys(std::initializer_list<const char*> allowed) const;
  void requireKnownKeys(const std::vector<std::string>& allowed) const;
  void requireMap() const;
  void requireSequence() const;

  double asDouble() const;
  double asDouble(double lo, double hi, const char* unit = "") const;
  long asInt(long lo, long hi) const;
  bool asBool() const;
  std::string asString() const;
  std::string asEnum(std::initializer_list<const char*> choices) const;
  /// A sequence of exactly n numbers.
  std::vector<double> asDoubles(std::size_t n) const;
  Vector3 asVector3() const;
  Vector5 asVector5() const;

  /// Reads `key` into `out` if present, with range [lo, hi]; leaves `out` (the default) otherwise.
  void read(const std::string& key, double& out, double lo, double hi,
            const char* unit = "") const;
  void read(const std::string& key, bool& out) const;
  void read(const std::string& key, std::string& out) const;
  void read(const std::string& key, Vector3& out) const;
  void read(const std::string& key, Vector5& out) const;

  /// Throws exo::Error: "FILE:LINE:COL: key 'PATH': MESSAGE".
  [[noreturn]] void fail(const std::string& message) const;
  /// The "FILE:LINE:COL: key 'PATH'" prefix.
  std::string where() const;

 private:
  YAML::Node m_node;
  std::string m_file;
  std::string m_path;
};

}  // namespace exo
