#include "core/yaml_strict.h"

#include <yaml.h>  // libyaml

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string_view>

#include "core/error.h"
#include "core/yaml_reader.h"

namespace exo {

namespace {

/// One line: control characters (from the text or an escape) are shown as \xNN.
std::string oneLine(const std::string& s) {
  std::string m;
  for (char c : s) m += static_cast<unsigned char>(c) < 0x20 ? fmt::format("\\x{:02x}", c) : std::string(1, c);
  return m;
}

struct Pos {
  std::size_t line{0}, column{0};  // 0-based, columns in characters (as libyaml counts them)
};

[[noreturn]] void failAt(const std::string& source, Pos p, const std::string& key, const std::string& msg) {
  std::string s = fmt::format("{}:{}:{}: ", source, p.line + 1, p.column + 1);
  if (!key.empty()) s += fmt::format("key '{}': ", key);
  throw Error(oneLine(s + msg));
}

Pos pos(const yaml_mark_t& m) { return {m.line, m.column}; }

/// Decodes one UTF-8 code point at i (the text was checked to be UTF-8); returns its length.
std::size_t decode(const std::string& t, std::size_t i, char32_t& cp) {
  const auto c = static_cast<unsigned char>(t[i]);
  if (c < 0x80) { cp = c; return 1; }
  const std::size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : 2;
  cp = c & (n == 2 ? 0x1F : n == 3 ? 0x0F : 0x07);
  for (std::size_t k = 1; k < n; ++k) cp = (cp << 6) | (static_cast<unsigned char>(t[i + k]) & 0x3F);
  return n;
}

/// Text level: UTF-8, c-printable (YAML 1.2 production [1]) and no BOM after the start. Returns
/// the byte offset of every character (libyaml's marks count characters), plus the end.
std::vector<std::size_t> checkCharacters(const std::string& text, const std::string& source) {
  if (text.size() > kMaxYamlBytes) {  // at the first byte past the bound
    Pos p;
    for (std::size_t i = 0; i < kMaxYamlBytes; ++i)
      if (text[i] == '\n') p = {p.line + 1, 0};
      else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) ++p.column;
    failAt(source, p, "", fmt::format("the text is longer than {} bytes (4 MiB), the most a YAML configuration "
                                      "file may hold", kMaxYamlBytes));
  }
  std::vector<std::size_t> offsets;
  offsets.reserve(text.size() + 1);
  Pos p;
  if (const std::size_t bad = findInvalidUtf8(text); bad != std::string::npos) {
    for (std::size_t i = 0; i < bad; ++i)
      if (text[i] == '\n') p = {p.line + 1, 0};
      else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) ++p.column;
    failAt(source, p, "", fmt::format("not valid UTF-8 (byte {} of the text)", bad + 1));
  }
  for (std::size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const std::size_t n = decode(text, i, cp);
    const bool printable = cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0x7E) || cp == 0x85 ||
                           (cp >= 0xA0 && cp <= 0xD7FF) || (cp >= 0xE000 && cp <= 0xFFFD) || cp >= 0x10000;
    if (!printable)
      failAt(source, p, "", fmt::format("character U+{:04X} is not allowed in YAML (control characters "
                                        "must be written as escapes in double quotes)", static_cast<unsigned>(cp)));
    if (cp == 0xFEFF && i != 0)
      failAt(source, p, "", "a byte order mark (U+FEFF) is allowed only at the start of the file");
    offsets.push_back(i);
    if (cp == '\n') p = {p.line + 1, 0};
    else ++p.column;
    i += n;
  }
  offsets.push_back(text.size());
  return offsets;
}

/// The byte offset of character `index` (libyaml's marks count characters; the text is UTF-8).
std::size_t byteOf(const std::string& text, std::size_t index) {
  std::size_t i = 0;
  for (char32_t cp = 0; index > 0 && i < text.size(); --index) i += decode(text, i, cp);
  return i;
}

struct LibyamlParser {
  yaml_parser_t p;
  const std::string& text;
  explicit LibyamlParser(const std::string& t) : text(t) {
    yaml_parser_initialize(&p);
    yaml_parser_set_input_string(&p, reinterpret_cast<const unsigned char*>(text.data()), text.size());
  }
  ~LibyamlParser() { yaml_parser_delete(&p); }
  LibyamlParser(const LibyamlParser&) = delete;
  LibyamlParser& operator=(const LibyamlParser&) = delete;

