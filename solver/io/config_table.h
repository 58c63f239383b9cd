#pragma once
// Typed, checked access to a TOML config (toml++). Every key read is remembered with its line,
// so that a value rejected later (by the solver's validation) is reported at its line. When a
// section is finished, keys no getter asked for are errors ("unknown key", listing the keys the
// section allows), reported before missing required keys: a misspelt key explains both.

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "solver/types.h"

namespace hapfem::io {

/// Where each key of a config file was set: dotted key ("material.poisson_ratio",
/// "boundary.nodal_force[1].node") -> line.
class KeyLines {
 public:
  void Record(const std::string& key, int line) { lines_[key] = line; }
  /// Line of the key, or of its array ("a.b[2]" -> "a.b"), or 0 if never set.
  int LineOf(const std::string& key) const;

 private:
  std::map<std::string, int> lines_;
};

/// A parsed config document; owns the TOML tree that its sections point into.
class ConfigDocument {
 public:
  /// @throws InputError "source:line: <toml syntax error>".
  ConfigDocument(std::string_view text, std::string source);
  ~ConfigDocument();
  ConfigDocument(const ConfigDocument&) = delete;
  ConfigDocument& operator=(const ConfigDocument&) = delete;

  const std::string& source() const { return source_; }
  const toml::table& root() const { return root_; }
  KeyLines& key_lines() { return key_lines_; }
  const KeyLines& key_lines() const { return key_lines_; }

 private:
  std::string source_;
  toml::table root_;
  KeyLines key_lines_;
};

class ConfigSection {
 public:
  /// The document's top-level table.
  explicit ConfigSection(ConfigDocument* document);

  /// Optional values: nullopt when the key is absent; an error when present with the wrong type.
  std::optional<double> Real(std::string_view key);
  std::optional<long long> Integer(std::string_view key);
  std::optional<std::string> String(std::string_view key);
  std::optional<bool> Boolean(std::string_view key);
  /// An integer, or the one word allowed instead of it (e.g. "auto"): false when absent;
  /// true with *is_word set (and *value for an integer); an error for any other string or type.
  bool IntegerOrWord(std::string_view key, std::string_view word, long long* value, bool* is_word);
  std::optional<Vec3> Vector3(std::string_view key);
  std::optional<std::vector<long long>> IntegerList(std::string_view key);
  std::optional<std::vector<std::string>> StringList(std::string_view key);
  std::optional<ConfigSection> Section(std::string_view key);
  /// An array of tables ([[key]]); empty when absent.
  std::vector<ConfigSection> SectionList(std::string_view key);

  /// Required values. When absent, the error (naming the key and `meaning`, e.g. "kg/m^3") is
  /// raised by Finish(); until then the value is NaN / an empty section.
  double RequiredReal(std::string_view key, const std::string& meaning);
  long long RequiredInteger(std::string_view key, const std::string& meaning);
  Vec3 RequiredVector3(std::string_view key, const std::string& meaning);
  ConfigSection RequiredSection(std::string_view key, const std::string& meaning);
  /// False for the stand-in of a missing required section.
  bool present() const { return !placeholder_; }

  /// Errors on the first key of this section that no getter asked for, then on the first
  /// missing required key. Call after every getter of the section.
  void Finish() const;

  /// "source:line: <section.key>: message" (line of the key when it is set).
  [[noreturn]] void Fail(std::string_view key, const std::string& message) const;
  /// "source:line: <section.key> = <value>: must be <allowed>", as the solver's checks say it.
  [[noreturn]] void FailValue(std::string_view key, const std::string& value,
                              const std::string& allowed) const;
  /// Dotted path of a key in this section.
  std::string PathOf(std::string_view key) const;

 private:
  ConfigSection(ConfigDocument* document, const toml::table* table, std::string path,
                bool placeholder = false);
  const toml::node* Find(std::string_view key);  // marks the key as asked; null if absent
  [[noreturn]] void FailType(std::string_view key, const toml::node& node,
                             const std::string& expected) const;
  // Returns the value, or records the key as missing and returns `absent`.
  template <typename T>
  T OrMissing(std::optional<T> value, std::string_view key, const std::string& meaning, T absent);

  ConfigDocument* document_;
  const toml::table* table_;
  std::string path_;  // "" for the root, "boundary", "boundary.nodal_force[2]"
  std::set<std::string, std::less<>> asked_;
  std::vector<std::pair<std::string, std::string>> missing_;  // key, message
  bool placeholder_;  // stands in for a missing required section: reports nothing missing
};

}  // namespace hapfem::io
