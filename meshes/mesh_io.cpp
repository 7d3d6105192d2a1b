#include "meshes/mesh_io.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace exo::meshes {
namespace {

std::string oneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

std::string lowerExtension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

/// For a .stl that is not ASCII ("solid" followed by facets), checks the header's triangle count
/// against the limit and the file size before assimp allocates anything.
void precheckBinaryStl(const fs::path& path, std::uintmax_t size, std::size_t maxTriangles) {
  std::ifstream in(path, std::ios::binary);
  EXO_THROW_UNLESS(in.good(), "{}: cannot open", path.string());
  std::array<char, 84> head{};
  in.read(head.data(), head.size());
  const auto got = static_cast<std::size_t>(in.gcount());
  std::string start(head.data(), std::min<std::size_t>(got, 80));
  start.erase(0, std::min(start.find_first_not_of(" \t\r\n"), start.size()));
  // An ASCII STL starts with "solid" and contains "facet"; binary files may start with "solid".
  const bool solid = start.rfind("solid", 0) == 0;
  if (solid && start.find("facet") != std::string::npos) return;
  if (solid && size < 84) return;  // short ASCII file
  if (solid) {
    std::uint32_t n = 0;
    std::memcpy(&n, head.data() + 80, 4);
    if (84 + 50ull * n != size) return;  // not a consistent binary file: let assimp parse ASCII
  }
  EXO_THROW_UNLESS(got == 84, "{}: truncated binary STL: {} bytes, shorter than the 84-byte header",
                   path.string(), size);
  std::uint32_t n = 0;
  std::memcpy(&n, head.data() + 80, 4);
  EXO_THROW_UNLESS(n <= maxTriangles, "{}: binary STL declares {} triangles, more than the limit {}",
                   path.string(), n, maxTriangles);
  EXO_THROW_UNLESS(size >= 84 + 50ull * n,
                   "{}: truncated binary STL: header declares {} triangles ({} bytes), file has {} "
                   "bytes", path.string(), n, 84 + 50ull * n, size);
}

/// A PLY header's elements in file order, as far as the body check below needs them.
struct PlyProperty {
  std::string name, type;  ///< type: the list's value type for a list
  std::string countType;   ///< non-empty for a list
};
struct PlyElement {
  std::string name;
  long long count{0};
  std::vector<PlyProperty> properties;
};

/// Byte size of a PLY scalar type, 0 if unknown; `integer` tells integer from float types.
int plyTypeSize(const std::string& t, bool* integer = nullptr) {
  static const std::array<std::pair<const char*, int>, 16> kTypes{{
      {"char", 1}, {"uchar", 1}, {"int8", 1}, {"uint8", 1}, {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2}, {"int", 4}, {"uint", 4}, {"int32", 4}, {"uint32", 4},
      {"float", -4}, {"float32", -4}, {"double", -8}, {"float64", -8}}};
  for (const auto& [name, size] : kTypes)
    if (t == name) {
      if (integer) *integer = size > 0;
      return std::abs(size);
    }
  return 0;
}

/// Reads the values of a PLY body (ASCII: one element instance per line, as the PLY format and
/// assimp's reader have it; binary: packed, in either byte order).
class PlyBodyReader {
 public:
  PlyBodyReader(std::string body, bool ascii, bool bigEndian)
      : body_(std::move(body)), ascii_(ascii), bigEndian_(bigEndian) {}