  /// An error is where the offending character is: libyaml's problem mark (a tab, a character
  /// that starts no token, the token the parser did not expect). Where the problem is something
  /// missing (a simple key without ':', a quote never closed: the mark is where libyaml gave up,
  /// often the next line or the end of the text), it is at the construct that lacks it (the
  /// context mark). The other mark, if it differs, is named in the message.
  [[noreturn]] void fail(const std::string& source) const {
    const std::string problem = p.problem ? p.problem : "syntax error";
    if (p.error == YAML_READER_ERROR)
      throw Error(oneLine(fmt::format("{}: YAML syntax error: {} (byte {})", source, problem, p.problem_offset + 1)));
    const bool missing = problem == "could not find expected ':'" || problem == "found unexpected end of stream";
    const bool atContext = p.error == YAML_SCANNER_ERROR && p.context != nullptr && missing;
    const Pos at = pos(atContext ? p.context_mark : p.problem_mark);
    std::string msg = fmt::format("YAML syntax error: {}", problem);
    if (p.context) {
      const Pos c = pos(p.context_mark), q = pos(p.problem_mark);
      const bool same = c.line == q.line && c.column == q.column;
      msg += atContext || same ? fmt::format(" ({})", p.context)
                               : fmt::format(" ({} that starts at line {} column {})", p.context, c.line + 1, c.column + 1);
    }
    const std::size_t b = byteOf(text, p.problem_mark.index);
    if (problem.find("tab character") != std::string::npos || (b < text.size() && text[b] == '\t'))
      msg += "; YAML indents with spaces, never tabs";
    failAt(source, at, "", msg);
  }
};

std::string shortTag(const std::string& tag) {
  const std::string core = "tag:yaml.org,2002:";
  return tag.rfind(core, 0) == 0 ? "!!" + tag.substr(core.size()) : tag;
}

/// Token level: the rules libyaml (a YAML 1.1 parser) does not enforce.
void checkTokens(const std::string& text, const std::vector<std::size_t>& offsets, const std::string& source) {
  LibyamlParser parser(text);
  std::vector<long> blocks;  // columns of the open block collections
  int flow = 0;
  long flowBlock = -1;       // the block column a flow collection lives in
  std::size_t prevEndLine = 0;
  bool first = true;
  auto byteAt = [&](const yaml_mark_t& m) { return offsets[std::min(m.index, offsets.size() - 1)]; };
  for (;;) {
    yaml_token_t t;
    if (!yaml_parser_scan(&parser.p, &t)) parser.fail(source);
    struct Guard { yaml_token_t* t; ~Guard() { yaml_token_delete(t); } } guard{&t};
    const yaml_token_type_t type = t.type;
    if (type == YAML_STREAM_END_TOKEN) return;
    const long block = blocks.empty() ? -1 : blocks.back();
    if (type == YAML_BLOCK_SEQUENCE_START_TOKEN || type == YAML_BLOCK_MAPPING_START_TOKEN)
      blocks.push_back(static_cast<long>(t.start_mark.column));
    if (type == YAML_BLOCK_END_TOKEN && !blocks.empty()) blocks.pop_back();
    const std::size_t b0 = byteAt(t.start_mark), b1 = byteAt(t.end_mark);
    // A comment starts only after whitespace (YAML 1.2 [77] s-b-comment).
    if (b1 > b0 && b1 < text.size() && text[b1] == '#')
      failAt(source, pos(t.end_mark), "", "a comment needs whitespace before '#'");
    const bool firstOnLine = first || t.start_mark.line > prevEndLine;
    if ((type == YAML_FLOW_SEQUENCE_START_TOKEN || type == YAML_FLOW_MAPPING_START_TOKEN) && flow++ == 0)
      flowBlock = block;
    const bool inFlow = flow > 0;
    if (type == YAML_FLOW_SEQUENCE_END_TOKEN || type == YAML_FLOW_MAPPING_END_TOKEN) --flow;
    const long indent = inFlow ? flowBlock : block;
    if (inFlow && firstOnLine && indent >= 0 && static_cast<long>(t.start_mark.column) <= indent)
      failAt(source, pos(t.start_mark), "",
             fmt::format("a continuation line of a [ ] or {{ }} collection must be indented past column {}", indent + 1));
    if (type == YAML_SCALAR_TOKEN) {
      const auto style = t.data.scalar.style;
      if (style == YAML_LITERAL_SCALAR_STYLE || style == YAML_FOLDED_SCALAR_STYLE) {
        std::size_t i = b0 + 1;
        while (i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '+' || text[i] == '-')) ++i;
        if (i < text.size() && text[i] == '#')
          failAt(source, {t.start_mark.line, t.start_mark.column + (i - b0)}, "",
                 "a comment needs whitespace before '#' (after a block scalar indicator)");
      } else if (indent >= 0) {
        // Continuation lines of a multi-line value are indented past their key or dash
        // (YAML 1.2 [69] s-flow-line-prefix(n), n = the block's indentation + 1).
        std::size_t line = t.start_mark.line;
        for (std::size_t i = b0; i < b1; ++i) {
          if (text[i] != '\n') continue;
          ++line;
          std::size_t k = i + 1, spaces = 0;
          while (k < b1 && text[k] == ' ') ++k, ++spaces;
          const bool blank = k >= b1 || text[k] == '\n' || text[k] == '\r' || text[k] == '\t';
          if (!blank && static_cast<long>(spaces) <= indent)
            failAt(source, {line, spaces}, "",
                   fmt::format("a continuation line of a multi-line value must be indented past column {}", indent + 1));
        }
      }
    }
    prevEndLine = t.end_mark.line;
    first = false;
  }
}

