// The tokenizer, the number grammar and the file-kind check of the text formats.
#include "skel/text_lexer.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace skel {
namespace {

bool is_space(unsigned char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Length of the UTF-8 sequence starting at text[i], or 0 if it is not valid
// UTF-8 (overlong forms and surrogates included).
size_t utf8_length(std::string_view text, size_t i) {
  const auto b0 = static_cast<unsigned char>(text[i]);
  if (b0 < 0x80) return 1;
  size_t n = 0;
  unsigned min_cp = 0;
  unsigned cp = 0;
  if ((b0 & 0xE0) == 0xC0) { n = 2; cp = b0 & 0x1F; min_cp = 0x80; }
  else if ((b0 & 0xF0) == 0xE0) { n = 3; cp = b0 & 0x0F; min_cp = 0x800; }
  else if ((b0 & 0xF8) == 0xF0) { n = 4; cp = b0 & 0x07; min_cp = 0x10000; }
  else return 0;
  if (i + n > text.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    const auto b = static_cast<unsigned char>(text[i + k]);
    if ((b & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b & 0x3F);
  }
  if (cp < min_cp || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

}  // namespace

std::vector<Token> tokenize(std::string_view text, const std::string& file, Diagnostics& diag) {
  std::vector<Token> tokens;
  // Skeleton and mesh text averages more than 6 bytes a token: one
  // allocation instead of a doubling series (each a fresh, faulting copy).
  tokens.reserve(text.size() / 6 + 16);
  size_t i = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;
  SourceLoc loc{1, 1};
  size_t word_start = std::string_view::npos;
  SourceLoc word_loc{};
  auto end_word = [&](size_t at) {
    if (word_start == std::string_view::npos) return;
    tokens.push_back({TokenKind::kWord, text.substr(word_start, at - word_start), word_loc});
    word_start = std::string_view::npos;
  };
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\r' || c == '\n') {
      end_word(i);
      // CRLF is one line break; a bare CR or a bare LF is one too.
      i += (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ? 2 : 1;
      loc = {loc.line + 1, 1};
      continue;
    }
    if (is_space(c)) {
      end_word(i);
      ++i;
      ++loc.column;
      continue;
    }
    if (c < 0x20 || c == 0x7F) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "expected text, found control byte 0x%02X (not a text file?)", c);
      diag.error(file, loc, buf);
      return {};
    }
    const size_t n = utf8_length(text, i);
    if (n == 0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "expected UTF-8 text, found byte 0x%02X (not a text file?)", c);
      diag.error(file, loc, buf);
      return {};
    }
    if (c == '{' || c == '}') {
      end_word(i);
      tokens.push_back({c == '{' ? TokenKind::kOpenBrace : TokenKind::kCloseBrace, text.substr(i, 1), loc});
    } else if (word_start == std::string_view::npos) {
      word_start = i;
      word_loc = loc;
    }
    i += n;
    ++loc.column;
  }
  end_word(i);
  tokens.push_back({TokenKind::kEnd, {}, loc});
  return tokens;
}

NumberParse parse_number(std::string_view w, double& out) {
  // Check the grammar ourselves: from_chars would also take "inf", "nan" and
  // "infinity", which the format forbids.
  size_t i = 0;
  if (i < w.size() && (w[i] == '+' || w[i] == '-')) ++i;
  const std::string_view body = w.substr(i);
  if (body == "nan" || body == "NaN" || body == "NAN" || body == "inf" || body == "Inf" ||
      body == "INF" || body == "infinity" || body == "Infinity" || body == "1.#INF" ||
      body == "1.#QNAN") {
    return NumberParse::kNotFinite;
  }
  size_t digits = 0;
  while (i < w.size() && w[i] >= '0' && w[i] <= '9') { ++i; ++digits; }
  if (i < w.size() && w[i] == '.') {
    ++i;
    while (i < w.size() && w[i] >= '0' && w[i] <= '9') { ++i; ++digits; }
  }
  if (digits == 0) return NumberParse::kNotANumber;
  if (i < w.size() && (w[i] == 'e' || w[i] == 'E')) {
    ++i;
    if (i < w.size() && (w[i] == '+' || w[i] == '-')) ++i;
    size_t exp_digits = 0;
    while (i < w.size() && w[i] >= '0' && w[i] <= '9') { ++i; ++exp_digits; }
    if (exp_digits == 0) return NumberParse::kNotANumber;
  }
  if (i != w.size()) return NumberParse::kNotANumber;
  const size_t skip = (w[0] == '+') ? 1 : 0;  // from_chars rejects a leading '+'
  const auto res = std::from_chars(w.data() + skip, w.data() + w.size(), out);
  if (res.ec == std::errc::result_out_of_range) {
    // from_chars leaves `out` unset here; strtod tells overflow (infinite)
    // from underflow (zero or subnormal, harmless) by the value itself.
    const double v = std::strtod(std::string(w).c_str(), nullptr);
    if (std::isinf(v)) return NumberParse::kNotFinite;
    out = v;
    return NumberParse::kOk;
  }
  if (res.ec != std::errc() || !std::isfinite(out)) return NumberParse::kNotFinite;
  return NumberParse::kOk;
}

