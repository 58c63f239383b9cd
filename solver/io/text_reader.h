#pragma once
// Line-by-line, whitespace-token reader for ASCII mesh formats, with errors that name the file,
// the line and what was expected.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "solver/io/input_error.h"

namespace hapfem::io {

class TextReader {
 public:
  /// Reads the whole file. @throws InputError if it cannot be opened.
  static TextReader Open(const std::filesystem::path& path, char comment_char = '\0');
  /// @param source name used in errors. @param comment_char starts a comment to end of line
  ///        ('\0' for none).
  TextReader(std::string source, std::string text, char comment_char = '\0');

  /// Advances to the next line that has at least one token. False at end of file.
  bool NextLine();
  /// Like NextLine, but end of file, or a line with fewer than min_tokens tokens, is an error
  /// naming `what`: "expected <what>, got end of file".
  void RequireLine(const std::string& what, size_t min_tokens = 1);

  const std::string& source() const { return source_; }
  int line_number() const { return line_number_; }
  std::string_view token(size_t i) const { return tokens_.at(i); }

  /// The i-th token as an integer / a finite double; otherwise an error naming `what`.
  long long Integer(size_t i, const std::string& what) const;
  double Real(size_t i, const std::string& what) const;
  /// Error unless the line has at least n tokens.
  void RequireTokens(size_t n, const std::string& what) const;

  /// "source:line: expected <what>, got '<line>'".
  [[noreturn]] void Fail(const std::string& expected) const;
  /// "source:line: <message>".
  [[noreturn]] void FailWith(const std::string& message) const;

 private:
  std::string source_;
  std::string text_;
  char comment_char_;
  size_t position_ = 0;
  int line_number_ = 0;
  std::string_view line_;
  std::vector<std::string_view> tokens_;
};

}  // namespace hapfem::io