/// libyaml's reading of a node, for the checks on the composed tree and the differential check.
struct LNode {
  enum Kind { kNull, kScalar, kSequence, kMap } kind{kNull};
  std::string value;
  std::vector<std::shared_ptr<LNode>> items;  // sequence: entries; map: key, value, key, value...
  Pos at;
  // What an alias of this node expands to: nodes, bytes of values, levels of collections.
  std::size_t nodes{1}, bytes{0}, depth{0};
};
using LNodePtr = std::shared_ptr<LNode>;

bool isPlainNull(const std::string& v) { return v.empty() || v == "~" || v == "null" || v == "Null" || v == "NULL"; }

/// A key's name in a path; a long one is cut (the paths of 64 levels of long keys stay small).
std::string pathName(const std::string& key) {
  return key.size() <= 64 ? key : key.substr(0, 61) + "...";
}

/// Events to a tree: one document, no duplicate keys, aliases defined before and outside, the
/// bounds of yaml_strict.h (counted as the events arrive, aliases expanded), no explicit tags.
LNodePtr compose(const std::string& text, const std::string& source) {
  LibyamlParser parser(text);
  struct Frame {
    LNodePtr node;
    std::string path;
    std::string anchor;
    std::map<std::string, Pos> keys;  // map: scalar keys seen
  };
  std::vector<Frame> stack;
  std::map<std::string, LNodePtr> anchors;
  std::set<std::string> open;  // anchors of collections not yet ended
  std::size_t nodes = 0, bytes = 0;  // the document so far, aliases expanded
  int documents = 0;
  LNodePtr root;
  auto childPath = [&]() -> std::string {
    if (stack.empty()) return "";
    const Frame& f = stack.back();
    if (f.node->kind == LNode::kSequence) return fmt::format("{}[{}]", f.path, f.node->items.size());
    const auto& it = f.node->items;
    if (it.size() % 2 == 1) {  // a value: its key's name
      const LNode& k = *it.back();
      const std::string name = k.kind == LNode::kScalar ? pathName(k.value) : "?";
      return f.path.empty() ? name : f.path + "." + name;
    }
    return f.path;  // a key: named by its map
  };
  // Adds a finished node to its parent (checks duplicate keys) or makes it the root.
  auto attach = [&](const LNodePtr& n, Pos at) {
    if (stack.empty()) { root = n; return; }
    Frame& f = stack.back();
    if (f.node->kind == LNode::kMap && f.node->items.size() % 2 == 0 && n->kind == LNode::kScalar) {
      const std::string key = f.path.empty() ? pathName(n->value) : f.path + "." + pathName(n->value);
      auto [it, inserted] = f.keys.emplace(n->value, at);
      if (!inserted)
        failAt(source, at, key, fmt::format("duplicate key (first at line {} column {}); YAML 1.2 keys are unique",
                                            it->second.line + 1, it->second.column + 1));
    }
    f.node->items.push_back(n);
    f.node->nodes += n->nodes;
    f.node->bytes += n->bytes;
    f.node->depth = std::max(f.node->depth, n->depth + 1);
  };
  auto checkTag = [&](const yaml_char_t* tag, const yaml_mark_t& m) {
    if (tag)
      failAt(source, pos(m), childPath(),
             fmt::format("explicit tag '{}' is not supported (write the plain value)",
                         shortTag(reinterpret_cast<const char*>(tag))));
  };
  // Node n joins the document at m with its nodes, bytes of values and levels (an alias: what it
  // names; `alias` is its name for the message).
  auto count = [&](const LNode& n, const yaml_mark_t& m, const std::string& alias) {
    auto what = [&] {
      return alias.empty() ? std::string("the document has") : fmt::format("alias '*{}' expands the document to", alias);
    };
    if (stack.size() + n.depth > kMaxYamlDepth) {
      std::string key = childPath();  // 64 levels of "[0]": its ends say enough
      if (key.size() > 80) key = key.substr(0, 38) + "..." + key.substr(key.size() - 38);
      failAt(source, pos(m), key,
             fmt::format("{} lists and maps nested deeper than {} levels, the most a YAML configuration file may "
                         "have", what(), kMaxYamlDepth));
    }
    nodes += n.nodes;
    if (nodes > kMaxYamlNodes)
      failAt(source, pos(m), childPath(),
             fmt::format("{} more than {} nodes, the most a YAML configuration file may have", what(), kMaxYamlNodes));
    bytes += n.bytes;
    if (bytes > kMaxYamlBytes)
      failAt(source, pos(m), childPath(),
             fmt::format("{} more than {} bytes of values (4 MiB), the most a YAML configuration file may have",
                         what(), kMaxYamlBytes));
  };
  for (;;) {
    yaml_event_t e;
    if (!yaml_parser_parse(&parser.p, &e)) parser.fail(source);
    struct Guard { yaml_event_t* e; ~Guard() { yaml_event_delete(e); } } guard{&e};
    switch (e.type) {
      case YAML_STREAM_END_EVENT:
        return root;
      case YAML_DOCUMENT_START_EVENT:
        if (++documents > 1)
          failAt(source, pos(e.start_mark), "", "a second YAML document; a file holds one document (remove '---' or '...')");
        break;
      case YAML_ALIAS_EVENT: {
        const std::string name = reinterpret_cast<const char*>(e.data.alias.anchor);
        if (open.count(name))
          failAt(source, pos(e.start_mark), childPath(), fmt::format("alias '*{}' inside the node it names (a cycle)", name));
        auto it = anchors.find(name);
        if (it == anchors.end())
          failAt(source, pos(e.start_mark), childPath(), fmt::format("alias '*{}' has no anchor '&{}' before it", name, name));
        count(*it->second, e.start_mark, name);
        attach(it->second, pos(e.start_mark));
        break;
      }
      case YAML_SCALAR_EVENT: {
        checkTag(e.data.scalar.tag, e.start_mark);
        auto n = std::make_shared<LNode>();
        n->value.assign(reinterpret_cast<const char*>(e.data.scalar.value), e.data.scalar.length);
        n->kind = e.data.scalar.style == YAML_PLAIN_SCALAR_STYLE && isPlainNull(n->value) ? LNode::kNull : LNode::kScalar;
        n->at = pos(e.start_mark);
        n->bytes = n->value.size();
        count(*n, e.start_mark, "");
        if (e.data.scalar.anchor) anchors[reinterpret_cast<const char*>(e.data.scalar.anchor)] = n;
        attach(n, n->at);
        break;
      }
      case YAML_SEQUENCE_START_EVENT:
      case YAML_MAPPING_START_EVENT: {
        const bool seq = e.type == YAML_SEQUENCE_START_EVENT;
        checkTag(seq ? e.data.sequence_start.tag : e.data.mapping_start.tag, e.start_mark);
        auto n = std::make_shared<LNode>();
        n->kind = seq ? LNode::kSequence : LNode::kMap;
        n->at = pos(e.start_mark);
        n->depth = 1;
        count(*n, e.start_mark, "");  // itself; attach() adds its entries' counts for an alias of it
        const yaml_char_t* a = seq ? e.data.sequence_start.anchor : e.data.mapping_start.anchor;
        Frame f{n, childPath(), a ? reinterpret_cast<const char*>(a) : "", {}};
        if (!f.anchor.empty()) { anchors[f.anchor] = n; open.insert(f.anchor); }
        stack.push_back(std::move(f));
        break;
      }
      case YAML_SEQUENCE_END_EVENT:
      case YAML_MAPPING_END_EVENT: {
        Frame f = std::move(stack.back());
        stack.pop_back();
        if (!f.anchor.empty()) open.erase(f.anchor);
        attach(f.node, f.node->at);
        break;
      }
      default:
        break;
    }
  }
}

