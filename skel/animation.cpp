#include "skel/animation.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "skel/parser_support.h"

namespace skel {
namespace {

std::string quoted(std::string_view w) { return "'" + std::string(w) + "'"; }

// The keywords of the format, whatever block they belong to: inside the
// wrong block they are an error (a missing '}'), never an unknown word.
bool is_format_keyword(std::string_view w) {
  return w == "animation" || w == "range" || w == "numchannels" || w == "channel" || w == "extrapolate" ||
         w == "keys";
}

bool extrapolation_from_word(std::string_view w, Extrapolation& out) {
  struct Entry { const char* word; Extrapolation mode; };
  static constexpr Entry kModes[] = {{"constant", Extrapolation::kConstant},
                                     {"linear", Extrapolation::kLinear},
                                     {"cycle", Extrapolation::kCycle},
                                     {"cycle_offset", Extrapolation::kCycleOffset},
                                     {"bounce", Extrapolation::kBounce}};
  for (const Entry& e : kModes) {
    if (w == e.word) {
      out = e.mode;
      return true;
    }
  }
  return false;
}

bool is_whole(double v) { return v >= 0 && std::floor(v) == v; }

// The parser proper: a cursor over the tokens and the kind of block open.
// Blocks nest at most three deep (animation, channel, keys), so the state is
// a small enum, not a stack.
class Parser : TokenParser {
 public:
  Parser(const std::vector<Token>& tokens, const std::string& path, Diagnostics& diag)
      : TokenParser(tokens, path, diag, is_format_keyword) {}

  bool read(Animation& anim) {
    enum class Block { kTop, kAnimation, kChannel } block = Block::kTop;
    bool seen_animation = false;
    SourceLoc animation_loc, animation_close, channel_loc;
    bool range_given = false, numchannels_given = false, extrapolate_given = false, keys_given = false;
    SourceLoc range_loc, numchannels_loc, extrapolate_loc, keys_loc;
    double numchannels = 0;
    while (true) {
      const Token& t = tokens_[pos_];
      if (block == Block::kTop) {
        const bool number = is_number(t);
        if (t.kind == TokenKind::kEnd) {
          if (!seen_animation) return fail(t, "expected an 'animation { ... }' block, found end of file");
          break;
        }
        if (seen_animation && (t.kind != TokenKind::kWord || number || is_format_keyword(t.text))) {
          return fail(t, "expected end of file after the animation block closed at " + loc_text(animation_close) +
                             ", found " + describe(t));
        }
        if (t.kind != TokenKind::kWord || number || (is_format_keyword(t.text) && t.text != "animation")) {
          return fail(t, "expected 'animation {', found " + std::string(number ? "number " : "") + describe(t));
        }
        if (t.text != "animation") {
          if (!skip_unknown()) return false;
          continue;
        }
        if (!expect_open_brace(1, "animation")) return false;
        seen_animation = true;
        animation_loc = t.loc;
        block = Block::kAnimation;
        continue;
      }
      if (block == Block::kAnimation) {
        if (t.kind == TokenKind::kEnd) {
          return fail(t, "expected '}' to close 'animation' opened at " + loc_text(animation_loc) +
                             ", found end of file");
        }
        if (t.kind == TokenKind::kCloseBrace) {
          if (numchannels_given && numchannels != static_cast<double>(anim.channels.size())) {
            warn(numchannels_loc, "'numchannels " + fmt(numchannels) + "' but the animation has " +
                                      std::to_string(anim.channels.size()) + " channel blocks; using the blocks");
          }
          animation_close = t.loc;
          block = Block::kTop;
          ++pos_;
          continue;
        }
        if (t.text == "range") {
          double v[2];
          if (!read_numbers(2, v, "T0 T1")) return false;
          warn_repeat(t, range_given, range_loc);
          range_given = true;
          range_loc = t.loc;
          anim.range_start = v[0];
          anim.range_end = v[1];
          if (v[0] > v[1]) warn(t.loc, "range ends before it starts");
          continue;
        }
        if (t.text == "numchannels") {
          const Token& count = tokens_[pos_ + 1];
          if (!read_numbers(1, &numchannels, "N")) return false;
          if (!is_whole(numchannels)) {
            return fail(count, "expected a whole number of channels after 'numchannels', found " + describe(count));
          }
          warn_repeat(t, numchannels_given, numchannels_loc);
          numchannels_given = true;
          numchannels_loc = t.loc;
          continue;
        }
        if (t.text == "channel") {
          if (!open_channel(anim)) return false;
          channel_loc = t.loc;
          extrapolate_given = keys_given = false;
          block = Block::kChannel;
          continue;
        }
        if (is_format_keyword(t.text)) {
          return fail(t, "expected 'range', 'numchannels', 'channel' or '}', found " + describe(t) +
                             " outside any channel");
        }
        if (!skip_unknown_or_fail("'range', 'numchannels', 'channel' or '}'")) return false;
        continue;
      }
      // Inside a channel.
      Channel& ch = anim.channels.back();
      if (t.kind == TokenKind::kEnd) {
        return fail(t, "expected '}' to close the channel opened at " + loc_text(channel_loc) + ", found end of file");
      }
      if (t.kind == TokenKind::kCloseBrace) {
        block = Block::kAnimation;
        ++pos_;
        continue;
      }
      if (t.text == "extrapolate") {
        Extrapolation modes[2];
        for (int i = 0; i < 2; ++i) {
          const Token& w = tokens_[pos_ + 1 + i];
          if (w.kind != TokenKind::kWord || !extrapolation_from_word(w.text, modes[i])) {
            return fail(w, std::string("expected an extrapolation mode (constant, linear, cycle, cycle_offset or "
                                       "bounce) for ") +
                               (i == 0 ? "before the keys" : "after the keys") + " after 'extrapolate', found " +
                               describe(w));
          }
        }
        warn_repeat(t, extrapolate_given, extrapolate_loc);
        extrapolate_given = true;
        extrapolate_loc = t.loc;
        ch.before = modes[0];
        ch.after = modes[1];
        pos_ += 3;
        continue;
      }
      if (t.text == "keys") {
        warn_repeat(t, keys_given, keys_loc);
        keys_given = true;
        keys_loc = t.loc;
        if (!read_keys(ch)) return false;
        continue;
      }
      if (is_format_keyword(t.text)) {
        return fail(t, "expected 'extrapolate', 'keys' or '}', found " + describe(t) +
                           " inside the channel opened at " + loc_text(channel_loc) + " (missing '}'?)");
      }
      if (!skip_unknown_or_fail("'extrapolate', 'keys' or '}'")) return false;
    }
    return true;
  }