  /// ASCII: moves to the next line; false at the end of the body.
  bool beginInstance() {
    if (!ascii_) return true;
    if (pos_ >= body_.size()) return false;
    const std::size_t end = std::min(body_.find('\n', pos_), body_.size());
    line_ = std::string_view(body_).substr(pos_, end - pos_);
    pos_ = end + 1;
    return true;
  }
  /// The next value of a PLY type; nullopt if it is missing, not a number of that type or, for
  /// an integer type, out of its range. Floats may be NaN or infinite (the importer checks the
/// vertex coordinates after assimp).
  std::optional<double> next(const std::string& type) {
    bool integer = false;
    const int size = plyTypeSize(type, &integer);
    const bool isSigned = type[0] != 'u';
    if (ascii_) {
      const std::size_t b = line_.find_first_not_of(" \t\r");
      if (b == std::string_view::npos) return std::nullopt;
      const std::size_t e = std::min(line_.find_first_of(" \t\r", b), line_.size());
      const std::string token(line_.substr(b, e - b));
      line_.remove_prefix(e);
      char* end = nullptr;
      if (!integer) {
        const double v = std::strtod(token.c_str(), &end);  // nan and inf are floats too
        if (end != token.c_str() + token.size()) return std::nullopt;
        return v;
      }
      errno = 0;
      const long long v = std::strtoll(token.c_str(), &end, 10);
      if (end != token.c_str() + token.size() || errno != 0) return std::nullopt;
      const int bits = 8 * size;
      const long long lo = isSigned ? -(1ll << (bits - 1)) : 0;
      const long long hi = isSigned ? (1ll << (bits - 1)) - 1 : (1ll << bits) - 1;
      if (v < lo || v > hi) return std::nullopt;
      return static_cast<double>(v);
    }
    if (body_.size() - pos_ < static_cast<std::size_t>(size)) return std::nullopt;
    unsigned char b[8];
    std::memcpy(b, body_.data() + pos_, static_cast<std::size_t>(size));
    pos_ += static_cast<std::size_t>(size);
    if (bigEndian_) std::reverse(b, b + size);  // to the host's order (little-endian hosts only)
    switch (size) {
      case 1: return isSigned && integer ? double(std::int8_t(b[0])) : double(b[0]);
      case 2: {
        std::uint16_t u;
        std::memcpy(&u, b, 2);
        return isSigned ? double(std::int16_t(u)) : double(u);
      }
      case 4: {
        std::uint32_t u;
        std::memcpy(&u, b, 4);
        if (!integer) {
          float f;  // any bits are a float (real files have NaN normals)
          std::memcpy(&f, b, 4);
          return f;
        }
        return isSigned ? double(std::int32_t(u)) : double(u);
      }
      default: {
        double d;
        std::memcpy(&d, b, 8);
        return d;
      }
    }
  }
  /// ASCII: whether the line has no values left.
  bool instanceEnded() const {
    return !ascii_ || line_.find_first_not_of(" \t\r") == std::string_view::npos;
  }
  /// Bytes left (binary).
  std::size_t bytesLeft() const { return body_.size() - pos_; }

 private:
  std::string body_;
  bool ascii_, bigEndian_;
  std::size_t pos_{0};
  std::string_view line_;
};

constexpr const char* kPlyTypeNames =
    "char, uchar, short, ushort, int, uint, float, double or their sized aliases int8, uint8, int16, uint16, int32, "
    "uint32, float32, float64";
constexpr const char* kPlyIntegerTypeNames =
    "an integer type: char, uchar, short, ushort, int, uint, int8, uint8, int16, uint16, int32 or uint32";

/// Header text for a message, in quotes: at most 60 bytes, bytes outside printable ASCII as \xNN.
std::string quotedText(std::string_view s) {
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < 60; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
    else out += fmt::format("\\x{:02x}", c);
  }
  return out + (s.size() > 60 ? "...'" : "'");
}

/// The words of a PLY header line, split at spaces and tabs as assimp does.
std::vector<std::string_view> plyWords(std::string_view line) {
  std::vector<std::string_view> words;
  for (std::size_t b = line.find_first_not_of(" \t"); b != std::string_view::npos; b = line.find_first_not_of(" \t", b)) {
    const std::size_t e = std::min(line.find_first_of(" \t", b), line.size());
    words.push_back(line.substr(b, e - b));
    b = e;
  }
  return words;
}

/// A PLY header as the body check and assimp both read it.
struct PlyHeader {
  std::string format;  ///< ascii, binary_little_endian or binary_big_endian
  std::vector<PlyElement> elements;
  std::size_t bodyStart{0};  ///< byte offset of the body in the file
};

