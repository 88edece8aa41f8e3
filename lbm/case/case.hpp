/// \brief The case: a TOML file in SI units, merged over the embedded default case
/// (cases/default.toml), with `--set section.key=value` overrides on top.
///
/// Every key of a case must be one of the schema's (case_schema()): an unknown key is refused with
/// the nearest known one, a wrong type or an out-of-range value with the accepted range. Each
/// error names the file, line and column, the key and the value (lbm::CaseError). The resolved
/// case (every key, with where its value came from) is written back by resolved_toml().
/// This module only reads and checks input; what a value means is the scene's business.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lbm/core/error.hpp"

namespace lbm {

/// Bad input: the message names file:line:column, the key, the value and what would be accepted.
class CaseError : public Error {
 public:
  using Error::Error;
};

enum class KeyKind { kReal, kInteger, kString, kBool, kRealOrAuto };

/// One key of the schema: type, accepted range or choices, unit and meaning.
struct KeySpec {
  const char* key;  ///< "section.name"
  KeyKind kind;
  double min = 0, max = 0;                ///< accepted range (numbers)
  bool min_open = false;                  ///< min itself is refused
  std::vector<const char*> choices = {};  ///< accepted strings (empty: any)
  const char* unit = "";
  const char* help = "";
};

const std::vector<KeySpec>& case_schema();

/// The embedded default case (identical to cases/default.toml).
const char* default_case_text();

/// Where a value came from: "file:line:column", "--set" or the default case.
struct Origin {
  std::string where;
  std::string raw;  ///< the value as written
};

class Case {
 public:
  /// Loads the default case, then `file` (if any), then each `--set key=value`; validates all.
  static Case load(const std::optional<std::string>& file, const std::vector<std::string>& sets = {});
  /// The same with the case file's text given: `source` names it in the messages (the case
  /// parser's fuzz target, tests/fuzz/, feeds it arbitrary bytes).
  static Case from_text(const std::string& text, const std::string& source, const std::vector<std::string>& sets = {});

  double real(const std::string& key) const;
  long integer(const std::string& key) const;
  const std::string& text(const std::string& key) const;
  bool flag(const std::string& key) const;
  /// kRealOrAuto keys: nullopt for "auto".
  std::optional<double> real_or_auto(const std::string& key) const;

  /// "file:line:column: key = value" for messages about a value's consistency with others.
  std::string locate(const std::string& key) const;
  /// Throws CaseError: "<where>: key = value: <why>; accepted: <accepted>".
  [[noreturn]] void refuse(const std::string& key, const std::string& why, const std::string& accepted) const;

  /// The resolved case as TOML: every key with its value, commented with its unit and origin;
  /// `derived` (lattice values) is appended as a [derived] table.
  std::string resolved_toml(const std::vector<std::pair<std::string, std::string>>& derived = {}) const;

  const std::string& source() const { return source_; }

 private:
  struct Value {
    KeyKind kind;
    double number = 0;
    std::string text;
    bool flag = false;
    bool is_auto = false;
    Origin origin;
  };
  const Value& at(const std::string& key) const;
  /// The default case, then the file's text (when given; `file` names it), then the --set's.
  static Case parse_all(const std::string* file_text, const std::string& file, const std::vector<std::string>& sets);
  std::map<std::string, Value> values_;
  std::string source_ = "(default case)";
};

/// Levenshtein distance (for "did you mean").
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace lbm