 private:
  static std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }

  void warn_repeat(const Token& key, bool given, SourceLoc first) {
    if (given) {
      warn(key.loc, quoted(key.text) + " given twice in one block (first at " + loc_text(first) +
                        "); keeping the last");
    }
  }

  // Reads `count` numbers after the keyword at pos_, advancing past them.
  bool read_numbers(int count, double* out, const char* what) {
    const Token& key = tokens_[pos_];
    static const char* kOrdinal[] = {"first", "second", "third"};
    for (int i = 0; i < count; ++i) {
      const std::string name = count > 1 ? std::string("the ") + kOrdinal[i] + " value of '" + std::string(key.text) +
                                               "' (" + what + ")"
                                         : std::string("the value of '") + std::string(key.text) + "' (" + what + ")";
      if (!read_number(tokens_[pos_ + 1 + i], out[i], name)) return false;
    }
    pos_ += 1 + count;
    return true;
  }

  // `channel [INDEX] {`: appends a channel, warning if INDEX is not its place.
  bool open_channel(Animation& anim) {
    const Token& key = tokens_[pos_];
    const size_t place = anim.channels.size();
    std::string_view index_text;
    const Token& next = tokens_[pos_ + 1];
    if (next.kind == TokenKind::kWord) {
      double index;
      const NumberParse p = parse_number(next.text, index);
      if (p != NumberParse::kOk || !is_whole(index)) {
        return fail(next, "expected a channel index (a whole number) or '{' after 'channel', found " +
                              describe(next));
      }
      if (index != static_cast<double>(place)) {
        warn(next.loc, "channel numbered " + std::string(next.text) + " is channel block " + std::to_string(place) +
                           " (counting from 0); channels are used in file order");
      }
      index_text = next.text;
      ++pos_;
    }
    if (!expect_open_brace(1, "channel", index_text)) return false;
    Channel ch;
    ch.loc = key.loc;
    anim.channels.push_back(std::move(ch));
    return true;
  }