/// Parses the PLY header at the start of `head` (the file's first bytes; `wholeFile` if that is all
/// of it), by the format's grammar (Turk, "The PLY polygon file format", 1994): a line "ply", a line
/// "format ascii|binary_little_endian|binary_big_endian 1.0", then "element NAME COUNT" lines, each
/// followed by its "property TYPE NAME" or "property list COUNT_TYPE ITEM_TYPE NAME" lines, comment
/// and obj_info lines, and a line "end_header". Anything else is refused with its line number, as
/// Debian's assimp 5.2 reads such headers otherwise than the body check would: it drops a property
/// of a type it does not know and every property after it (then reads the body shifted and aborts
/// in its triangulation; found by fuzz_mesh_import), drops the properties after a comment, obj_info
/// or blank line inside an element, reads an element it has no name for as empty (or with the
/// count its name starts with), and loops for ever on "end_headerX". Before the first element,
/// blank and free-text lines are skipped, as by assimp: Blender 2.47 wrote one (PLY/Wuson.ply in
/// assimp-testmodels).
PlyHeader parsePlyHeader(const std::string& name, std::string_view head, bool wholeFile) {
  std::vector<std::string_view> lines;
  PlyHeader h;
  bool ended = false;
  for (std::size_t pos = 0; pos < head.size() && !ended;) {
    const std::size_t nl = head.find('\n', pos);
    if (nl == std::string_view::npos && !wholeFile) break;  // a line cut at the end of the head
    const std::size_t end = nl == std::string_view::npos ? head.size() : nl;
    std::string_view line = head.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF
    lines.push_back(line);
    pos = h.bodyStart = end == head.size() ? end : end + 1;
    const std::vector<std::string_view> words = plyWords(line);
    ended = !words.empty() && words[0] == "end_header";
  }
  // Without end_header, Debian's assimp 5.2 loops for ever or crashes (segfault) on the header
  // (found by fuzz_mesh_import): refuse before assimp reads the file.
  EXO_THROW_UNLESS(ended, "{}: PLY header has no end_header line in its first {} bytes", name, head.size());

  const auto where = [&](std::size_t i) { return fmt::format("{}: PLY header line {}", name, i + 1); };
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (const char c : lines[i])
      EXO_THROW_UNLESS(static_cast<unsigned char>(c) >= 0x20 || c == '\t',
                       "{}: control character {} (expected text lines ending in LF or CRLF)", where(i),
                       quotedText(std::string_view(&c, 1)));
  const auto typeSize = [&](std::string_view type, std::size_t i, const char* what, bool integerOnly) {
    bool integer = false;
    const int size = plyTypeSize(std::string(type), &integer);
    EXO_THROW_UNLESS(size > 0, "{}: unknown {} {} (expected {})", where(i), what, quotedText(type),
                     integerOnly ? kPlyIntegerTypeNames : kPlyTypeNames);
    EXO_THROW_UNLESS(integer || !integerOnly, "{}: {} {} is not an integer type (expected {})", where(i), what,
                     quotedText(type), kPlyIntegerTypeNames);
    return size;
  };

  const std::vector<std::string_view> magic = plyWords(lines[0]);
  EXO_THROW_UNLESS(magic.size() == 1 && magic[0] == "ply", "{}: expected 'ply', got {}", where(0), quotedText(lines[0]));
  const std::vector<std::string_view> format = plyWords(lines[1]);  // lines[0] is not the end_header
  EXO_THROW_UNLESS(format.size() == 3 && format[0] == "format" && format[2] == "1.0" &&
                       (format[1] == "ascii" || format[1] == "binary_little_endian" ||
                        format[1] == "binary_big_endian"),
                   "{}: expected 'format ascii 1.0', 'format binary_little_endian 1.0' or 'format "
                   "binary_big_endian 1.0', got {}",
                   where(1), quotedText(lines[1]));
  h.format = std::string(format[1]);
  std::vector<std::size_t> elementLines;
  std::size_t propertiesEnded = 0;  // the line after the last element's properties (0: none yet)
  for (std::size_t i = 2; i + 1 < lines.size(); ++i) {
    const std::vector<std::string_view> w = plyWords(lines[i]);
    const std::string_view keyword = w.empty() ? std::string_view() : w[0];
    if (keyword == "element") {
      EXO_THROW_UNLESS(w.size() == 3, "{}: expected 'element NAME COUNT', got {}", where(i), quotedText(lines[i]));
      long long count = -1;
      const auto [end, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), count);
      EXO_THROW_UNLESS(ec == std::errc() && end == w[2].data() + w[2].size() && count >= 0,
                       "{}: element {} count {} is not an integer from 0 to {}", where(i), quotedText(w[1]),
                       quotedText(w[2]), std::numeric_limits<long long>::max());
      for (std::size_t k = 0; k < h.elements.size(); ++k)
        EXO_THROW_UNLESS(h.elements[k].name != w[1], "{}: a second element {} (line {} declares the first)", where(i),
                         quotedText(w[1]), elementLines[k] + 1);
      h.elements.push_back({std::string(w[1]), count, {}});
      elementLines.push_back(i);
      propertiesEnded = 0;
      continue;
    }
    if (keyword == "property") {
      EXO_THROW_UNLESS(!h.elements.empty(), "{}: 'property' before any 'element' line", where(i));
      EXO_THROW_UNLESS(propertiesEnded == 0,
                       "{}: 'property' after line {} {} in element {} (assimp 5.2 ends an element's properties at "
                       "the first line of another kind and drops the rest)",
                       where(i), propertiesEnded + 1, quotedText(lines[propertiesEnded]),
                       quotedText(h.elements.back().name));
      const bool list = w.size() > 1 && w[1] == "list";
      EXO_THROW_UNLESS(w.size() == (list ? 5u : 3u),
                       "{}: expected 'property TYPE NAME' or 'property list COUNT_TYPE ITEM_TYPE NAME', got {}",
                       where(i), quotedText(lines[i]));
      PlyProperty p;
      p.name = std::string(w.back());
      p.type = std::string(w[list ? 3 : 1]);
      if (list) {
        p.countType = std::string(w[2]);
        typeSize(p.countType, i, "list count type", true);
        typeSize(p.type, i, "list item type", false);
      } else {
        typeSize(p.type, i, "property type", false);
      }
      h.elements.back().properties.push_back(p);
      continue;
    }
    if (!h.elements.empty() && propertiesEnded == 0) propertiesEnded = i;
    if (keyword == "comment" || keyword == "obj_info") continue;
    EXO_THROW_UNLESS(h.elements.empty(),
                     "{}: expected 'element', 'property', 'comment', 'obj_info' or 'end_header', got {}", where(i),
                     quotedText(lines[i]));
    EXO_THROW_UNLESS(keyword != "format", "{}: a second format line", where(i));
  }
  EXO_THROW_UNLESS(plyWords(lines.back()).size() == 1, "{}: expected 'end_header' alone on its line, got {}",
                   where(lines.size() - 1), quotedText(lines.back()));

  // assimp 5.2 knows these elements; it reads any other one as having as many instances as its name's
  // leading digits say (none: 0), which shifts the elements after it.
  static const std::array<const char*, 5> kAssimpElements{"vertex", "face", "tristrips", "edge", "material"};
  for (std::size_t k = 0; k < h.elements.size(); ++k) {
    const PlyElement& e = h.elements[k];
    if (std::find(kAssimpElements.begin(), kAssimpElements.end(), e.name) != kAssimpElements.end()) continue;
    EXO_THROW_UNLESS(!std::isdigit(static_cast<unsigned char>(e.name[0])),
                     "{}: element name {} starts with a digit (assimp 5.2 reads it as the element's count)",
                     where(elementLines[k]), quotedText(e.name));
    for (std::size_t j = k + 1; j < h.elements.size() && e.count > 0; ++j)
      EXO_THROW_UNLESS(h.elements[j].count == 0,
                       "{}: element {} has {} instances before element {}: assimp 5.2 reads an element other than "
                       "vertex, face, tristrips, edge or material as empty, and so would read its body as the next "
                       "element's (declare it last)",
                       where(elementLines[k]), quotedText(e.name), e.count, quotedText(h.elements[j].name));
  }
  return h;
}

