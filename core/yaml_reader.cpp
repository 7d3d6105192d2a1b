#include "core/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "core/yaml_strict.h"

namespace exo {

namespace {

std::string childPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return fmt::format("a list of {}", n.size());
  return "a map";
}

/// A map key as text; a key that is a list, a map or null fails at the key itself.
std::string keyName(const YAML::Node& key, const std::string& file, const std::string& parent) {
  if (!key.IsScalar() || findInvalidUtf8(key.Scalar()) != std::string::npos)
    YamlView(key, file, parent).fail(fmt::format("expected a key name (UTF-8 text), got {}", describe(key)));
  return key.Scalar();
}

}  // namespace

std::size_t findInvalidUtf8(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t n = c < 0x80 ? 1 : c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
    if (ok && n >= 3) {
      const auto c1 = static_cast<unsigned char>(text[i + 1]);
      ok = !(c == 0xE0 && c1 < 0xA0) && !(c == 0xED && c1 >= 0xA0) && !(c == 0xF0 && c1 < 0x90) &&
           !(c == 0xF4 && c1 >= 0x90);
    }
    if (!ok) return i;
    i += n;
  }
  return std::string::npos;
}

YamlView YamlView::loadFile(const std::filesystem::path& path) {
  EXO_THROW_UNLESS(std::filesystem::exists(path), "{}: file not found", path.string());
  return loadString(readYamlFile(path), path.string());
}

YamlView YamlView::loadString(const std::string& text, const std::string& sourceName) {
  // Strict YAML 1.2 (core/yaml_strict.h): yaml-cpp's leniencies never reach a loader.
  return YamlView(loadYamlStrictly(text, sourceName), sourceName, "");
}

std::string YamlView::where() const {
  const YAML::Mark m = m_node.Mark();
  std::string s = m_file;
  if (m.line >= 0) s += fmt::format(":{}:{}", m.line + 1, m.column + 1);
  if (!m_path.empty()) s += fmt::format(": key '{}'", m_path);
  return s;
}

void YamlView::fail(const std::string& message) const {
  // Values are quoted in messages; a multi-line or binary one must not break the one-line rule.
  std::string m;
  for (char c : fmt::format("{}: {}", where(), message))
    m += static_cast<unsigned char>(c) < 0x20 ? fmt::format("\\x{:02x}", c) : std::string(1, c);
  throw Error(m);
}

void YamlView::requireMap() const {
  if (!m_node.IsMap()) fail(fmt::format("expected a map of keys, got {}", describe(m_node)));
}

void YamlView::requireSequence() const {
  if (!m_node.IsSequence()) fail(fmt::format("expected a list, got {}", describe(m_node)));
}

YamlView YamlView::at(const std::string& key) const {
  requireMap();
  YAML::Node child = m_node[key];
  if (!child) fail(fmt::format("missing required key '{}'", key));
  return YamlView(child, m_file, childPath(m_path, key));
}

std::optional<YamlView> YamlView::find(const std::string& key) const {
  if (!m_node.IsDefined() || m_node.IsNull()) return std::nullopt;
  requireMap();
  YAML::Node child = m_node[key];
  if (!child) return std::nullopt;
  return YamlView(child, m_file, childPath(m_path, key));
}

YamlView YamlView::at(std::size_t index) const {
  requireSequence();
  if (index >= m_node.size()) fail(fmt::format("expected at least {} entries", index + 1));
  return YamlView(m_node[index], m_file, fmt::format("{}[{}]", m_path, index));
}

std::vector<std::string> YamlView::keys() const {
  requireMap();
  std::vector<std::string> out;
  for (const auto& kv : m_node) out.push_back(keyName(kv.first, m_file, m_path));
  return out;
}

void YamlView::requireKnownKeys(std::initializer_list<const char*> allowed) const {
  requireKnownKeys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlView::requireKnownKeys(const std::vector<std::string>& allowed) const {
  requireMap();
  for (const auto& kv : m_node) {
    const std::string key = keyName(kv.first, m_file, m_path);
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      YamlView child(kv.first, m_file, childPath(m_path, key));
      child.fail(fmt::format("unknown key; expected one of: {}", fmt::join(allowed, ", ")));
    }
  }
}

double YamlView::asDouble() const {
  if (!m_node.IsScalar()) fail(fmt::format("expected a number, got {}", describe(m_node)));
  const std::string& s = m_node.Scalar();
  // yaml-cpp accepts "1.0abc" as 1.0 in some versions; parse strictly ourselves.
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v))
    fail(fmt::format("expected a finite number, got '{}'", s));
  return v;
}

double YamlView::asDouble(double lo, double hi, const char* unit) const {
  const double v = asDouble();
  if (v < lo || v > hi) {
    const std::string u = (unit && *unit) ? std::string(" ") + unit : std::string();
    fail(fmt::format("expected a number in [{}, {}]{}, got {}", lo, hi, u, v));
  }
  return v;
}

long YamlView::asInt(long lo, long hi) const {
  if (!m_node.IsScalar()) fail(fmt::format("expected an integer, got {}", describe(m_node)));
  const std::string& s = m_node.Scalar();
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    fail(fmt::format("expected an integer, got '{}'", s));
  if (v < lo || v > hi) fail(fmt::format("expected an integer in [{}, {}], got {}", lo, hi, v));
  return v;
}

bool YamlView::asBool() const {
  if (m_node.IsScalar()) {
    const std::string& s = m_node.Scalar();
    if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  }
  fail(fmt::format("expected true or false, got {}", describe(m_node)));
}

std::string YamlView::asString() const {
  if (!m_node.IsScalar()) fail(fmt::format("expected a string, got {}", describe(m_node)));
  // Escapes such as "\_" can leave bytes that are not UTF-8 after parsing.
  if (findInvalidUtf8(m_node.Scalar()) != std::string::npos) fail("expected UTF-8 text");
  return m_node.Scalar();
}

std::string YamlView::asEnum(std::initializer_list<const char*> choices) const {
  const std::string s = asString();
  for (const char* c : choices)
    if (s == c) return s;
  fail(fmt::format("expected one of: {}; got '{}'",
                   fmt::join(std::vector<std::string>(choices.begin(), choices.end()), ", "), s));
}

std::vector<double> YamlView::asDoubles(std::size_t n) const {
  if (!m_node.IsSequence() || m_node.size() != n)
    fail(fmt::format("expected a list of {} numbers, got {}", n, describe(m_node)));
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(at(i).asDouble());
  return out;
}

Vector3 YamlView::asVector3() const {
  const auto v = asDoubles(3);
  return Vector3(v[0], v[1], v[2]);
}

Vector5 YamlView::asVector5() const {
  const auto v = asDoubles(5);
  Vector5 out;
  for (int i = 0; i < 5; ++i) out[i] = v[static_cast<std::size_t>(i)];
  return out;
}

void YamlView::read(const std::string& key, double& out, double lo, double hi,
                    const char* unit) const {
  if (auto c = find(key)) out = c->asDouble(lo, hi, unit);
}
void YamlView::read(const std::string& key, bool& out) const {
  if (auto c = find(key)) out = c->asBool();
}
void YamlView::read(const std::string& key, std::string& out) const {
  if (auto c = find(key)) out = c->asString();
}
void YamlView::read(const std::string& key, Vector3& out) const {
  if (auto c = find(key)) out = c->asVector3();
}
void YamlView::read(const std::string& key, Vector5& out) const {
  if (auto c = find(key)) out = c->asVector5();
}

}  // namespace exo