  // `TIME` or `VALUE` of a key, or a tangent rule.
  bool read_tangent(const Token& t, Tangent& out, const std::string& what) {
    if (t.kind == TokenKind::kWord) {
      if (t.text == "flat") { out = {TangentRule::kFlat, 0}; return true; }
      if (t.text == "linear") { out = {TangentRule::kLinear, 0}; return true; }
      if (t.text == "smooth") { out = {TangentRule::kSmooth, 0}; return true; }
      double slope;
      switch (parse_number(t.text, slope)) {
        case NumberParse::kOk: out = {TangentRule::kExplicit, slope}; return true;
        case NumberParse::kNotFinite:
          return fail(t, "expected a finite slope as " + what + ", found " + describe(t) +
                             " (NaN, infinity and overflowing values are not allowed)");
        case NumberParse::kNotANumber: break;
      }
    }
    return fail(t, "expected a tangent rule (flat, linear, smooth or a slope) as " + what + ", found " +
                       describe(t));
  }

  // `keys K { TIME VALUE IN OUT ... }`. K is checked against the keys
  // actually read, never used to size anything.
  bool read_keys(Channel& ch) {
    const Token& key = tokens_[pos_];
    const Token& count_token = tokens_[pos_ + 1];
    double declared;
    if (!read_number(count_token, declared, "the number of keys after 'keys'")) return false;
    if (!is_whole(declared)) {
      return fail(count_token, "expected a whole number of keys after 'keys', found " + describe(count_token));
    }
    const std::string label = "'keys " + std::string(count_token.text) + "'";
    ++pos_;
    if (!expect_open_brace(1, "keys", count_token.text)) return false;
    const SourceLoc open_loc = key.loc;
    std::vector<Key> keys;
    const Token* previous_time = nullptr;
    while (true) {
      const Token& t = tokens_[pos_];
      const std::string n_read = std::to_string(keys.size());
      if (t.kind == TokenKind::kCloseBrace) {
        if (static_cast<double>(keys.size()) != declared) {
          return fail(t, label + " block opened at " + loc_text(open_loc) + " holds " + n_read + " key" +
                             (keys.size() == 1 ? "" : "s") + ", not " + std::string(count_token.text) +
                             ": expected " + (static_cast<double>(keys.size()) < declared ? "another key" : "'}'") +
                             ", found '}'");
        }
        ++pos_;
        break;
      }
      if (t.kind == TokenKind::kEnd) {
        return fail(t, "expected '}' to close the " + label + " block opened at " + loc_text(open_loc) + " (" +
                           n_read + " keys read), found end of file");
      }
      if (t.kind == TokenKind::kOpenBrace) {
        return fail(t, "expected a key (TIME VALUE TANGENT_IN TANGENT_OUT) or '}', found '{'");
      }
      if (static_cast<double>(keys.size()) >= declared && !is_number(t)) {
        return fail(t, "expected '}' to close the " + label + " block opened at " + loc_text(open_loc) +
                           " after its " + n_read + " keys, found " + describe(t));
      }
      if (static_cast<double>(keys.size()) >= declared) {
        // More keys than declared: count them (four words each) to say how many.
        size_t words = 0;
        while (tokens_[pos_ + words].kind == TokenKind::kWord) ++words;
        const std::string held = words % 4 == 0 ? std::to_string(keys.size() + words / 4)
                                                : "more than " + std::string(count_token.text);
        return fail(t, "expected '}' after " + std::string(count_token.text) + " keys (" + label +
                           " block opened at " + loc_text(open_loc) + "), found " + describe(t) +
                           ": the block holds " + held + " keys, not " + std::string(count_token.text));
      }
      const std::string which = "key " + std::to_string(keys.size() + 1);
      Key k;
      const Token& time = tokens_[pos_];
      if (!read_number(time, k.time, "the time of " + which)) return false;
      if (!read_number(tokens_[pos_ + 1], k.value, "the value of " + which)) return false;
      if (!read_tangent(tokens_[pos_ + 2], k.in, "the in-tangent of " + which)) return false;
      if (!read_tangent(tokens_[pos_ + 3], k.out, "the out-tangent of " + which)) return false;
      if (previous_time && !(k.time > keys.back().time)) {
        return fail(time, "expected key times in increasing order, found time " + describe(time) + " of " +
                              which + " after time " + describe(*previous_time) + " of key " +
                              std::to_string(keys.size()));
      }
      previous_time = &time;
      keys.push_back(k);
      pos_ += 4;
    }
    ch.keys = std::move(keys);
    return true;
  }
};

// Slope of the straight line between keys a and b (0 if they share a time,
// which the parser rules out but a hand-built channel might not).
double segment_slope(const Key& a, const Key& b) {
  const double dt = b.time - a.time;
  return dt > 0 ? (b.value - a.value) / dt : 0.0;
}

// The slope of key i on one side (`out` = towards the next key). `linear`
// takes the segment on that side, or the one segment of an end key;
// `smooth` the line from the previous to the next key, or that one segment.
double key_slope(const std::vector<Key>& keys, size_t i, bool out) {
  const Tangent& tan = out ? keys[i].out : keys[i].in;
  const size_t n = keys.size();
  switch (tan.rule) {
    case TangentRule::kFlat: return 0.0;
    case TangentRule::kExplicit: return tan.slope;
    case TangentRule::kSmooth:
      if (i > 0 && i + 1 < n) return segment_slope(keys[i - 1], keys[i + 1]);
      [[fallthrough]];
    case TangentRule::kLinear:
      if (n < 2) return 0.0;
      if (out) return i + 1 < n ? segment_slope(keys[i], keys[i + 1]) : segment_slope(keys[i - 1], keys[i]);
      return i > 0 ? segment_slope(keys[i - 1], keys[i]) : segment_slope(keys[i], keys[i + 1]);
  }
  return 0.0;
}

// The curve at t in [first, last] (clamped into it): Hermite on its segment.
double evaluate_inside(const std::vector<Key>& keys, double t) {
  const size_t n = keys.size();
  if (t <= keys.front().time) return keys.front().value;
  if (t >= keys.back().time) return keys.back().value;
  const auto it = std::upper_bound(keys.begin(), keys.end(), t, [](double x, const Key& k) { return x < k.time; });
  const size_t i = std::min(static_cast<size_t>(it - keys.begin()), n - 1) - 1;
  const Key& a = keys[i];
  const Key& b = keys[i + 1];
  const double h = b.time - a.time;
  if (!(h > 0)) return a.value;
  const double s = (t - a.time) / h;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  return h00 * a.value + h10 * h * key_slope(keys, i, true) + h01 * b.value + h11 * h * key_slope(keys, i + 1, false);
}

}  // namespace