/// Checks a PLY body against its header before assimp reads it: every declared element instance
/// is there with one value of its type per property (a list: a count in range, then that many
/// values; ASCII: one instance per line, nothing left over on it), face vertex indices are below
/// the vertex count, no face has an empty index list and every tristrips instance has a run of 3
/// indices. Debian's assimp 5.2 aborts on a face without indices or a strip without a triangle
/// (ai_assert in its triangulation; found by fuzz_mesh_import) and silently reads short lines as
/// zeros. The header is one parsePlyHeader accepted: known types, integer list counts.
void precheckPlyBody(const fs::path& path, std::uintmax_t offset, const std::string& format,
                     const std::vector<PlyElement>& elements) {
  const std::string name = path.string();
  const bool ascii = format == "ascii";
  std::ifstream in(path, std::ios::binary);
  EXO_THROW_UNLESS(in.good(), "{}: cannot open", name);
  in.seekg(static_cast<std::streamoff>(offset));
  std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  PlyBodyReader r(std::move(body), ascii, format == "binary_big_endian");
  long long numVertices = 0;
  for (const PlyElement& e : elements)
    if (e.name == "vertex") {
      numVertices = e.count;
      break;
    }
  for (const PlyElement& e : elements) {
    const bool face = e.name == "face", strips = e.name == "tristrips";
    for (long long i = 0; i < e.count; ++i) {
      EXO_THROW_UNLESS(r.beginInstance(), "{}: PLY body ends before {} {} of {}", name, e.name, i, e.count);
      for (const PlyProperty& p : e.properties) {
        const auto missing = [&] {
          if (!ascii) return fmt::format("{}: PLY body ends inside {} {} of {}", name, e.name, i, e.count);
          return fmt::format("{}: PLY {} {}: '{}'{} is missing or not of type {}", name, e.name, i, p.name,
                             p.countType.empty() ? "" : " list count", p.countType.empty() ? p.type : p.countType);
        };
        if (p.countType.empty()) {
          EXO_THROW_UNLESS(r.next(p.type).has_value(), "{}", missing());
          continue;
        }
        const std::optional<double> n = r.next(p.countType);
        EXO_THROW_UNLESS(n.has_value() && *n >= 0, "{}", missing());
        const bool indices = (face || strips) && (p.name == "vertex_indices" || p.name == "vertex_index");
        EXO_THROW_UNLESS(!(indices && face && *n == 0), "{}: PLY face {} has no vertex indices", name, i);
        EXO_THROW_UNLESS(ascii || *n * plyTypeSize(p.type) <= static_cast<double>(r.bytesLeft()), "{}", missing());
        long long run = 0, longestRun = 0;
        for (long long k = 0; k < static_cast<long long>(*n); ++k) {
          const std::optional<double> v = r.next(p.type);
          EXO_THROW_UNLESS(v.has_value() || !ascii, "{}: PLY {} {}: list '{}' has fewer than its {} values or one not of type {}",
                           name, e.name, i, p.name, static_cast<long long>(*n), p.type);
          EXO_THROW_UNLESS(v.has_value(), "{}", missing());
          if (!indices) continue;
          const bool separator = strips && *v == -1;
          EXO_THROW_UNLESS(separator || (*v >= 0 && *v < static_cast<double>(numVertices) && *v == std::floor(*v)),
                           "{}: PLY {} {}: vertex index {} is not one of the {} vertices", name, e.name, i, *v,
                           numVertices);
          run = separator ? 0 : run + 1;
          longestRun = std::max(longestRun, run);
        }
        EXO_THROW_UNLESS(!(indices && strips && longestRun < 3),
                         "{}: PLY tristrips {} has no run of 3 vertex indices (no triangle)", name, i);
      }
      EXO_THROW_UNLESS(r.instanceEnded(), "{}: PLY {} {}: more values on its line than its properties declare", name,
                       e.name, i);
    }
  }
}

