// The .skel parser: tokens to the parse tree, as written, with source locations.
#include "skel/skel_parser.h"

#include "skel/parser_support.h"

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

bool is_known_property(std::string_view w) {
  if (w == "offset" || w == "boxmin" || w == "boxmax" || w == "pose" || w == "activateDOF" || w == "orient")
    return true;
  for (const char* k : kLimitKeywords) {
    if (w == k) return true;
  }
  return false;
}

// Whether `w` is a keyword of the format: a joint type or a property.
bool is_format_keyword(std::string_view w) {
  JointType ignored;
  return is_known_property(w) || joint_type_from_word(w, ignored);
}

// The parser proper: a cursor over the tokens and a stack of open joints.
class Parser : TokenParser {
 public:
  Parser(const std::vector<Token>& tokens, const std::string& path, Diagnostics& diag)
      : TokenParser(tokens, path, diag, is_format_keyword) {}

  bool read(SkelFile& file) {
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
      JointType type;
      if (joint_type_from_word(t.text, type)) {
        if (!open_joint(file, type, open.empty() ? -1 : open.back())) return false;
        open.push_back(static_cast<int>(file.joints.size()) - 1);
        continue;
      }
      if (open.empty()) {
        if (is_known_property(t.text)) {
          return fail(t, "expected a joint keyword such as 'balljoint', found property " + describe(t) +
                             " outside any joint");
        }
        if (!skip_unknown_or_fail("a joint keyword such as 'balljoint'", "")) return false;
        continue;
      }
      if (is_known_property(t.text)) {
        if (!read_property(file.joints[open.back()])) return false;
        continue;
      }
      if (!skip_unknown_or_fail("a keyword, a joint or '}'")) return false;
    }
    if (file.joints.empty()) {
      return fail(tokens_[pos_], "expected at least one joint ('balljoint NAME { ... }'), found none");
    }
    return true;
  }

 private:
  static std::string label(const JointNode& j) { return j.name.empty() ? "(unnamed)" : "'" + j.name + "'"; }

  // `TYPE [NAME] {`
  bool open_joint(SkelFile& file, JointType type, int parent) {
    JointNode node;
    node.type = type;
    node.loc = tokens_[pos_].loc;
    node.parent = parent;
    ++pos_;
    if (tokens_[pos_].kind == TokenKind::kWord) {
      node.name = std::string(tokens_[pos_].text);
      ++pos_;
    }
    if (!expect_open_brace(0, joint_type_keyword(type), node.name)) return false;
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
        return fail(t, "expected " + std::string(what) + " after '" + std::string(key.text) + "' (" +
                           std::to_string(count) + " numbers), " +
                           (count > 1 ? "number " + std::to_string(i + 1) + " missing: " : "") + "found " +
                           describe(t));
      }
      const NumberParse result = parse_number(t.text, out[i]);
      if (result != NumberParse::kOk)
        return number_error(t, result, "the " + ordinal(i) + " value of '" + std::string(key.text) + "'");
    }
    pos_ += 1 + count;
    return true;
  }

  void warn_repeat(const Token& key, bool given, SourceLoc first) {
    if (given) {
      warn(key.loc, "'" + std::string(key.text) + "' given twice in one joint (first at " + loc_text(first) +
                        "); keeping the last value");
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
      return fail(t, "expected RotX, RotY, RotZ, TransX, TransY or TransZ after 'activateDOF', found " +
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
    return fail(key, "internal: unhandled keyword");
  }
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
  return parse_tokens<Parser, SkelFile>(text, path, FileKind::kSkeleton, diag);
}

std::optional<SkelFile> parse_skel_file(const std::string& path, Diagnostics& diag) {
  return parse_text_file(path, diag, parse_skel);
}

}  // namespace skel