std::string describe(const LNode& n) {
  switch (n.kind) {
    case LNode::kNull: return "nothing";
    case LNode::kScalar: return "'" + n.value + "'";
    case LNode::kSequence: return fmt::format("a list of {}", n.items.size());
    default: return fmt::format("a map of {}", n.items.size() / 2);
  }
}

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return fmt::format("a list of {}", n.size());
  return fmt::format("a map of {}", n.size());
}

/// The differential check: yaml-cpp's tree equals libyaml's, node by node.
void compareTrees(const LNode& l, const YAML::Node& y, const std::string& source, const std::string& path,
                  std::size_t depth) {
  const bool same = (l.kind == LNode::kNull && (!y.IsDefined() || y.IsNull())) ||
                    (l.kind == LNode::kScalar && y.IsScalar() && y.Scalar() == l.value) ||
                    (l.kind == LNode::kSequence && y.IsSequence() && y.size() == l.items.size()) ||
                    (l.kind == LNode::kMap && y.IsMap() && y.size() * 2 == l.items.size());
  if (!same)
    failAt(source, l.at, path, fmt::format("yaml-cpp and the YAML 1.2 grammar read this node differently ({} vs {}); "
                                         "write it in plainer YAML", describe(y), describe(l)));
  EXO_DEMAND(depth <= kMaxYamlDepth, "compareTrees: depth {} past the bound compose() checked", depth);
  if (l.kind == LNode::kSequence) {
    for (std::size_t i = 0; i < l.items.size(); ++i)
      compareTrees(*l.items[i], y[i], source, fmt::format("{}[{}]", path, i), depth + 1);
  } else if (l.kind == LNode::kMap) {
    std::size_t i = 0;
    for (const auto& kv : y) {
      const LNode& key = *l.items[i];
      const std::string name = key.kind == LNode::kScalar ? key.value : "?";
      compareTrees(key, kv.first, source, path, depth + 1);
      compareTrees(*l.items[i + 1], kv.second, source, path.empty() ? name : path + "." + name, depth + 1);
      i += 2;
    }
  }
}

}  // namespace