/// The variant an OFF keyword "[ST][C][N][4][n]OFF" names (Geomview's OFF format, as Debian's
/// assimp 5.2 reads it): texture coordinates, colours, normals, a homogeneous coordinate, and a
/// dimension line; nullopt if `word` is not such a keyword.
struct OffVariant {
  bool texCoords{false}, colors{false}, normals{false}, homogeneous{false}, dimension{false};
};
std::optional<OffVariant> parseOffKeyword(std::string_view word) {
  OffVariant v;
  const auto take = [&](std::string_view prefix) {
    if (word.substr(0, prefix.size()) != prefix) return false;
    word.remove_prefix(prefix.size());
    return true;
  };
  v.texCoords = take("ST");
  v.colors = take("C");
  v.normals = take("N");
  v.homogeneous = take("4");
  v.dimension = take("n");
  if (word != "OFF") return std::nullopt;
  return v;
}

/// A decimal number as both strtod and assimp's fast_atoreal_move read it alike:
/// [+-](digits[.[digits]] | .digits)[(e|E)[+-]digits]; no nan, inf, hex or decimal comma.
std::optional<double> parseOffNumber(std::string_view t) {
  std::size_t i = t.empty() || (t[0] != '+' && t[0] != '-') ? 0 : 1;
  const auto digits = [&] {
    const std::size_t b = i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i;
    return i - b;
  };
  const std::size_t whole = digits();
  std::size_t fraction = 0;
  if (i < t.size() && t[i] == '.') {
    ++i;
    fraction = digits();
  }
  if (whole == 0 && fraction == 0) return std::nullopt;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (digits() == 0) return std::nullopt;
  }
  if (i != t.size()) return std::nullopt;
  const double v = std::strtod(std::string(t).c_str(), nullptr);
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

/// A count or vertex index: decimal digits only, as assimp's strtoul10 reads them.
std::optional<unsigned long long> parseOffInteger(std::string_view t) {
  unsigned long long v = 0;
  if (t.empty() || !std::isdigit(static_cast<unsigned char>(t[0]))) return std::nullopt;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size()) return std::nullopt;
  return v;
}

