// Splits .skel/.anim text into words and braces, with source locations.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "skel/diagnostic.h"

namespace skel {

enum class TokenKind { kWord, kOpenBrace, kCloseBrace, kEnd };

// A token points into the text it came from, which must outlive it.
struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text = {};
  SourceLoc loc = {};
};

// Tokenizes UTF-8 text (an optional byte-order mark is skipped). Any white
// space separates tokens; LF, CRLF and bare CR each end one line; a brace is a
// token wherever it stands. Fails (one error in `diag`, empty result) on a
// control byte or a byte sequence that is not UTF-8. The last token is kEnd.
std::vector<Token> tokenize(std::string_view text, const std::string& file, Diagnostics& diag);

enum class NumberParse { kOk, kNotANumber, kNotFinite };

// Parses a whole token as an ordinary decimal float (`1`, `-0.5`, `.25`,
// `1e-3`). kNotFinite for `nan`, `inf` and values that overflow a double;
// kNotANumber for any other word (hex included). Underflow reads as 0.
NumberParse parse_number(std::string_view word, double& out);

// The text formats skelray reads, told apart by the word that opens them.
enum class FileKind { kSkeleton, kSkin, kAnimation, kBvh, kUnknown };

// What the first word of `tokens` says the file is: a joint keyword opens a
// .skel, a block keyword of SKIN_FORMAT.md a .skin, `animation` a .anim,
// `HIERARCHY` a BVH file; anything else is kUnknown.
FileKind sniff_file_kind(const std::vector<Token>& tokens);

// Checks that `tokens` (of `text`) can be a file of kind `expected`: false,
// with one error in `diag`, if the file is empty or white space only ("file
// is empty", about the whole file), or if its first word opens another
// format (at that word: what was expected, what was found, and which option
// takes it). A kUnknown first word passes: the parser says what is wrong.
bool check_file_kind(const std::vector<Token>& tokens, std::string_view text, FileKind expected,
                     const std::string& path, Diagnostics& diag);

// "LINE:COL".
std::string loc_text(SourceLoc loc);

// A short, printable rendering of a token for messages ("'foo'", "'}'", "end of file").
std::string describe(const Token& t);

}  // namespace skel