std::optional<Animation> parse_anim(std::string_view text, const std::string& path, Diagnostics& diag) {
  return parse_tokens<Parser, Animation>(text, path, FileKind::kAnimation, diag);
}

std::optional<Animation> load_animation(const std::string& path, const LoadOptions& options, Diagnostics& diag) {
  return load_text_file(path, options.strict, diag, parse_anim);
}

double evaluate_channel(const Channel& channel, double t) {
  const std::vector<Key>& keys = channel.keys;
  if (keys.empty()) return 0.0;
  const Key& first = keys.front();
  const Key& last = keys.back();
  if (std::isnan(t) || keys.size() == 1) return first.value;
  // Overflow can reach the curve between keys too (slopes of ±1e308 values):
  // every path ends in finite().
  auto finite = [&](double v) {
    if (std::isnan(v)) return first.value;
    if (std::isinf(v)) return std::copysign(DBL_MAX, v);
    return v;
  };
  if (t >= first.time && t <= last.time) return finite(evaluate_inside(keys, t));

  const bool before = t < first.time;
  const Extrapolation mode = before ? channel.before : channel.after;
  const double period = last.time - first.time;
  double result = before ? first.value : last.value;
  if (mode == Extrapolation::kLinear) {
    const double slope = before ? key_slope(keys, 0, false) : key_slope(keys, keys.size() - 1, true);
    result += slope * (t - (before ? first.time : last.time));
  } else if (mode != Extrapolation::kConstant && period > 0 && std::isfinite(period)) {
    // Repeat r covers [first + r·P, first + (r+1)·P): fmod keeps the phase
    // exact even for huge |t|, and r comes from the exact remainder.
    const double u = t - first.time;
    double phase = std::fmod(u, period);
    if (phase < 0) phase += period;
    if (phase >= period) phase = 0;  // a tiny negative remainder rounded up
    const double repeat = std::round((u - phase) / period);
    if (mode == Extrapolation::kBounce && std::fmod(std::fabs(repeat), 2.0) == 1.0) phase = period - phase;
    result = evaluate_inside(keys, first.time + phase);
    if (mode == Extrapolation::kCycleOffset) result += repeat * (last.value - first.value);
  }
  // Far enough out, linear and cycle_offset overflow: stay finite.
  return finite(result);
}