/// Checks a whole OFF file by the format's grammar (Geomview, "OFF files") as Debian's assimp 5.2
/// reads it, before assimp does, and refuses with the line anything else: assimp takes a NUL or
/// form feed for a line end, skips blank lines but reads whitespace-only and comment lines inside
/// the body as data, splits lines longer than its 4096-byte buffer, clamps out-of-range vertex
/// indices, drops faces of 0 or more than 9 vertices, and aborts in its triangulation when the
/// body ends early (found by fuzz_mesh_import: NUL bytes before the edge count). The grammar:
/// blank and # comment lines; the keyword [ST][C][N][4][n]OFF alone on its line; for nOFF a line
/// with the dimension 1 to 3; a line "vertices faces edges"; one line per vertex with its
/// coordinates [w] [nx ny nz] [r g b a] [s t] (assimp 5.2 reads four colour values); one line per
/// face "n i_1 ... i_n" with at most 4 colour values after it; then blank and comment lines only.
/// Every line is text: printable characters and tabs, ending in LF or CRLF; # starts a comment.
void precheckOff(const std::string& name, std::string_view text,
                 const std::function<void(const char*, unsigned long long)>& checkCount) {
  std::size_t pos = 0, lineNo = 0;
  std::string_view line;    // the current line without its comment
  std::vector<std::string_view> words;
  std::string_view raw;     // the current line as written, for messages
  const auto where = [&] { return fmt::format("{}: OFF line {}", name, lineNo); };
  // The next line, split into words; false at the end of the file.
  const auto next = [&] {
    if (pos >= text.size()) return false;
    const std::size_t nl = std::min(text.find('\n', pos), text.size());
    raw = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++lineNo;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);  // CRLF
    for (const char c : raw)
      EXO_THROW_UNLESS((static_cast<unsigned char>(c) >= 0x20 && c != 0x7f) || c == '\t',
                       "{}: control character {} (expected text lines ending in LF or CRLF)", where(),
                       quotedText(std::string_view(&c, 1)));
    line = raw.substr(0, raw.find('#'));
    words = plyWords(line);
    return true;
  };
  // The next line with words, skipping blank and comment lines (as assimp does in the header).
  const auto nextData = [&](const std::string& expected) {
    while (true) {
      EXO_THROW_UNLESS(next(), "{}: OFF file ends at line {}, expected {}", name, lineNo, expected);
      if (!words.empty()) return;
    }
  };

  const char* keywordForms = "the keyword [ST][C][N][4][n]OFF (OFF, COFF, NOFF, STOFF, 4OFF, nOFF, ...) alone on its line";
  nextData(keywordForms);
  const std::optional<OffVariant> variant = words.size() == 1 ? parseOffKeyword(words[0]) : std::nullopt;
  EXO_THROW_UNLESS(variant.has_value(), "{}: expected {}, got {}", where(), keywordForms, quotedText(raw));
  unsigned long long dimensions = 3;
  if (variant->dimension) {
    nextData("the nOFF dimension line");
    const auto d = words.size() == 1 ? parseOffInteger(words[0]) : std::nullopt;
    EXO_THROW_UNLESS(d.has_value() && *d >= 1 && *d <= 3,
                     "{}: expected the nOFF dimension 1, 2 or 3 alone on its line, got {}", where(), quotedText(raw));
    dimensions = *d;
  }
  nextData("the counts line 'vertices faces edges'");
  std::array<unsigned long long, 3> counts{};
  bool countsOk = words.size() == 3;
  for (std::size_t k = 0; countsOk && k < 3; ++k) {
    const auto c = parseOffInteger(words[k]);
    countsOk = c.has_value();
    if (countsOk) counts[k] = *c;
  }
  EXO_THROW_UNLESS(countsOk, "{}: expected the counts 'vertices faces edges' (three integers from 0 to {}), got {}",
                   where(), std::numeric_limits<unsigned long long>::max(), quotedText(raw));
  checkCount("vertices", counts[0]);
  checkCount("faces", counts[1]);
  EXO_THROW_UNLESS(counts[0] > 0 && counts[1] > 0, "{}: declares {} vertices and {} faces (expected at least one of "
                   "each)", where(), counts[0], counts[1]);

  // Body lines: assimp reads one line per vertex and face, skipping empty lines only.
  const auto nextBody = [&](const std::string& what) {
    do EXO_THROW_UNLESS(next(), "{}: OFF file ends at line {}, before {}", name, lineNo, what);
    while (raw.empty());
    EXO_THROW_UNLESS(raw.size() < 4096, "{} ({}): {} bytes long (assimp 5.2 reads at most 4095 bytes a line)", where(),
                     what, raw.size());
    EXO_THROW_UNLESS(!words.empty(), "{} ({}): expected numbers, got {} (assimp 5.2 reads a comment or white-space "
                     "line here as data)", where(), what, quotedText(raw));
  };
  const std::size_t perVertex = dimensions + (variant->homogeneous ? 1 : 0) + (variant->normals ? 3 : 0) +
                                (variant->colors ? 4 : 0) + (variant->texCoords ? 2 : 0);
  const std::string vertexForm = fmt::format(
      "{}{}{}{}{}", dimensions == 1 ? "x" : dimensions == 2 ? "x y" : "x y z", variant->homogeneous ? " w" : "",
      variant->normals ? " nx ny nz" : "", variant->colors ? " r g b a" : "", variant->texCoords ? " s t" : "");
  bool firstBodyLine = true;
  for (unsigned long long v = 0; v < counts[0]; ++v) {
    const std::string what = fmt::format("vertex {} of {}", v, counts[0]);
    if (firstBodyLine) {  // before the first vertex assimp still skips blank and comment lines
      nextData(what);
      firstBodyLine = false;
      EXO_THROW_UNLESS(raw.size() < 4096, "{} ({}): {} bytes long (assimp 5.2 reads at most 4095 bytes a line)",
                       where(), what, raw.size());
    } else {
      nextBody(what);
    }
    bool ok = words.size() == perVertex;
    for (std::size_t k = 0; ok && k < perVertex; ++k) ok = parseOffNumber(words[k]).has_value();
    EXO_THROW_UNLESS(ok, "{} ({}): expected the {} numbers '{}', got {}", where(), what, perVertex, vertexForm,
                     quotedText(raw));
    if (variant->homogeneous)
      EXO_THROW_UNLESS(*parseOffNumber(words[dimensions]) != 0, "{} ({}): homogeneous coordinate w is 0", where(), what);
  }
  for (unsigned long long f = 0; f < counts[1]; ++f) {
    const std::string what = fmt::format("face {} of {}", f, counts[1]);
    nextBody(what);
    const auto n = parseOffInteger(words[0]);
    EXO_THROW_UNLESS(n.has_value() && *n >= 1 && *n <= 9, "{} ({}): expected a vertex count from 1 to 9 (assimp 5.2 "
                     "drops larger faces), got {}", where(), what, quotedText(words[0]));
    bool ok = words.size() >= 1 + *n && words.size() <= 1 + *n + 4;
    for (std::size_t k = 1; ok && k <= *n; ++k) {
      const auto i = parseOffInteger(words[k]);
      ok = i.has_value() && *i < counts[0];
    }
    for (std::size_t k = 1 + *n; ok && k < words.size(); ++k) ok = parseOffNumber(words[k]).has_value();
    EXO_THROW_UNLESS(ok, "{} ({}): expected {} vertex indices from 0 to {} and at most 4 colour values, got {}",
                     where(), what, *n, counts[0] - 1, quotedText(raw));
  }
  while (next())
    EXO_THROW_UNLESS(words.empty(), "{}: expected only blank or comment lines after the {} faces, got {}", where(),
                     counts[1], quotedText(raw));
}

