// The BVH parser: tokens to the joints as written and the frames' numbers, with source locations.
#include "skel/bvh_parser.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "skel/parser_support.h"

namespace skel {
namespace {

constexpr BvhChannel kChannels[] = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition,
                                    BvhChannel::kXrotation, BvhChannel::kYrotation, BvhChannel::kZrotation};

bool is_format_keyword(std::string_view w) {
  return w == "HIERARCHY" || w == "ROOT" || w == "JOINT" || w == "End" || w == "OFFSET" || w == "CHANNELS" ||
         w == "MOTION" || w == "Frames:" || w == "Frame";
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

bool channel_from_word(std::string_view w, BvhChannel& out) {
  for (BvhChannel c : kChannels) {
    if (iequals(w, bvh_channel_name(c))) {
      out = c;
      return true;
    }
  }
  return false;
}

bool is_whole(double v) { return v >= 0 && std::floor(v) == v; }

// A whole count as digits ("101", "1000000000000").
std::string count_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 1e15 ? "%.0f" : "%g", v);
  return buf;
}

// The parser proper: a cursor over the tokens and a stack of open joints.
class Parser : TokenParser {
 public:
  Parser(const std::vector<Token>& tokens, const std::string& path, Diagnostics& diag)
      : TokenParser(tokens, path, diag, is_format_keyword) {}

  bool read(BvhFile& file) {
    const Token& first = tokens_[pos_];
    if (first.kind != TokenKind::kWord || first.text != "HIERARCHY")
      return fail(first, "expected 'HIERARCHY' to open a BVH file, found " + describe(first));
    ++pos_;
    return read_hierarchy(file) && read_motion(file);
  }

 private:
  std::string label(const BvhJoint& j) const { return "'" + j.name + "'"; }

  // ROOT and JOINT blocks up to MOTION.
  bool read_hierarchy(BvhFile& file) {
    std::vector<int> open;       // the joints whose '}' is still to come
    std::vector<SourceLoc> offsets;  // where each joint's OFFSET was read (line 0: not yet)
    std::vector<SourceLoc> channel_lines;
    while (true) {
      const Token& t = tokens_[pos_];
      if (t.kind == TokenKind::kEnd) {
        if (!open.empty()) {
          const BvhJoint& j = file.joints[size_t(open.back())];
          return fail(t, "expected '}' to close joint " + label(j) + " opened at " + loc_text(j.loc) +
                             ", found end of file");
        }
        if (file.joints.empty()) return fail(t, "expected 'ROOT NAME {', found end of file");
        return fail(t, "expected 'MOTION' after the hierarchy, found end of file");
      }
      if (open.empty()) {
        if (t.kind == TokenKind::kWord && t.text == "MOTION") {
          if (file.joints.empty()) return fail(t, "expected 'ROOT NAME {' before 'MOTION', found 'MOTION'");
          ++pos_;
          return true;
        }
        if (t.kind != TokenKind::kWord || t.text != "ROOT") {
          return fail(t, std::string(file.joints.empty() ? "expected 'ROOT NAME {'" : "expected 'ROOT' or 'MOTION'") +
                             ", found " + describe(t));
        }
        if (!open_joint(file, -1)) return false;
        open.push_back(int(file.joints.size()) - 1);
        offsets.push_back({0, 0});
        channel_lines.push_back({0, 0});
        continue;
      }
      BvhJoint& joint = file.joints[size_t(open.back())];
      const size_t here = size_t(open.back());
      if (t.kind == TokenKind::kCloseBrace) {
        if (offsets[here].line == 0)
          return fail(t, "expected 'OFFSET X Y Z' in joint " + label(joint) + " opened at " + loc_text(joint.loc) +
                             ", found '}'");
        open.pop_back();
        ++pos_;
        continue;
      }
      if (t.kind == TokenKind::kWord && t.text == "OFFSET") {
        if (offsets[here].line != 0)
          return fail(t, "expected one OFFSET in joint " + label(joint) + ", found a second (the first at " +
                             loc_text(offsets[here]) + ")");
        offsets[here] = t.loc;
        double v[3];
        if (!read_numbers(3, v, "OFFSET")) return false;
        joint.offset = {v[0], v[1], v[2]};
        continue;
      }
      if (t.kind == TokenKind::kWord && t.text == "CHANNELS") {
        if (channel_lines[here].line != 0)
          return fail(t, "expected one CHANNELS line in joint " + label(joint) + ", found a second (the first at " +
                             loc_text(channel_lines[here]) + ")");
        channel_lines[here] = t.loc;
        if (!read_channels(joint)) return false;
        file.channel_count += joint.channels.size();
        continue;
      }
      if (t.kind == TokenKind::kWord && t.text == "JOINT") {
        if (!open_joint(file, open.back())) return false;
        open.push_back(int(file.joints.size()) - 1);
        offsets.push_back({0, 0});
        channel_lines.push_back({0, 0});
        continue;
      }
      if (t.kind == TokenKind::kWord && t.text == "End") {
        if (!read_end_site(file.joints[here])) return false;
        continue;
      }
      return fail(t, "expected 'OFFSET', 'CHANNELS', 'JOINT', 'End Site' or '}' in joint " + label(joint) +
                         " opened at " + loc_text(joint.loc) + ", found " + describe(t));
    }
  }

