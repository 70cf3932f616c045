#include "skel/skel_parser.h"

#include <cstdio>
#include <cstring>
#include <sstream>

#include "skel/fnv1a.h"
#include "skel/input_file.h"
#include "skel/text_lexer.h"

namespace skel {
namespace {

constexpr const char* kLimitKeywords[kDofCount] = {"rotxlimit",   "rotylimit",   "rotzlimit",
                                                   "transxlimit", "transylimit", "transzlimit"};
constexpr const char* kDofNames[kDofCount] = {"RotX", "RotY", "RotZ", "TransX", "TransY", "TransZ"};

bool joint_type_from_word(std::string_view w, JointType& out) {
  static constexpr JointType kTypes[] = {JointType::kBall, JointType::kHinge, JointType::kPrismatic,
                                         JointType::kFixed, JointType::kFree};
  for (JointType t : kTypes) {
    if (w == joint_type_keyword(t)) {
      out = t;
      return true;
    }
  }
  return false;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

std::string ordinal(int i) {
  static const char* kWords[] = {"first", "second", "third", "fourth", "fifth",
                                 "sixth", "seventh", "eighth", "ninth"};
  return i < 9 ? kWords[i] : std::to_string(i + 1) + "th";
}

// The parser proper: a cursor over the tokens and a stack of open joints.
class Parser {
 public:
  Parser(const std::vector<Token>& tokens, const std::string& path, Diagnostics& diag)
      : tokens_(tokens), path_(path), diag_(diag) {}

  std::optional<SkelFile> run() {
    SkelFile file;
    file.path = path_;
    std::vector<int> open;  // indices of the joints whose '}' is still to come
    while (true) {
      const Token& t = tokens_[pos_];
      if (t.kind == TokenKind::kEnd) {
        if (!open.empty()) {
          const JointNode& j = file.joints[open.back()];
          return fail(t, "expected '}' to close joint " + label(j) + " opened at " + loc_text(j.loc) +
                             ", found end of file");
        }
        break;
      }
      if (t.kind == TokenKind::kCloseBrace) {
        if (open.empty()) return fail(t, "expected a joint keyword such as 'balljoint', found '}' with no joint open");
        open.pop_back();
        ++pos_;
        continue;
      }
      if (t.kind == TokenKind::kOpenBrace) {
        return fail(t, open.empty() ? "expected a joint keyword such as 'balljoint', found '{'"
                                    : "expected a keyword, a joint or '}', found '{'");
      }
      JointType type;
      if (joint_type_from_word(t.text, type)) {
        if (!open_joint(file, type, open.empty() ? -1 : open.back())) return std::nullopt;
        open.push_back(static_cast<int>(file.joints.size()) - 1);
        continue;
      }
      if (is_known_property(t.text)) {
        if (open.empty()) return fail(t, "expected a joint keyword such as 'balljoint', found property " + describe(t) + " outside any joint");
        if (!read_property(file.joints[open.back()])) return std::nullopt;
        continue;
      }
      double number;
      if (parse_number(t.text, number) != NumberParse::kNotANumber) {
        // Unknown keywords take their numbers with them, so a stray number
        // means a keyword got more than it takes.
        return fail(t, open.empty() ? "expected a joint keyword such as 'balljoint', found number " + describe(t)
                                    : "expected a keyword, a joint or '}', found number " + describe(t) +
                                          " (too many numbers after the previous keyword?)");
      }
      if (!skip_unknown()) return std::nullopt;
    }
    if (file.joints.empty()) {
      return fail(tokens_[pos_], "expected at least one joint ('balljoint NAME { ... }'), found none");
    }
    return file;
  }

 private:
  std::optional<SkelFile> fail(const Token& t, std::string message) {
    diag_.error(path_, t.loc, std::move(message));
    return std::nullopt;
  }
  bool fail_bool(const Token& t, std::string message) {
    diag_.error(path_, t.loc, std::move(message));
    return false;
  }

  static std::string label(const JointNode& j) { return j.name.empty() ? "(unnamed)" : "'" + j.name + "'"; }

  static bool is_known_property(std::string_view w) {
    if (w == "offset" || w == "boxmin" || w == "boxmax" || w == "pose" || w == "activateDOF" || w == "orient")
      return true;
    for (const char* k : kLimitKeywords) {
      if (w == k) return true;
    }
    return false;
  }

  // `TYPE [NAME] {`
  bool open_joint(SkelFile& file, JointType type, int parent) {
    JointNode node;
    node.type = type;
    node.loc = tokens_[pos_].loc;
    node.parent = parent;
    const std::string keyword = joint_type_keyword(type);
    ++pos_;
    if (tokens_[pos_].kind == TokenKind::kWord) {
      node.name = std::string(tokens_[pos_].text);
      ++pos_;
    }
    const Token& brace = tokens_[pos_];
    if (brace.kind != TokenKind::kOpenBrace) {
      return fail_bool(brace, "expected '{' after '" + keyword + (node.name.empty() ? "" : " " + node.name) +
                                  "', found " + describe(brace));
    }
    ++pos_;
    file.joints.push_back(std::move(node));
    return true;
  }

  // Reads `count` numbers after the keyword at pos_, advancing past them.
  bool read_numbers(int count, double* out, const char* what) {
    const Token& key = tokens_[pos_];
    for (int i = 0; i < count; ++i) {
      const Token& t = tokens_[pos_ + 1 + i];
      if (t.kind != TokenKind::kWord) {
        // The message is built only on failure: this loop reads every number of a file.
        return fail_bool(t, "expected " + std::string(what) + " after '" + std::string(key.text) + "' (" +
                                std::to_string(count) + " numbers), " +
                                (count > 1 ? "number " + std::to_string(i + 1) + " missing: " : "") + "found " +
                                describe(t));
      }
      switch (parse_number(t.text, out[i])) {
        case NumberParse::kOk: break;
        case NumberParse::kNotFinite:
          return fail_bool(t, "expected a finite number as the " + ordinal(i) + " value of '" +
                                  std::string(key.text) + "', found " + describe(t) +
                                  " (NaN, infinity and overflowing values are not allowed)");
        case NumberParse::kNotANumber:
          return fail_bool(t, "expected a number as the " + ordinal(i) + " value of '" + std::string(key.text) +
                                  "', found " + describe(t));
      }
    }
    pos_ += 1 + count;
    return true;
  }

  void warn_repeat(const Token& key, bool given, SourceLoc first) {
    if (given) {
      diag_.warn(path_, key.loc, "'" + std::string(key.text) + "' given twice in one joint (first at " +
                                      loc_text(first) + "); keeping the last value");
    }
  }

  bool read_vec3(Vec3Field& f) {
    const Token& key = tokens_[pos_];
    double v[3];
    if (!read_numbers(3, v, "x y z")) return false;
    warn_repeat(key, f.given, f.loc);
    f = {true, key.loc, {v[0], v[1], v[2]}};
    return true;
  }

  bool read_property(JointNode& j) {
    const Token& key = tokens_[pos_];
    const std::string_view w = key.text;
    if (w == "offset") return read_vec3(j.offset);
    if (w == "boxmin") return read_vec3(j.boxmin);
    if (w == "boxmax") return read_vec3(j.boxmax);
    if (w == "pose") return read_vec3(j.pose);
    if (w == "orient") {
      double v[9];
      if (!read_numbers(9, v, "a 3x3 matrix row by row")) return false;
      warn_repeat(key, j.orient.given, j.orient.loc);
      j.orient = {true, key.loc, {v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]}};
      return true;
    }
    if (w == "activateDOF") {
      const Token& t = tokens_[pos_ + 1];
      if (t.kind == TokenKind::kWord) {
        for (int d = 0; d < kDofCount; ++d) {
          if (iequals(t.text, kDofNames[d])) {
            j.activated.push_back({static_cast<Dof>(d), key.loc});
            pos_ += 2;
            return true;
          }
        }
      }
      return fail_bool(t, "expected RotX, RotY, RotZ, TransX, TransY or TransZ after 'activateDOF', found " +
                              describe(t));
    }
    for (int d = 0; d < kDofCount; ++d) {
      if (w == kLimitKeywords[d]) {
        double v[2];
        if (!read_numbers(2, v, "min max")) return false;
        warn_repeat(key, j.limits[d].given, j.limits[d].loc);
        j.limits[d] = {true, key.loc, v[0], v[1]};
        return true;
      }
    }
    return fail_bool(key, "internal: unhandled keyword");
  }

  // An unknown word: a keyword from another tool. Skip it with the numbers
  // after it; if it opens a block (`word {` or `word name {`), skip the block.
  bool skip_unknown() {
    return skip_unknown_keyword(tokens_, pos_, path_, diag_, [](std::string_view w) {
      JointType ignored;
      return is_known_property(w) || joint_type_from_word(w, ignored);
    });
  }

  const std::vector<Token>& tokens_;
  const std::string& path_;
  Diagnostics& diag_;
  size_t pos_ = 0;
};

}  // namespace

const char* joint_type_keyword(JointType type) {
  switch (type) {
    case JointType::kBall: return "balljoint";
    case JointType::kHinge: return "hingejoint";
    case JointType::kPrismatic: return "prismaticjoint";
    case JointType::kFixed: return "fixedjoint";
    case JointType::kFree: return "freejoint";
  }
  return "balljoint";
}

std::optional<SkelFile> parse_skel(std::string_view text, const std::string& path, Diagnostics& diag) {
  const std::vector<Token> tokens = tokenize(text, path, diag);
  if (!check_file_kind(tokens, text, FileKind::kSkeleton, path, diag)) return std::nullopt;
  return Parser(tokens, path, diag).run();
}

bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag, size_t max_bytes) {
  std::optional<InputFile> file = InputFile::open(path, diag);
  return file && file->read_all(out, diag, max_bytes);
}

std::optional<SkelFile> parse_skel_file(const std::string& path, Diagnostics& diag) {
  std::string text;
  if (!read_text_file(path, text, diag)) return std::nullopt;
  std::optional<SkelFile> file = parse_skel(text, path, diag);
  if (file) file->source_hash = fnv1a64(text);
  return file;
}

}  // namespace skel