/// Counts declared in PLY and OFF headers make assimp allocate before it reads the body, so a
/// few-byte file can ask for gigabytes: check them against the limits and the file size first.
/// Every declared element needs at least one byte of the body.
void precheckDeclaredCounts(const fs::path& path, std::uintmax_t size, std::size_t maxTriangles,
                            const Assimp::Importer& importer) {
  std::ifstream in(path, std::ios::binary);
  EXO_THROW_UNLESS(in.good(), "{}: cannot open", path.string());
  std::string head(65536, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::string name = path.string();
  const std::size_t maxVertices = 3 * maxTriangles;
  const auto check = [&](const char* what, unsigned long long count, std::size_t limit) {
    EXO_THROW_UNLESS(count <= limit, "{}: header declares {} {}, more than the limit {}", name,
                     count, what, limit);
    EXO_THROW_UNLESS(count <= size, "{}: header declares {} {} but the file has only {} bytes",
                     name, count, what, size);
  };
  std::istringstream lines(head);
  std::string first;
  lines >> first;
  if (first.rfind("ply", 0) == 0 || lowerExtension(path) == ".ply") {  // assimp takes "ply-" for PLY too
    const PlyHeader h = parsePlyHeader(name, head, head.size() == size);
    for (const PlyElement& e : h.elements) {
      if (e.name == "vertex") check("vertices", e.count, maxVertices);
      else if (e.name == "face") check("faces", e.count, maxTriangles);
      else check((quotedText(e.name) + " elements").c_str(), e.count, size);
    }
    precheckPlyBody(path, h.bodyStart, h.format, h.elements);
  } else if (lowerExtension(path) == ".off" ||
             (parseOffKeyword(first).has_value() && !importer.IsExtensionSupported(lowerExtension(path)))) {
    // assimp picks its OFF reader by the extension, or by the content when no reader claims the
    // extension: check the whole file (size <= maxFileBytes) by the OFF grammar.
    std::string text = head;
    if (head.size() < size) {
      in.clear();
      in.seekg(0);
      text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    precheckOff(name, text, [&](const char* what, unsigned long long count) {
      check(what, count, what == std::string_view("faces") ? maxTriangles : maxVertices);
    });
  }
}

}  // namespace

Matrix3 zUpToYUp() {
  Matrix3 R;
  R << 1, 0, 0,  //
      0, 0, 1,   //
      0, -1, 0;
  return R;
}

void validate(const MeshImportParams& p) {
  EXO_THROW_UNLESS(std::isfinite(p.scale) && p.scale > 0, "mesh import scale must be > 0, got {}",
                   p.scale);
  EXO_THROW_UNLESS((p.R_MF.transpose() * p.R_MF - Matrix3::Identity()).norm() < 1e-9 &&
                       p.R_MF.determinant() > 0,
                   "mesh import R_MF must be a proper rotation (orthonormal, det +1)");
  EXO_THROW_UNLESS(p.maxTriangles > 0, "mesh import maxTriangles must be > 0");
}

ImportedMesh loadMesh(const fs::path& path, const MeshImportParams& params) {
  validate(params);
  const std::string name = path.string();
  std::error_code ec;
  EXO_THROW_UNLESS(fs::is_regular_file(path, ec), "{}: no such mesh file", name);
  const std::uintmax_t size = fs::file_size(path, ec);
  EXO_THROW_UNLESS(!ec, "{}: cannot read the file size: {}", name, ec.message());
  EXO_THROW_UNLESS(size > 0, "{}: empty file", name);
  EXO_THROW_UNLESS(size <= params.maxFileBytes, "{}: file is {} bytes, more than the limit {}",
                   name, size, params.maxFileBytes);
  if (lowerExtension(path) == ".stl") precheckBinaryStl(path, size, params.maxTriangles);
  Assimp::Importer importer;
  precheckDeclaredCounts(path, size, params.maxTriangles, importer);

  // Triangulate polygons; keep positions only (no welding here: validation welds by position).
  const aiScene* scene = importer.ReadFile(
      path.string(), aiProcess_Triangulate);
  EXO_THROW_UNLESS(scene != nullptr, "{}: cannot read as a mesh: {}", name,
                   oneLine(importer.GetErrorString()));
  EXO_THROW_UNLESS(!(scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) && scene->mRootNode,
                   "{}: incomplete scene (no geometry read)", name);

  // Count first so a hostile file cannot make us allocate past the limit.
  std::size_t faces = 0, verts = 0;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    faces += scene->mMeshes[i]->mNumFaces;
    verts += scene->mMeshes[i]->mNumVertices;
  }
  const std::size_t maxVertices = 3 * params.maxTriangles;
  EXO_THROW_UNLESS(faces <= params.maxTriangles, "{}: {} faces, more than the limit {}", name,
                   faces, params.maxTriangles);
  EXO_THROW_UNLESS(verts <= maxVertices, "{}: {} vertices, more than the limit {}", name, verts,
                   maxVertices);

  ImportedMesh out;
  out.numSourceMeshes = scene->mNumMeshes;
  const Matrix3 A = params.scale * params.R_MF;
  // Meshes are instanced by nodes; walk the node tree accumulating transforms.
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node,
                                                                    const aiMatrix4x4& parent) {
    const aiMatrix4x4 X = parent * node->mTransformation;
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = X[r][c];
    const bool mirrored = T.topLeftCorner<3, 3>().determinant() < 0;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
      // A mesh instanced by many nodes is copied once per instance: bound the copies too.
      EXO_THROW_UNLESS(out.mesh.triangles.size() + m->mNumFaces <= params.maxTriangles &&
                           out.mesh.vertices.size() + m->mNumVertices <= maxVertices,
                       "{}: more than {} triangles or {} vertices after instancing", name,
                       params.maxTriangles, maxVertices);
      const auto base = static_cast<std::uint32_t>(out.mesh.vertices.size());
      out.mesh.vertices.reserve(out.mesh.vertices.size() + m->mNumVertices);
      for (unsigned v = 0; v < m->mNumVertices; ++v) {
        const auto& p = m->mVertices[v];
        const Vector3 pf = T.topLeftCorner<3, 3>() * Vector3(p.x, p.y, p.z) + T.topRightCorner<3, 1>();
        out.mesh.vertices.push_back(A * pf);
      }
      for (unsigned f = 0; f < m->mNumFaces; ++f) {
        const aiFace& face = m->mFaces[f];
        if (face.mNumIndices != 3) {
          ++out.ignoredPrimitives;
          continue;
        }
        for (unsigned j = 0; j < 3; ++j)
          EXO_THROW_UNLESS(face.mIndices[j] < m->mNumVertices,
                           "{}: face {} of mesh {} indexes vertex {} of {}", name, f,
                           node->mMeshes[k], face.mIndices[j], m->mNumVertices);
        std::array<std::uint32_t, 3> t{base + face.mIndices[0], base + face.mIndices[1],
                                       base + face.mIndices[2]};
        if (mirrored) std::swap(t[1], t[2]);  // a mirroring transform reverses the winding
        out.mesh.triangles.push_back(t);
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], X);
  };
  visit(scene->mRootNode, aiMatrix4x4());
  EXO_THROW_UNLESS(!out.mesh.triangles.empty(), "{}: contains no triangles ({} meshes, {} point or "
                   "line primitives ignored)", name, out.numSourceMeshes, out.ignoredPrimitives);
  for (const Vector3& p : out.mesh.vertices)
    EXO_THROW_UNLESS(p.allFinite(), "{}: non-finite vertex coordinate", name);
  return out;
}

