#pragma once
/// Strict YAML 1.2 checks in front of yaml-cpp 0.7 (issue 17). yaml-cpp accepts documents the
/// YAML 1.2 specification makes invalid and then reads them with values the author did not
/// write; every such leniency that reaches a loader is closed here with a one-line error
/// `FILE:LINE:COL: ...` at the offending construct (for a repeat, at the repeat):
///   - duplicate map keys (yaml-cpp keeps both; node[key] silently takes the first),
///   - a second document (YAML::Load silently drops it; also `- a` followed by `b: c`),
///   - a bare line without ':' at the end of a map (`y` after `x: 1` becomes `y: null`),
///   - empty entries in flow lists (`[1,,2]` becomes [1, null, 2]),
///   - C0/C1 control characters, DEL, U+FFFE/U+FFFF (silently dropped) and a BOM inside the text,
///   - aliases of the node that contains them (yaml-cpp builds a cycle: endless recursion),
///   - documents past the bounds below: more text than kMaxYamlBytes, collections nested deeper
///     than kMaxYamlDepth, and, with every alias expanded into what it names (a "billion laughs"
///     document grows exponentially), more than kMaxYamlNodes nodes, kMaxYamlBytes bytes of
///     values or kMaxYamlDepth levels; they are counted on libyaml's events, before any tree is
///     built, so such a document is refused in milliseconds and little memory (100 000 nested
///     '[' once took 14 GB and over a minute here: every level copied its parent's key path),
///   - explicit tags (`!!int 1.5` reads 1.5; undefined handles `!e!x` are accepted),
///   - a comment without whitespace before '#' after a quoted value, a flow end, a comma or a
///     block scalar indicator (`"x"#c`, `[1]#c`, `|#c`),
///   - continuation lines of flow collections and multi-line quoted values not indented past
///     their key or dash (`a: [1,\n2]`, `a: "x\ny"`),
///   - and any other syntax error the YAML 1.2 grammar gives but yaml-cpp does not: the text is
///     parsed a second time by libyaml (Debian libyaml-dev), and when both accept, their trees
///     must agree node by node (a differential check; a disagreement is an error, never a guess).
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace exo {

/// The bounds of a YAML text (the shipped configuration files have at most 4 kB, a few hundred
/// nodes and 6 levels). Bytes: the text, and its values' bytes with the aliases expanded.
inline constexpr std::size_t kMaxYamlBytes = std::size_t{4} << 20;  // 4 MiB
/// Lists and maps inside each other (the top-level map is level 1), aliases expanded.
inline constexpr std::size_t kMaxYamlDepth = 64;
/// Nodes (scalars, lists, maps; each alias counts the nodes it names).
inline constexpr std::size_t kMaxYamlNodes = 100000;

/// Reads a YAML file for loadYamlStrictly: at most kMaxYamlBytes + 1 bytes (a longer file is
/// refused there, without reading the rest). Throws exo::Error naming the file if it cannot be read.
std::string readYamlFile(const std::filesystem::path& path);

/// Throws exo::Error (one line, "SOURCE:LINE:COL: ...") if `text` is not a strict single YAML 1.2
/// document; otherwise returns the document as yaml-cpp reads it (a Null node for an empty text).
YAML::Node loadYamlStrictly(const std::string& text, const std::string& source);

/// The checks without yaml-cpp: libyaml's reading of the text as a tree, or the first error.
/// Used by the loader fuzzers' differential mode (tests/fuzz/).
struct LibyamlVerdict {
  bool ok{false};
  std::string error;  ///< "SOURCE:LINE:COL: ..." when !ok
};
LibyamlVerdict checkWithLibyaml(const std::string& text, const std::string& source);

}  // namespace exo