std::string readYamlFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXO_THROW_UNLESS(in.good(), "{}: cannot open file: {}", path.string(), std::strerror(errno));
  std::string text;
  char chunk[65536];
  while (text.size() <= kMaxYamlBytes && in) {  // a longer text is refused at its byte kMaxYamlBytes + 1
    in.read(chunk, static_cast<std::streamsize>(std::min(sizeof chunk, kMaxYamlBytes + 1 - text.size())));
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
  }
  EXO_THROW_UNLESS(!in.bad(), "{}: read failed", path.string());
  return text;
}

LibyamlVerdict checkWithLibyaml(const std::string& text, const std::string& source) {
  try {
    const auto offsets = checkCharacters(text, source);
    compose(text, source);
    checkTokens(text, offsets, source);
    return {true, ""};
  } catch (const Error& e) {
    return {false, e.what()};
  }
}

YAML::Node loadYamlStrictly(const std::string& text, const std::string& source) {
  const auto offsets = checkCharacters(text, source);
  const LNodePtr tree = compose(text, source);
  checkTokens(text, offsets, source);
  // libyaml saw at most one document; yaml-cpp reads the first (YAML::LoadAll never returns on
  // some texts, e.g. ",\0\0pa", found by the fuzzers' differential mode; those are refused above).
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(oneLine(fmt::format("{}:{}:{}: YAML syntax error: {}", source, e.mark.line + 1, e.mark.column + 1, e.msg)));
  }
  if (tree) compareTrees(*tree, doc, source, "", 0);
  else if (doc.IsDefined() && !doc.IsNull())
    failAt(source, {}, "", "yaml-cpp read a document where the YAML 1.2 grammar reads none");
  return doc;
}

}  // namespace exo