  // `ROOT NAME {` or `JOINT NAME {`: the name is every word up to the brace
  // on the keyword's line (some files put spaces in names).
  bool open_joint(BvhFile& file, int parent) {
    const Token& key = tokens_[pos_];
    BvhJoint j;
    j.loc = key.loc;
    j.parent = parent;
    ++pos_;
    while (tokens_[pos_].kind == TokenKind::kWord && tokens_[pos_].loc.line == key.loc.line) {
      if (!j.name.empty()) j.name += ' ';
      j.name += tokens_[pos_].text;
      ++pos_;
    }
    if (j.name.empty()) return fail(tokens_[pos_], "expected a joint name after '" + std::string(key.text) + "', found " +
                                                       describe(tokens_[pos_]));
    if (!expect_open_brace(0, key.text, j.name)) return false;
    file.joints.push_back(std::move(j));
    return true;
  }

  // `End Site { OFFSET X Y Z }`.
  bool read_end_site(BvhJoint& joint) {
    const Token& end = tokens_[pos_];
    const Token& site = tokens_[pos_ + 1];
    if (site.kind != TokenKind::kWord || site.text != "Site")
      return fail(site, "expected 'Site' after 'End', found " + describe(site));
    if (joint.end_site)
      return fail(end, "expected one End Site in joint " + label(joint) + ", found a second");
    ++pos_;
    if (!expect_open_brace(1, "End Site")) return false;
    const Token& key = tokens_[pos_];
    if (key.kind != TokenKind::kWord || key.text != "OFFSET")
      return fail(key, "expected 'OFFSET X Y Z' in the End Site opened at " + loc_text(end.loc) + ", found " +
                           describe(key));
    double v[3];
    if (!read_numbers(3, v, "OFFSET")) return false;
    const Token& close = tokens_[pos_];
    if (close.kind != TokenKind::kCloseBrace)
      return fail(close, "expected '}' to close the End Site opened at " + loc_text(end.loc) + ", found " +
                             describe(close));
    ++pos_;
    joint.end_site = glm::dvec3(v[0], v[1], v[2]);
    return true;
  }

  // `CHANNELS N NAME...`, N from 0 to 6, each name once.
  bool read_channels(BvhJoint& joint) {
    const Token& count_token = tokens_[pos_ + 1];
    double count;
    if (!read_number(count_token, count, "the number of channels after 'CHANNELS'")) return false;
    if (!is_whole(count) || count > 6)
      return fail(count_token, "expected a channel count from 0 to 6 after 'CHANNELS', found " + describe(count_token));
    pos_ += 2;
    SourceLoc seen[6];
    for (SourceLoc& l : seen) l = {0, 0};  // line 0: not listed yet
    for (int i = 0; i < int(count); ++i) {
      const Token& t = tokens_[pos_];
      BvhChannel c;
      if (t.kind != TokenKind::kWord || !channel_from_word(t.text, c)) {
        return fail(t, "expected a channel name (Xposition, Yposition, Zposition, Xrotation, Yrotation or "
                       "Zrotation) as channel " + std::to_string(i + 1) + " of " + std::string(count_token.text) +
                           " of joint " + label(joint) + ", found " + describe(t));
      }
      if (seen[int(c)].line != 0)
        return fail(t, "expected each channel once in joint " + label(joint) + ", found " + describe(t) +
                           " again (first at " + loc_text(seen[int(c)]) + ")");
      seen[int(c)] = t.loc;
      joint.channels.push_back(c);
      ++pos_;
    }
    return true;
  }

  // Reads the 3 numbers after the keyword at pos_, advancing past them.
  bool read_numbers(int count, double* out, const char* key) {
    static const char* kOrdinal[] = {"first", "second", "third"};
    for (int i = 0; i < count; ++i) {
      if (!read_number(tokens_[pos_ + 1 + size_t(i)], out[i],
                       std::string("the ") + kOrdinal[i] + " value of '" + key + "' (X Y Z)"))
        return false;
    }
    pos_ += 1 + size_t(count);
    return true;
  }

  // A count after `Frames:` or a time after `Frame Time:`, glued to the
  // colon or not ("Frames: 10", "Frames:10").
  bool read_header_number(std::string_view glued_key, const std::string& what, double& out, const Token*& where) {
    const Token& key = tokens_[pos_];
    if (key.text.size() > glued_key.size()) {
      Token rest = key;
      rest.text = key.text.substr(glued_key.size());
      rest.loc.column += int(glued_key.size());
      where = &key;
      ++pos_;
      return read_number(rest, out, what);
    }
    where = &tokens_[pos_ + 1];
    if (!read_number(*where, out, what)) return false;
    pos_ += 2;
    return true;
  }

