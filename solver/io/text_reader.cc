#include "solver/io/text_reader.h"

#include <charconv>
#include <cmath>

namespace hapfem::io {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

}  // namespace

TextReader TextReader::Open(const std::filesystem::path& path, char comment_char) {
  return TextReader(path.string(), ReadWholeFile(path, "mesh file", kMaxMeshFileBytes), comment_char);
}

TextReader::TextReader(std::string source, std::string text, char comment_char)
    : source_(std::move(source)), text_(std::move(text)), comment_char_(comment_char) {}

bool TextReader::NextLine() {
  while (position_ < text_.size()) {
    const size_t end = std::min(text_.find('\n', position_), text_.size());
    std::string_view raw(text_.data() + position_, end - position_);
    position_ = end + 1;
    ++line_number_;
    if (comment_char_ != '\0') raw = raw.substr(0, raw.find(comment_char_));
    tokens_.clear();
    size_t i = 0;
    while (i < raw.size()) {
      while (i < raw.size() && IsSpace(raw[i])) ++i;
      const size_t start = i;
      while (i < raw.size() && !IsSpace(raw[i])) ++i;
      if (i > start) tokens_.push_back(raw.substr(start, i - start));
    }
    if (!tokens_.empty()) {
      line_ =
          std::string_view(tokens_.front().data(),
                           tokens_.back().data() + tokens_.back().size() - tokens_.front().data());
      return true;
    }
  }
  tokens_.clear();
  line_ = {};
  return false;
}

void TextReader::RequireLine(const std::string& what, size_t min_tokens) {
  if (!NextLine()) ThrowInputError(source_, line_number_, "expected " + what + ", got end of file");
  RequireTokens(min_tokens, what);
}

long long TextReader::Integer(size_t i, const std::string& what) const {
  if (i >= tokens_.size()) Fail(what);
  const std::string_view t = tokens_[i];
  long long value = 0;
  const auto [end, error] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (error != std::errc() || end != t.data() + t.size()) {
    FailWith("expected " + what + " (an integer), got '" + Printable(t) + "'");
  }
  return value;
}

double TextReader::Real(size_t i, const std::string& what) const {
  if (i >= tokens_.size()) Fail(what);
  const std::string_view t = tokens_[i];
  double value = 0;
  const auto [end, error] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (error != std::errc() || end != t.data() + t.size() || !std::isfinite(value)) {
    FailWith("expected " + what + " (a finite number), got '" + Printable(t) + "'");
  }
  return value;
}

void TextReader::RequireTokens(size_t n, const std::string& what) const {
  if (tokens_.size() < n) Fail(what);
}

void TextReader::Fail(const std::string& expected) const {
  FailWith("expected " + expected + ", got '" + Printable(line_) + "'");
}

void TextReader::FailWith(const std::string& message) const {
  ThrowInputError(source_, line_number_, message);
}

}  // namespace hapfem::io