std::string loc_text(SourceLoc loc) { return std::to_string(loc.line) + ":" + std::to_string(loc.column); }

FileKind sniff_file_kind(const std::vector<Token>& tokens) {
  if (tokens.empty() || tokens.front().kind != TokenKind::kWord) return FileKind::kUnknown;
  const std::string_view w = tokens.front().text;
  for (const char* k : {"balljoint", "hingejoint", "prismaticjoint", "fixedjoint", "freejoint"})
    if (w == k) return FileKind::kSkeleton;
  for (const char* k : {"positions", "normals", "texcoords", "skinweights", "triangles", "bindings", "material"})
    if (w == k) return FileKind::kSkin;
  if (w == "animation") return FileKind::kAnimation;
  if (w == "HIERARCHY") return FileKind::kBvh;
  return FileKind::kUnknown;
}

namespace {

struct KindText {
  const char* what;   // "a .skel skeleton"
  const char* taken;  // how to pass such a file to skelray
};

KindText kind_text(FileKind kind) {
  switch (kind) {
    case FileKind::kSkeleton:
      return {"a .skel skeleton", "pass it as the skeleton file"};
    case FileKind::kSkin: return {"a .skin mesh", "pass it with --skin"};
    case FileKind::kAnimation: return {"a .anim animation", "pass it with --anim"};
    case FileKind::kBvh: return {"BVH motion capture", "pass it as the skeleton file, named with .bvh"};
    case FileKind::kUnknown: break;
  }
  return {"a file", ""};
}

}  // namespace

bool check_file_kind(const std::vector<Token>& tokens, std::string_view text, FileKind expected,
                     const std::string& path, Diagnostics& diag) {
  if (tokens.empty()) return false;
  if (tokens.front().kind == TokenKind::kEnd) {
    const bool bom_only = text == "\xEF\xBB\xBF";
    diag.error(path, kWholeFile,
               text.empty() || bom_only ? "file is empty"
                                        : "file is empty (nothing but white space); expected " +
                                              std::string(kind_text(expected).what));
    return false;
  }
  const FileKind found = sniff_file_kind(tokens);
  if (found == FileKind::kUnknown || found == expected) return true;
  const KindText want = kind_text(expected), got = kind_text(found);
  diag.error(path, tokens.front().loc,
             std::string("expected ") + want.what + ", found " + got.what + " (" + describe(tokens.front()) +
                 " opens it); " + got.taken);
  return false;
}

std::string describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::kEnd: return "end of file";
    case TokenKind::kOpenBrace: return "'{'";
    case TokenKind::kCloseBrace: return "'}'";
    case TokenKind::kWord: break;
  }
  constexpr size_t kMax = 40;
  if (t.text.size() > kMax) {
    size_t cut = kMax;
    while (cut > 0 && (static_cast<unsigned char>(t.text[cut]) & 0xC0) == 0x80) --cut;  // not inside a code point
    return "'" + std::string(t.text.substr(0, cut)) + "...'";
  }
  return "'" + std::string(t.text) + "'";
}

}  // namespace skel
