#include "solver/io/config_table.h"

#include <cmath>
#include <limits>

#include "solver/io/input_error.h"

namespace hapfem::io {
namespace {

int LineOfNode(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

const char* TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date or time";
  }
}

}  // namespace

int KeyLines::LineOf(const std::string& key) const {
  std::string k = key;
  while (true) {
    const auto it = lines_.find(k);
    if (it != lines_.end()) return it->second;
    if (k.empty() || k.back() != ']') return 0;
    k.erase(k.rfind('['));
  }
}

ConfigDocument::ConfigDocument(std::string_view text, std::string source)
    : source_(std::move(source)) {
  try {
    root_ = toml::parse(text, source_);
  } catch (const toml::parse_error& e) {
    ThrowInputError(source_, static_cast<int>(e.source().begin.line),
                    "TOML syntax error: " + std::string(e.description()));
  }
}

ConfigDocument::~ConfigDocument() = default;

ConfigSection::ConfigSection(ConfigDocument* document)
    : ConfigSection(document, &document->root(), "") {}

ConfigSection::ConfigSection(ConfigDocument* document, const toml::table* table, std::string path,
                             bool placeholder)
    : document_(document), table_(table), path_(std::move(path)), placeholder_(placeholder) {}

std::string ConfigSection::PathOf(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const toml::node* ConfigSection::Find(std::string_view key) {
  asked_.emplace(key);
  const toml::node* node = table_->get(key);
  if (node) document_->key_lines().Record(PathOf(key), LineOfNode(*node));
  return node;
}

void ConfigSection::Fail(std::string_view key, const std::string& message) const {
  const toml::node* node = table_->get(key);
  ThrowInputError(document_->source(), node ? LineOfNode(*node) : 0, PathOf(key) + ": " + message);
}

void ConfigSection::FailValue(std::string_view key, const std::string& value,
                              const std::string& allowed) const {
  const toml::node* node = table_->get(key);
  ThrowInputError(document_->source(), node ? LineOfNode(*node) : 0,
                  PathOf(key) + " = " + value + ": must be " + allowed);
}

void ConfigSection::FailType(std::string_view key, const toml::node& node,
                             const std::string& expected) const {
  Fail(key, "expected " + expected + ", got " + TypeName(node));
}

std::optional<double> ConfigSection::Real(std::string_view key) {
  const toml::node* node = Find(key);
  if (!node) return std::nullopt;
  if (!node->is_number()) FailType(key, *node, "a number");
  const double value = *node->value<double>();
  if (!std::isfinite(value)) Fail(key, "must be finite");
  return value;
}

std::optional<long long> ConfigSection::Integer(std::string_view key) {
  const toml::node* node = Find(key);
  if (!node) return std::nullopt;
  if (!node->is_integer()) FailType(key, *node, "an integer");
  return *node->value<int64_t>();
}

std::optional<std::string> ConfigSection::String(std::string_view key) {
  const toml::node* node = Find(key);
  if (!node) return std::nullopt;
  if (!node->is_string()) FailType(key, *node, "a string");
  return *node->value<std::string>();
}

std::optional<bool> ConfigSection::Boolean(std::string_view key) {
  const toml::node* node = Find(key);
  if (!node) return std::nullopt;
  if (!node->is_boolean()) FailType(key, *node, "true or false");
  return *node->value<bool>();
}

bool ConfigSection::IntegerOrWord(std::string_view key, std::string_view word, long long* value,
                                  bool* is_word) {
  const toml::node* node = Find(key);
  if (!node) return false;
  *is_word = !node->is_integer();
  if (node->is_integer()) {
    *value = *node->value<int64_t>();
    return true;
  }
  const std::string expected = "an integer or \"" + std::string(word) + "\"";
  if (!node->is_string()) FailType(key, *node, expected);
  if (*node->value<std::string>() != word)
    Fail(key, "expected " + expected + ", got \"" + *node->value<std::string>() + "\"");
  return true;
}

std::optional<Vec3> ConfigSection::Vector3(std::string_view key) {
  const toml::node* node = Find(key);
  if (!node) return std::nullopt;
  const toml::array* array = node->as_array();
  if (!array || array->size() != 3) Fail(key, "expected an array of 3 numbers");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    const toml::node& item = *array->get(i);
    if (!item.is_number()) Fail(key, "expected an array of 3 numbers");
    v[i] = *item.value<double>();
  }
  if (!v.allFinite()) Fail(key, "must be finite");
  return v;
}