  static bool starts_with(std::string_view w, std::string_view prefix) { return w.substr(0, prefix.size()) == prefix; }

  bool read_motion(BvhFile& file) {
    const Token& frames_key = tokens_[pos_];
    if (frames_key.kind != TokenKind::kWord || !starts_with(frames_key.text, "Frames:"))
      return fail(frames_key, "expected 'Frames: N' after 'MOTION', found " + describe(frames_key));
    double frames;
    const Token* frames_token;
    if (!read_header_number("Frames:", "the number of frames after 'Frames:'", frames, frames_token)) return false;
    if (!is_whole(frames))
      return fail(*frames_token, "expected a whole number of frames after 'Frames:', found " + describe(*frames_token));
    const Token& frame_key = tokens_[pos_];
    const Token& time_key = tokens_[pos_ + (frame_key.kind == TokenKind::kEnd ? 0 : 1)];
    if (frame_key.kind != TokenKind::kWord || frame_key.text != "Frame" || time_key.kind != TokenKind::kWord ||
        !starts_with(time_key.text, "Time:"))
      return fail(frame_key, "expected 'Frame Time: SECONDS' after 'Frames:', found " + describe(frame_key));
    ++pos_;
    double frame_time;
    const Token* time_token;
    if (!read_header_number("Time:", "the frame time after 'Frame Time:'", frame_time, time_token)) return false;
    if (!(frame_time > 0))
      return fail(*time_token, "expected a positive frame time (seconds) after 'Frame Time:', found " +
                                   describe(*time_token));
    file.frame_time = frame_time;
    const size_t n = file.channel_count;
    // Never sized by the count: at most the numbers the file holds.
    const size_t numbers_left = tokens_.size() - 1 - pos_;
    if (n > 0) file.values.reserve(std::min(numbers_left / n, size_t(std::min(frames, 1e15))) * n);
    if (frames == 0) warn(frames_token->loc, "'Frames: 0': no motion; the skeleton stands at its OFFSETs");
    size_t read = 0;
    while (double(read) < frames) {
      const Token& t = tokens_[pos_];
      if (t.kind == TokenKind::kEnd || n == 0) {
        if (n == 0) break;  // no channels: a frame is an empty line
        return fail(t, "expected " + count_text(frames) + " frames ('Frames:' at " +
                           loc_text(frames_key.loc) + "), found " + std::to_string(read) +
                           ": the file ends");
      }
      const int line = t.loc.line;
      size_t k = 0;
      while (k < n && tokens_[pos_].loc.line == line && tokens_[pos_].kind != TokenKind::kEnd) {
        const Token& v = tokens_[pos_];
        double value;
        const NumberParse p = v.kind == TokenKind::kWord ? parse_number(v.text, value) : NumberParse::kNotANumber;
        if (p != NumberParse::kOk)
          return number_error(v, p, "value " + std::to_string(k + 1) + " of frame " + std::to_string(read));
        file.values.push_back(value);
        ++k;
        ++pos_;
      }
      if (k < n)
        return fail(t, "expected " + std::to_string(n) + " numbers in frame " + std::to_string(read) + " (line " +
                           std::to_string(line) + "), found " + std::to_string(k));
      if (tokens_[pos_].kind != TokenKind::kEnd && tokens_[pos_].loc.line == line) {
        size_t more = 0;
        while (tokens_[pos_ + more].kind != TokenKind::kEnd && tokens_[pos_ + more].loc.line == line) ++more;
        return fail(tokens_[pos_], "expected " + std::to_string(n) + " numbers in frame " + std::to_string(read) +
                                       " (line " + std::to_string(line) + "), found " + std::to_string(n + more));
      }
      ++read;
    }
    file.frame_count = read;
    if (tokens_[pos_].kind != TokenKind::kEnd) {
      size_t lines = 0;
      int last_line = 0;
      for (size_t p = pos_; tokens_[p].kind != TokenKind::kEnd; ++p) {
        if (tokens_[p].loc.line != last_line) ++lines;
        last_line = tokens_[p].loc.line;
      }
      warn(tokens_[pos_].loc, std::to_string(lines) + " line" + (lines == 1 ? "" : "s") + " after the " +
                                  std::to_string(read) + " frames 'Frames:' declares (at " +
                                  loc_text(frames_key.loc) + "); ignored");
    }
    return true;
  }
};

}  // namespace

const char* bvh_channel_name(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::kXposition: return "Xposition";
    case BvhChannel::kYposition: return "Yposition";
    case BvhChannel::kZposition: return "Zposition";
    case BvhChannel::kXrotation: return "Xrotation";
    case BvhChannel::kYrotation: return "Yrotation";
    case BvhChannel::kZrotation: return "Zrotation";
  }
  return "Xrotation";
}

std::optional<BvhFile> parse_bvh(std::string_view text, const std::string& path, Diagnostics& diag) {
  return parse_tokens<Parser, BvhFile>(text, path, FileKind::kBvh, diag);
}

}  // namespace skel
