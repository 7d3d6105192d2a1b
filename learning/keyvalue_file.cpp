#include "learning/keyvalue_file.h"

#include <cerrno>
#include <cstdlib>

#include "core/atomic_file.h"
#include "core/error.h"

namespace exo::learning {

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

void KeyValueFile::set(const std::string& key, const std::string& value) {
  EXO_THROW_UNLESS(!key.empty() && key.find_first_of(" \t\r\n") == std::string::npos,
                   "key '{}' must be non-empty without whitespace", key);
  EXO_THROW_UNLESS(value.find_first_of("\r\n") == std::string::npos,
                   "value of '{}' must not contain a line break", key);
  if (!m_entries.count(key)) m_order.push_back(key);
  m_entries[key] = value;
}

void KeyValueFile::setInt(const std::string& key, std::int64_t v) { set(key, std::to_string(v)); }

void KeyValueFile::setReal(const std::string& key, double v) { set(key, fmt::format("{:a}", v)); }

void KeyValueFile::setReals(const std::string& key, const double* v, std::int64_t n) {
  std::string s = std::to_string(n);
  fmt::memory_buffer buf;
  for (std::int64_t i = 0; i < n; ++i) fmt::format_to(std::back_inserter(buf), " {:a}", v[i]);
  s.append(buf.data(), buf.size());
  set(key, s);
}

std::string KeyValueFile::serialize() const {
  std::string out = fmt::format("{} {}\n", m_magic, m_version);
  for (const std::string& k : m_order) {
    out += k;
    out += ' ';
    out += m_entries.at(k);
    out += '\n';
  }
  out += fmt::format("checksum fnv1a64 {:016x}\n", fnv1a64(out));
  return out;
}

void KeyValueFile::write(const std::filesystem::path& path) const {
  writeFileAtomically(path, serialize());
}

KeyValueFile KeyValueFile::parse(std::string_view text, const std::string& source,
                                 const std::string& magic, int version) {
  KeyValueFile f(magic, version);
  f.m_source = source;
  const std::size_t firstEnd = text.find('\n');
  EXO_THROW_UNLESS(firstEnd != std::string_view::npos, "{}: empty or not a {} file", source,
                   magic);
  const std::string_view first = text.substr(0, firstEnd);
  EXO_THROW_UNLESS(first.substr(0, magic.size() + 1) == magic + " ",
                   "{}: not a {} file (first line '{:.40}')", source, magic, first);
  const std::string verText(first.substr(magic.size() + 1));
  char* endp = nullptr;
  const long ver = std::strtol(verText.c_str(), &endp, 10);
  EXO_THROW_UNLESS(endp && *endp == '\0' && !verText.empty(), "{}: bad version '{}'", source,
                   verText);
  EXO_THROW_UNLESS(ver == version, "{}: format version {} is not supported (this build reads {})",
                   source, ver, version);
  // The checksum line is the last line.
  EXO_THROW_UNLESS(!text.empty() && text.back() == '\n',
                   "{}: truncated (no final checksum line)", source);
  const std::size_t lastStart = text.rfind('\n', text.size() - 2);
  const std::string_view last = text.substr(lastStart + 1, text.size() - lastStart - 2);
  constexpr std::string_view kPrefix = "checksum fnv1a64 ";
  EXO_THROW_UNLESS(last.substr(0, kPrefix.size()) == kPrefix && last.size() == kPrefix.size() + 16,
                   "{}: truncated or corrupt (last line is not a checksum)", source);
  const std::string stored(last.substr(kPrefix.size()));
  const std::uint64_t computed = fnv1a64(text.substr(0, lastStart + 1));
  EXO_THROW_UNLESS(stored == fmt::format("{:016x}", computed),
                   "{}: checksum mismatch (stored {}, computed {:016x}): the file is corrupt or "
                   "was edited",
                   source, stored, computed);
  std::size_t pos = firstEnd + 1;
  int lineNo = 2;
  while (pos < lastStart + 1) {
    const std::size_t end = text.find('\n', pos);
    const std::string_view line = text.substr(pos, end - pos);
    const std::size_t sp = line.find(' ');
    EXO_THROW_UNLESS(sp != std::string_view::npos && sp > 0, "{}: line {} is not 'key value'",
                     source, lineNo);
    const std::string key(line.substr(0, sp));
    EXO_THROW_UNLESS(!f.m_entries.count(key), "{}: line {}: duplicate key '{}'", source, lineNo,
                     key);
    f.m_order.push_back(key);
    f.m_entries[key] = std::string(line.substr(sp + 1));
    pos = end + 1;
    ++lineNo;
  }
  return f;
}

KeyValueFile KeyValueFile::read(const std::filesystem::path& path, const std::string& magic,
                                int version) {
  const std::string text = readFile(path);
  return parse(text, fmt::format("file '{}'", path.string()), magic, version);
}

const std::string& KeyValueFile::get(const std::string& key) const {
  auto it = m_entries.find(key);
  EXO_THROW_UNLESS(it != m_entries.end(), "{}: missing key '{}'", m_source, key);
  return it->second;
}

std::int64_t KeyValueFile::getInt(const std::string& key) const {
  const std::string& s = get(key);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  EXO_THROW_UNLESS(!s.empty() && *end == '\0' && errno == 0,
                   "{}: key '{}' must be an integer, got '{:.40}'", m_source, key, s);
  return v;
}

double KeyValueFile::getReal(const std::string& key) const {
  const std::string& s = get(key);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  EXO_THROW_UNLESS(!s.empty() && *end == '\0', "{}: key '{}' must be a number, got '{:.40}'",
                   m_source, key, s);
  return v;
}

std::vector<double> KeyValueFile::getReals(const std::string& key, std::int64_t expected) const {
  const std::string& s = get(key);
  const char* p = s.c_str();
  char* end = nullptr;
  const long long n = std::strtoll(p, &end, 10);
  EXO_THROW_UNLESS(end != p && n >= 0, "{}: key '{}' must start with its element count", m_source,
                   key);
  EXO_THROW_UNLESS(expected < 0 || n == expected,
                   "{}: key '{}' has {} values, the architecture needs {}", m_source, key, n,
                   expected);
  std::vector<double> out(static_cast<std::size_t>(n));
  p = end;
  for (long long i = 0; i < n; ++i) {
    out[static_cast<std::size_t>(i)] = std::strtod(p, &end);
    EXO_THROW_UNLESS(end != p, "{}: key '{}': value {} of {} is missing or not a number",
                     m_source, key, i, n);
    p = end;
  }
  while (*p == ' ') ++p;
  EXO_THROW_UNLESS(*p == '\0', "{}: key '{}' has more than its {} values", m_source, key, n);
  return out;
}

Eigen::VectorXd KeyValueFile::getVector(const std::string& key, std::int64_t expected) const {
  const std::vector<double> v = getReals(key, expected);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

std::map<std::string, std::string> KeyValueFile::withPrefix(const std::string& prefix) const {
  std::map<std::string, std::string> out;
  for (const auto& [k, v] : m_entries)
    if (k.compare(0, prefix.size(), prefix) == 0) out[k.substr(prefix.size())] = v;
  return out;
}

}  // namespace exo::learning
