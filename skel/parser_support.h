// What the .skel, .anim and .skin parsers share: a token cursor with located errors, and parsing a file.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "skel/diagnostic.h"
#include "skel/fnv1a.h"
#include "skel/input_file.h"
#include "skel/text_lexer.h"

namespace skel {

// The base of each format's parser: a cursor `pos_` over one file's tokens
// that records errors and warnings at their tokens, and knows the format's
// keywords, so that a word it does not know is skipped with a warning but a
// keyword in the wrong block is never taken for one. Every member that can
// fail records one error and returns false, so that a step of a parser ends
// with `return fail(...)` and the first error stops the parse.
class TokenParser {
 public:
  // Whether a word is a keyword of the format, in whatever block.
  using KeywordTest = bool (*)(std::string_view word);

 protected:
  TokenParser(const std::vector<Token>& tokens, const std::string& path, Diagnostics& diag, KeywordTest is_keyword)
      : tokens_(tokens), path_(path), diag_(diag), is_keyword_(is_keyword) {}

  // Records an error at `t` (or at `loc`); false.
  bool fail(const Token& t, std::string message) { return fail(t.loc, std::move(message)); }
  bool fail(SourceLoc loc, std::string message);
  // Records a warning at `loc`.
  void warn(SourceLoc loc, std::string message);

  // Whether `t` is a word that reads as a number, finite or not.
  static bool is_number(const Token& t);

  // Reads `t` as a finite number into `out`. Otherwise an error at `t`,
  // "expected a finite number as WHAT, found T (NaN, ...)" or "expected a
  // number as WHAT, found T", and false.
  bool read_number(const Token& t, double& out, const std::string& what);
  // The error read_number records for `t`, which parse_number read as
  // `result` (not kOk); for loops that build `what` only on failure. False.
  bool number_error(const Token& t, NumberParse result, const std::string& what);

  // Moves past the '{' at pos_ + ahead, which follows `'KEYWORD NAME'` (no
  // NAME when empty). Otherwise an error at that token, "expected '{' after
  // 'KEYWORD NAME', found T", and false.
  bool expect_open_brace(size_t ahead, std::string_view keyword, std::string_view name = {});

  // Skips the word at pos_, a keyword of another tool, with the numbers
  // after it or the block it opens (`word {`, or `word name {` where name is
  // not a keyword of the format), warning at its place. False, with an
  // error, if that block never closes.
  bool skip_unknown();

  // What a stray number most likely means in a block of keywords and numbers.
  static constexpr std::string_view kTooManyNumbers = "too many numbers after the previous keyword?";

  // The end of a block's keyword loop, for the token at pos_ that none of the
  // block's keywords took (not '}' or the end): a '{' is an error, "expected
  // EXPECTED, found '{'"; so is a number, "expected EXPECTED, found number T
  // (HINT)" (without the parenthesis when `number_hint` is empty); any other
  // word is skipped as skip_unknown does.
  bool skip_unknown_or_fail(std::string_view expected, std::string_view number_hint = kTooManyNumbers);

  const std::vector<Token>& tokens_;
  const std::string& path_;
  Diagnostics& diag_;
  size_t pos_ = 0;

 private:
  KeywordTest is_keyword_;
};

// Tokenizes `text`, checks that its first word opens a file of `kind`
// (check_file_kind), and reads it with `Parser(tokens, path, diag).read(r)`
// into a fresh result `r` whose `path` is `path`. The result, or nothing
// when any step failed (its error is in `diag`).
template <typename Parser, typename Result>
std::optional<Result> parse_tokens(std::string_view text, const std::string& path, FileKind kind, Diagnostics& diag) {
  const std::vector<Token> tokens = tokenize(text, path, diag);
  if (!check_file_kind(tokens, text, kind, path, diag)) return std::nullopt;
  Result result;
  result.path = path;
  if (!Parser(tokens, path, diag).read(result)) return std::nullopt;
  return result;
}

// Reads the file at `path` (read_text_file: a regular file of at most 1 GiB)
// and parses its text with `parse(text, path, diag)`, which returns a
// std::optional; the result's `source_hash` is the FNV-1a 64 of the bytes
// parsed. Nothing if the file cannot be read or does not parse.
template <typename Parse>
auto parse_text_file(const std::string& path, Diagnostics& diag, Parse parse)
    -> decltype(parse(std::string_view{}, path, diag)) {
  std::string text;
  if (!read_text_file(path, text, diag)) return std::nullopt;
  auto result = parse(text, path, diag);
  if (result) result->source_hash = fnv1a64(text);
  return result;
}

// parse_text_file, then with `strict` every warning made an error: the
// result, or nothing if any error was reported.
template <typename Parse>
auto load_text_file(const std::string& path, bool strict, Diagnostics& diag, Parse parse)
    -> decltype(parse(std::string_view{}, path, diag)) {
  auto result = parse_text_file(path, diag, parse);
  if (strict && !diag.warnings.empty()) diag.promote_warnings();
  if (!diag.ok()) return std::nullopt;
  return result;
}

}  // namespace skel
