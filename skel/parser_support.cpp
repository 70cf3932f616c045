// What the .skel, .anim and .skin parsers share: a token cursor with located errors.
#include "skel/parser_support.h"

namespace skel {

bool TokenParser::fail(SourceLoc loc, std::string message) {
  diag_.error(path_, loc, std::move(message));
  return false;
}

void TokenParser::warn(SourceLoc loc, std::string message) { diag_.warn(path_, loc, std::move(message)); }

bool TokenParser::is_number(const Token& t) {
  double ignored;
  return t.kind == TokenKind::kWord && parse_number(t.text, ignored) != NumberParse::kNotANumber;
}

bool TokenParser::read_number(const Token& t, double& out, const std::string& what) {
  const NumberParse result = t.kind == TokenKind::kWord ? parse_number(t.text, out) : NumberParse::kNotANumber;
  return result == NumberParse::kOk || number_error(t, result, what);
}

bool TokenParser::number_error(const Token& t, NumberParse result, const std::string& what) {
  if (result == NumberParse::kNotFinite) {
    return fail(t, "expected a finite number as " + what + ", found " + describe(t) +
                       " (NaN, infinity and overflowing values are not allowed)");
  }
  return fail(t, "expected a number as " + what + ", found " + describe(t));
}

bool TokenParser::expect_open_brace(size_t ahead, std::string_view keyword, std::string_view name) {
  const Token& brace = tokens_[pos_ + ahead];
  if (brace.kind != TokenKind::kOpenBrace) {
    // Built only on failure: every joint of a .skel file passes here.
    std::string after = "'" + std::string(keyword);
    if (!name.empty()) after += " " + std::string(name);
    return fail(brace, "expected '{' after " + after + "', found " + describe(brace));
  }
  pos_ += ahead + 1;
  return true;
}

bool TokenParser::skip_unknown() {
  const Token& key = tokens_[pos_];
  size_t p = pos_ + 1;
  int numbers = 0;
  while (is_number(tokens_[p])) {
    ++p;
    ++numbers;
  }
  size_t brace = p;
  if (numbers == 0 && tokens_[p].kind == TokenKind::kWord && tokens_[p + 1].kind == TokenKind::kOpenBrace &&
      !is_keyword_(tokens_[p].text)) {
    brace = p + 1;
  }
  if (tokens_[brace].kind == TokenKind::kOpenBrace) {
    int depth = 0;
    size_t q = brace;
    do {
      if (tokens_[q].kind == TokenKind::kEnd) {
        return fail(tokens_[q], "expected '}' to close block " + describe(key) + " opened at " +
                                    loc_text(tokens_[brace].loc) + ", found end of file");
      }
      if (tokens_[q].kind == TokenKind::kOpenBrace) ++depth;
      if (tokens_[q].kind == TokenKind::kCloseBrace) --depth;
      ++q;
    } while (depth > 0);
    warn(key.loc, "unknown keyword " + describe(key) + " opens a block; skipped the block up to " +
                      loc_text(tokens_[q - 1].loc));
    pos_ = q;
    return true;
  }
  warn(key.loc, "unknown keyword " + describe(key) + " skipped" +
                    (numbers ? " with the " + std::to_string(numbers) + " number" + (numbers > 1 ? "s" : "") +
                                   " after it"
                             : ""));
  pos_ = p;
  return true;
}

bool TokenParser::skip_unknown_or_fail(std::string_view expected, std::string_view number_hint) {
  const Token& t = tokens_[pos_];
  if (t.kind == TokenKind::kOpenBrace) return fail(t, "expected " + std::string(expected) + ", found '{'");
  if (is_number(t)) {
    // Unknown keywords take their numbers with them, so a stray number
    // means a keyword got more than it takes.
    return fail(t, "expected " + std::string(expected) + ", found number " + describe(t) +
                       (number_hint.empty() ? "" : " (" + std::string(number_hint) + ")"));
  }
  return skip_unknown();
}

}  // namespace skel