std::optional<std::vector<long long>> ConfigSection::IntegerList(std::string_view key) {
  const toml::node* node = Find(key);
  if (!node) return std::nullopt;
  const toml::array* array = node->as_array();
  if (!array) FailType(key, *node, "an array of integers");
  std::vector<long long> values;
  for (const toml::node& item : *array) {
    if (!item.is_integer()) Fail(key, "expected an array of integers");
    values.push_back(*item.value<int64_t>());
  }
  return values;
}

std::optional<std::vector<std::string>> ConfigSection::StringList(std::string_view key) {
  const toml::node* node = Find(key);
  if (!node) return std::nullopt;
  const toml::array* array = node->as_array();
  if (!array) FailType(key, *node, "an array of strings");
  std::vector<std::string> values;
  for (const toml::node& item : *array) {
    if (!item.is_string()) Fail(key, "expected an array of strings");
    values.push_back(*item.value<std::string>());
  }
  return values;
}

std::optional<ConfigSection> ConfigSection::Section(std::string_view key) {
  const toml::node* node = Find(key);
  if (!node) return std::nullopt;
  if (!node->is_table()) FailType(key, *node, "a table");
  return ConfigSection(document_, node->as_table(), PathOf(key));
}

std::vector<ConfigSection> ConfigSection::SectionList(std::string_view key) {
  std::vector<ConfigSection> sections;
  const toml::node* node = Find(key);
  if (!node) return sections;
  const toml::array* array = node->as_array();
  if (!array) FailType(key, *node, "an array of tables ([[" + PathOf(key) + "]])");
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& item = *array->get(i);
    if (!item.is_table()) Fail(key, "expected an array of tables ([[" + PathOf(key) + "]])");
    sections.push_back(
        ConfigSection(document_, item.as_table(), PathOf(key) + "[" + std::to_string(i) + "]"));
  }
  return sections;
}

template <typename T>
T ConfigSection::OrMissing(std::optional<T> value, std::string_view key, const std::string& meaning,
                           T absent) {
  if (value) return *value;
  missing_.emplace_back(key, "missing (" + meaning + ")");
  return absent;
}

double ConfigSection::RequiredReal(std::string_view key, const std::string& meaning) {
  return OrMissing(Real(key), key, meaning, std::numeric_limits<double>::quiet_NaN());
}

long long ConfigSection::RequiredInteger(std::string_view key, const std::string& meaning) {
  return OrMissing(Integer(key), key, meaning, 0LL);
}

Vec3 ConfigSection::RequiredVector3(std::string_view key, const std::string& meaning) {
  return OrMissing(Vector3(key), key, meaning,
                   Vec3(Vec3::Constant(std::numeric_limits<double>::quiet_NaN())));
}

ConfigSection ConfigSection::RequiredSection(std::string_view key, const std::string& meaning) {
  std::optional<ConfigSection> section = Section(key);
  if (section) return *section;
  missing_.emplace_back(key, "missing section [" + PathOf(key) + "] (" + meaning + ")");
  static const toml::table kEmpty;
  return ConfigSection(document_, &kEmpty, PathOf(key), /*placeholder=*/true);
}

void ConfigSection::Finish() const {
  for (auto&& [key, node] : *table_) {
    if (asked_.count(key.str())) continue;
    std::string allowed;
    for (const std::string& k : asked_) allowed += (allowed.empty() ? "" : ", ") + k;
    const std::string where = path_.empty() ? "at top level" : "in [" + path_ + "]";
    ThrowInputError(document_->source(), LineOfNode(node),
                    "unknown key '" + PathOf(key.str()) + "'; allowed " + where + ": " + allowed);
  }
  if (!placeholder_ && !missing_.empty()) Fail(missing_.front().first, missing_.front().second);
}

}  // namespace hapfem::io
