// Tests of skel/parser_support, through a toy format: each message of the
// shared scaffolding at its token's line:col (numbers, '{' after a keyword,
// unknown keywords with their numbers or blocks, stray braces and numbers),
// the cursor left where the next step starts, and the file readers (the
// result's path and FNV-1a hash, the kind check, strict mode).
#include "skel/parser_support.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tests/test_support.h"

namespace skel {
namespace {

using test_support::TempDir;

bool is_toy_keyword(std::string_view w) { return w == "key" || w == "box"; }

const std::string kPath = "t.toy";  // the parser keeps a reference to its path

// The scaffolding's members made callable, over the tokens of `text`.
class Probe : public TokenParser {
 public:
  Probe(const std::vector<Token>& tokens, Diagnostics& diag) : TokenParser(tokens, kPath, diag, is_toy_keyword) {}
  using TokenParser::expect_open_brace;
  using TokenParser::is_number;
  using TokenParser::number_error;
  using TokenParser::read_number;
  using TokenParser::skip_unknown;
  using TokenParser::skip_unknown_or_fail;
  size_t pos() const { return pos_; }
};

// Tokens of `text`, which must tokenize.
std::vector<Token> tokens_of(std::string_view text) {
  Diagnostics diag;
  std::vector<Token> tokens = tokenize(text, kPath, diag);
  EXPECT_TRUE(diag.ok());
  return tokens;
}

// A probe over the tokens of `text` (kept: the tokens point into it), with
// diagnostics of its own.
struct Toy {
  explicit Toy(std::string text_in) : text(std::move(text_in)), tokens(tokens_of(text)), parser(tokens, diag) {}
  std::string text;
  std::vector<Token> tokens;
  Diagnostics diag;
  Probe parser;
};

// The one error `diag` holds, as printed; "" (and a failure) if not exactly one.
std::string only_error(const Diagnostics& diag) {
  EXPECT_EQ(diag.errors.size(), 1u);
  return diag.errors.size() == 1 ? format_diagnostic(diag.errors[0]) : "";
}

std::string only_warning(const Diagnostics& diag) {
  EXPECT_EQ(diag.warnings.size(), 1u);
  return diag.warnings.size() == 1 ? format_diagnostic(diag.warnings[0]) : "";
}

TEST(TokenParser, ReadNumberTakesAFiniteNumber) {
  Toy toy("-2.5e1");
  double v = 0;
  EXPECT_TRUE(toy.parser.read_number(toy.tokens[0], v, "the width"));
  EXPECT_EQ(v, -25.0);
  EXPECT_TRUE(toy.diag.ok());
}

TEST(TokenParser, ReadNumberRefusesNanInfinityAndOverflowAtTheirPlace) {
  for (const char* word : {"nan", "-inf", "1e400"}) {
    Toy toy("key\n  " + std::string(word));
    double v = 0;
    EXPECT_FALSE(toy.parser.read_number(toy.tokens[1], v, "the width")) << word;
    EXPECT_EQ(only_error(toy.diag), "t.toy:2:3: error: expected a finite number as the width, found '" +
                                        std::string(word) + "' (NaN, infinity and overflowing values are not allowed)");
  }
}

TEST(TokenParser, ReadNumberRefusesAWordABraceAndTheEnd) {
  const std::pair<size_t, std::string> cases[] = {
      {0, "t.toy:1:1: error: expected a number as the width, found '0x10'"},
      {1, "t.toy:1:6: error: expected a number as the width, found '{'"},
      {2, "t.toy:1:7: error: expected a number as the width, found end of file"},
  };
  for (const auto& [index, message] : cases) {
    Toy toy("0x10 {");
    double v = 7;
    EXPECT_FALSE(toy.parser.read_number(toy.tokens[index], v, "the width"));
    EXPECT_EQ(only_error(toy.diag), message);
  }
}

TEST(TokenParser, NumberErrorSaysWhatParseNumberFound) {
  Toy toy("x");
  EXPECT_FALSE(toy.parser.number_error(toy.tokens[0], NumberParse::kNotFinite, "it"));
  EXPECT_FALSE(toy.parser.number_error(toy.tokens[0], NumberParse::kNotANumber, "it"));
  ASSERT_EQ(toy.diag.errors.size(), 2u);
  EXPECT_EQ(toy.diag.errors[0].message,
            "expected a finite number as it, found 'x' (NaN, infinity and overflowing values are not allowed)");
  EXPECT_EQ(toy.diag.errors[1].message, "expected a number as it, found 'x'");
}

TEST(TokenParser, IsNumberIsTrueForEveryNumberWordFiniteOrNot) {
  const std::vector<Token> tokens = tokens_of("1 -0.5 inf nan one {");
  const bool expected[] = {true, true, true, true, false, false, false};
  ASSERT_EQ(tokens.size(), 7u);
  for (size_t i = 0; i < tokens.size(); ++i) EXPECT_EQ(Probe::is_number(tokens[i]), expected[i]) << i;
}

TEST(TokenParser, ExpectOpenBraceMovesPastTheBrace) {
  Toy toy("box 3 { }");
  EXPECT_TRUE(toy.parser.expect_open_brace(2, "box", "3"));
  EXPECT_EQ(toy.parser.pos(), 3u);  // at '}'
  EXPECT_TRUE(toy.diag.ok());
}

TEST(TokenParser, ExpectOpenBraceNamesTheKeywordAndItsNameAtTheTokenFound) {
  Toy named("box 3\n 4");
  EXPECT_FALSE(named.parser.expect_open_brace(2, "box", "3"));
  EXPECT_EQ(named.parser.pos(), 0u);
  EXPECT_EQ(only_error(named.diag), "t.toy:2:2: error: expected '{' after 'box 3', found '4'");
  Toy bare("box 3\n 4");
  EXPECT_FALSE(bare.parser.expect_open_brace(1, "box"));
  EXPECT_EQ(only_error(bare.diag), "t.toy:1:5: error: expected '{' after 'box', found '3'");
}

TEST(TokenParser, SkipUnknownTakesTheNumbersAfterTheWord) {
  Toy toy("weight 1 2 3 key");
  EXPECT_TRUE(toy.parser.skip_unknown());
  EXPECT_EQ(toy.parser.pos(), 4u);  // at 'key'
  EXPECT_EQ(only_warning(toy.diag), "t.toy:1:1: warning: unknown keyword 'weight' skipped with the 3 numbers after it");
}

TEST(TokenParser, SkipUnknownCountsOneNumberOrNone) {
  Toy toy("flag 1\nflag key");
  EXPECT_TRUE(toy.parser.skip_unknown());
  EXPECT_TRUE(toy.parser.skip_unknown());
  EXPECT_EQ(toy.parser.pos(), 3u);
  ASSERT_EQ(toy.diag.warnings.size(), 2u);
  EXPECT_EQ(toy.diag.warnings[0].message, "unknown keyword 'flag' skipped with the 1 number after it");
  EXPECT_EQ(format_diagnostic(toy.diag.warnings[1]), "t.toy:2:1: warning: unknown keyword 'flag' skipped");
}

TEST(TokenParser, SkipUnknownSkipsTheWholeBlockItOpensNestedBlocksIncluded) {
  // `extra name {` opens a block too; the block ends at the '}' on line 3.
  Toy toy("extra name { a { b }\n c\n} key");
  EXPECT_TRUE(toy.parser.skip_unknown());
  EXPECT_EQ(std::string(toy.tokens[toy.parser.pos()].text), "key");
  EXPECT_EQ(only_warning(toy.diag),
            "t.toy:1:1: warning: unknown keyword 'extra' opens a block; skipped the block up to 3:1");
}

TEST(TokenParser, SkipUnknownLeavesAKeywordBeforeABraceToTheFormat) {
  // `key` is the format's: `extra` takes nothing, and `key {` is the next step.
  Toy toy("extra key { }");
  EXPECT_TRUE(toy.parser.skip_unknown());
  EXPECT_EQ(toy.parser.pos(), 1u);
  EXPECT_EQ(only_warning(toy.diag), "t.toy:1:1: warning: unknown keyword 'extra' skipped");
}

TEST(TokenParser, SkipUnknownRefusesABlockThatNeverCloses) {
  Toy toy("extra {\n { }\n");
  EXPECT_FALSE(toy.parser.skip_unknown());
  EXPECT_EQ(only_error(toy.diag),
            "t.toy:3:1: error: expected '}' to close block 'extra' opened at 1:7, found end of file");
  EXPECT_TRUE(toy.diag.warnings.empty());
}

TEST(TokenParser, SkipUnknownOrFailRefusesABrace) {
  Toy toy("  {");
  EXPECT_FALSE(toy.parser.skip_unknown_or_fail("'key' or '}'"));
  EXPECT_EQ(only_error(toy.diag), "t.toy:1:3: error: expected 'key' or '}', found '{'");
}

TEST(TokenParser, SkipUnknownOrFailRefusesAStrayNumberWithItsHint) {
  const std::pair<std::optional<std::string_view>, std::string> cases[] = {
      {std::nullopt, " (too many numbers after the previous keyword?)"},
      {"a hint", " (a hint)"},
      {"", ""},
  };
  for (const auto& [hint, said] : cases) {
    Toy toy("4 5");
    EXPECT_FALSE(hint ? toy.parser.skip_unknown_or_fail("'key'", *hint) : toy.parser.skip_unknown_or_fail("'key'"));
    EXPECT_EQ(only_error(toy.diag), "t.toy:1:1: error: expected 'key', found number '4'" + said);
  }
}

TEST(TokenParser, SkipUnknownOrFailSkipsAnUnknownWord) {
  Toy toy("other 1 key");
  EXPECT_TRUE(toy.parser.skip_unknown_or_fail("'key'"));
  EXPECT_EQ(toy.parser.pos(), 2u);
  EXPECT_TRUE(toy.diag.ok());
  EXPECT_EQ(toy.diag.warnings.size(), 1u);
}

// ---- parse_tokens, parse_text_file, load_text_file --------------------------

// A toy file: its words counted; `key N` takes a number, anything else is
// skipped as unknown.
struct Words {
  std::string path = {};
  uint64_t source_hash = 0;
  int keys = 0;
};

class WordParser : TokenParser {
 public:
  WordParser(const std::vector<Token>& tokens, const std::string& path, Diagnostics& diag)
      : TokenParser(tokens, path, diag, is_toy_keyword) {}
  bool read(Words& words) {
    while (tokens_[pos_].kind != TokenKind::kEnd) {
      if (tokens_[pos_].text == "key") {
        double v;
        if (!read_number(tokens_[pos_ + 1], v, "the key")) return false;
        ++words.keys;
        pos_ += 2;
      } else if (!skip_unknown_or_fail("'key'")) {
        return false;
      }
    }
    return true;
  }
};

std::optional<Words> parse_words(std::string_view text, const std::string& path, Diagnostics& diag) {
  return parse_tokens<WordParser, Words>(text, path, FileKind::kSkeleton, diag);
}

TEST(ParseTokens, GivesTheResultItsPath) {
  Diagnostics diag;
  const std::optional<Words> w = parse_words("key 1 key 2", "w.toy", diag);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->path, "w.toy");
  EXPECT_EQ(w->keys, 2);
  EXPECT_EQ(w->source_hash, 0u);  // only a file's reader hashes
}

TEST(ParseTokens, ChecksTheFileKindFirst) {
  Diagnostics diag;
  EXPECT_FALSE(parse_words("animation {", "w.toy", diag).has_value());
  EXPECT_EQ(only_error(diag), "w.toy:1:1: error: expected a .skel skeleton, found a .anim animation ('animation' "
                              "opens it); pass it with --anim");
}

TEST(ParseTokens, GivesNothingWhenTheParserFails) {
  Diagnostics diag;
  EXPECT_FALSE(parse_words("key x", "w.toy", diag).has_value());
  EXPECT_EQ(only_error(diag), "w.toy:1:5: error: expected a number as the key, found 'x'");
}

TEST(ParseTextFile, HashesTheBytesItParsed) {
  TempDir dir("parser_support_test_");
  const std::string path = dir.file("a.toy");
  test_support::write_bytes(path, "a");
  Diagnostics diag;
  const std::optional<Words> w = parse_text_file(path, diag, parse_words);
  ASSERT_TRUE(w.has_value());
  // FNV-1a 64 of "a": (0xcbf29ce484222325 ^ 0x61) * 0x100000001b3 mod 2^64.
  EXPECT_EQ(w->source_hash, 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(w->path, path);
  EXPECT_EQ(diag.warnings.size(), 1u);  // 'a' is an unknown keyword
}

TEST(ParseTextFile, AFolderIsAnErrorAboutTheWholeFile) {
  TempDir dir("parser_support_test_");
  Diagnostics diag;
  EXPECT_FALSE(parse_text_file(dir.path().string(), diag, parse_words).has_value());
  EXPECT_EQ(only_error(diag), dir.path().string() + ": error: expected a file, found a folder");
}

TEST(LoadTextFile, StrictMakesEveryWarningAnError) {
  TempDir dir("parser_support_test_");
  const std::string path = dir.file("w.toy");
  test_support::write_bytes(path, "key 1\nodd 2\n");
  {
    Diagnostics diag;
    const std::optional<Words> w = load_text_file(path, false, diag, parse_words);
    ASSERT_TRUE(w.has_value());
    EXPECT_EQ(w->keys, 1);
    EXPECT_EQ(only_warning(diag), path + ":2:1: warning: unknown keyword 'odd' skipped with the 1 number after it");
  }
  {
    Diagnostics diag;
    EXPECT_FALSE(load_text_file(path, true, diag, parse_words).has_value());
    EXPECT_EQ(only_error(diag), path + ":2:1: error: unknown keyword 'odd' skipped with the 1 number after it");
    EXPECT_TRUE(diag.warnings.empty());
  }
}

}  // namespace
}  // namespace skel