std::string encodeBinaryStl(const TriangleMesh& mesh, std::string_view header) {
  EXO_THROW_UNLESS(mesh.triangles.size() < (1ull << 32), "too many triangles for STL");
  std::string out(84 + 50 * mesh.triangles.size(), '\0');
  std::memcpy(out.data(), header.data(), std::min<std::size_t>(header.size(), 80));
  const auto n = static_cast<std::uint32_t>(mesh.triangles.size());
  std::memcpy(out.data() + 80, &n, 4);  // little-endian hosts only (x86-64, arm64)
  char* w = out.data() + 84;
  const auto put = [&](const Vector3& v) {
    const float f[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()),
                        static_cast<float>(v.z())};
    std::memcpy(w, f, 12);
    w += 12;
  };
  for (const auto& t : mesh.triangles) {
    const Vector3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const Vector3 n3 = (b - a).cross(c - a);
    put(n3.norm() > 0 ? Vector3(n3.normalized()) : Vector3::Zero());
    put(a);
    put(b);
    put(c);
    w += 2;  // attribute byte count
  }
  return out;
}

void writeBinaryStl(const fs::path& path, const TriangleMesh& mesh, std::string_view header) {
  writeFileAtomically(path, encodeBinaryStl(mesh, header));
}

}  // namespace exo::meshes