void sample_motion(const SampledMotion& motion, double t, Pose& pose) {
  const size_t n = motion.targets.size();
  if (motion.frame_count == 0 || n == 0) return;
  const double last = double(motion.frame_count - 1);
  double u = t / motion.frame_time;
  if (!(u > 0)) u = 0;  // NaN too
  if (u > last) u = last;
  if (std::abs(u - std::round(u)) <= kFrameSnap) u = std::round(u);
  const size_t i = std::min(size_t(u), motion.frame_count - 1);
  const double s = u - double(i);
  const double* a = &motion.values[i * n];
  for (size_t k = 0; k < n; ++k) {
    const ChannelTarget& target = motion.targets[k];
    double v = a[k];
    if (s > 0) {
      double d = a[k + n] - v;
      if (target.dof < kTransX) d = std::remainder(d, 6.283185307179586);  // 2π
      v += s * d;
    }
    pose.dofs[size_t(target.joint)][target.dof] = v;
  }
}

std::string check_animation(const Animation& animation, const Skeleton& skeleton) {
  const size_t joints = skeleton.joints.size();
  if (animation.sampled) {
    for (const ChannelTarget& target : animation.sampled->targets)
      if (target.joint < 0 || size_t(target.joint) >= joints)
        return "the motion drives joint " + std::to_string(target.joint) + ", skeleton '" + skeleton.source +
               "' has " + std::to_string(joints) + " joints";
    return {};
  }
  const size_t needed = 3 + 3 * joints;
  if (animation.channels.size() == needed) return {};
  return "animation has " + std::to_string(animation.channels.size()) + " channels, skeleton '" + skeleton.source +
         "' with " + std::to_string(joints) + " joints needs 3 + 3*" + std::to_string(joints) + " = " +
         std::to_string(needed);
}

void sample_animation_unclamped(const Animation& animation, double t, const Skeleton& skeleton, Pose& pose) {
  if (animation.sampled) {
    sample_motion(*animation.sampled, t, pose);
    return;
  }
  const std::vector<Channel>& ch = animation.channels;
  if (skeleton.joints.empty()) return;
  for (int a = 0; a < 3 && a < static_cast<int>(ch.size()); ++a) pose.root_offset[a] = evaluate_channel(ch[size_t(a)], t);
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const int base = skeleton.joints[j].type == JointType::kPrismatic ? kTransX : kRotX;
    for (int a = 0; a < 3; ++a) {
      const size_t c = 3 + 3 * j + size_t(a);
      if (c >= ch.size()) return;
      pose.dofs[j][size_t(base + a)] = evaluate_channel(ch[c], t);
    }
  }
}

void sample_animation(const Animation& animation, double t, const Skeleton& skeleton, Pose& pose) {
  sample_animation_unclamped(animation, t, skeleton, pose);
  // The DOFs no channel drives were inside their limits already.
  clamp_pose(skeleton, pose);
}

}  // namespace skel
