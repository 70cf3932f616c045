// Generated .skel skeletons (trees, chains, stars) of any size, from a seed.
#include "tracer/cli/generate.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace tracer {
namespace {

// Lines are indented one tab per level of nesting, up to this many, so a
// million-deep chain stays a few hundred bytes a joint.
constexpr int kMaxIndent = 4;

// About the most bytes a joint takes (its lines, its closing brace).
constexpr size_t kBytesPerJoint = 240;

// splitmix64 (Steele, Lea, Flood 2014): a well-mixed 64-bit value of `x`,
// the same on every platform, unlike std:: distributions.
uint64_t splitmix64(uint64_t x) {
  uint64_t z = x + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// One joint to write. Lengths and angles are integers in thousandths (of a
// unit, of a radian): written as exact decimals, they read back ordered as
// they were here, so a pose drawn inside its limits stays inside them.
struct Bone {
  int depth = 0;           // nesting level in the file
  int64_t offset_y = 0;    // the parent's box length: the child sits at its end
  int64_t length = 100;    // the box runs from y = 0 to y = length...
  int64_t half_width = 20; // ...and over [-half_width, half_width] in x and z
  int64_t centre[3] = {0, 0, 0};  // middle of each rotation's limits
  int64_t half_min = 50, half_max = 250;  // half the width of each limit range
};

// Writes "-1.25"-style text of `v` thousandths at `p`, trailing zeros dropped.
char* put_milli(char* p, int64_t v) {
  if (v < 0) {
    *p++ = '-';
    v = -v;
  }
  p = std::to_chars(p, p + 24, v / 1000).ptr;
  const int f = int(v % 1000);
  if (f != 0) {
    const int d1 = f / 100, d2 = f / 10 % 10, d3 = f % 10;
    *p++ = '.';
    *p++ = char('0' + d1);
    if (d2 != 0 || d3 != 0) *p++ = char('0' + d2);
    if (d3 != 0) *p++ = char('0' + d3);
  }
  return p;
}

char* put_text(char* p, const char* s) {
  while (*s) *p++ = *s++;
  return p;
}

char* put_indent(char* p, int depth) {
  for (int i = std::min(depth, kMaxIndent); i > 0; --i) *p++ = '\t';
  return p;
}

// Appends joint `index`'s opening line and properties (its children and
// closing brace come later). Its limits and pose come from `key` and the index.
void append_joint(std::string& out, int64_t index, const Bone& b, uint64_t key) {
  char buf[512];
  char* p = put_indent(buf, b.depth);
  p = put_text(p, "balljoint j");
  p = std::to_chars(p, p + 24, index).ptr;
  p = put_text(p, " {\n");
  auto property = [&](const char* keyword, std::initializer_list<int64_t> values) {
    p = put_indent(p, b.depth + 1);
    p = put_text(p, keyword);
    for (int64_t v : values) {
      *p++ = ' ';
      p = put_milli(p, v);
    }
    *p++ = '\n';
  };
  property("offset", {0, b.offset_y, 0});
  property("boxmin", {-b.half_width, 0, -b.half_width});
  property("boxmax", {b.half_width, b.length, b.half_width});
  static constexpr const char* kLimits[3] = {"rotxlimit", "rotylimit", "rotzlimit"};
  int64_t pose[3];
  for (int a = 0; a < 3; ++a) {
    const uint64_t h = splitmix64(key + uint64_t(index) * 4 + uint64_t(a));
    const int64_t half = b.half_min + int64_t(h % uint64_t(b.half_max - b.half_min + 1));
    pose[a] = b.centre[a] - half + int64_t((h >> 32) % uint64_t(2 * half + 1));
    property(kLimits[a], {b.centre[a] - half, b.centre[a] + half});
  }
  property("pose", {pose[0], pose[1], pose[2]});
  out.append(buf, size_t(p - buf));
}

void append_close(std::string& out, int depth) {
  char buf[16];
  char* p = put_indent(buf, depth);
  *p++ = '}';
  *p++ = '\n';
  out.append(buf, size_t(p - buf));
}

// A fourth hash per joint, for what the shape draws besides limits and pose.
uint64_t extra_hash(uint64_t key, int64_t index) { return splitmix64(key + uint64_t(index) * 4 + 3); }

void append_chain(std::string& out, long long n, uint64_t key) {
  Bone b;
  b.length = 100;
  b.half_width = 25;
  b.half_min = 20;
  b.half_max = 200;
  for (long long i = 0; i < n; ++i) {
    b.depth = int(std::min<long long>(i, kMaxIndent));
    b.offset_y = i == 0 ? 0 : b.length;
    append_joint(out, i, b, key);
  }
  for (long long i = n - 1; i >= 0; --i) append_close(out, int(std::min<long long>(i, kMaxIndent)));
}

void append_star(std::string& out, long long n, uint64_t key) {
  Bone root;
  root.length = 200;
  root.half_width = 100;
  append_joint(out, 0, root, key);
  Bone leaf;
  leaf.depth = 1;
  leaf.offset_y = root.length;
  leaf.length = 300;
  leaf.half_width = 30;
  leaf.half_min = 50;
  leaf.half_max = 150;
  for (long long i = 1; i < n; ++i) {
    // Each leaf points its own way: limits centred on a direction of its own.
    const uint64_t h = extra_hash(key, i);
    leaf.centre[0] = int64_t(h % 3001) - 1500;
    leaf.centre[2] = int64_t((h >> 32) % 6001) - 3000;
    append_joint(out, i, leaf, key);
    append_close(out, 1);
  }
  append_close(out, 0);
}

// A joint of the tree still to write: a spine joint or a bone of a limb of
// `size` joints (itself included), or the closing brace of a joint.
struct TreeItem {
  enum Kind { kSpine, kLimb, kClose } kind = kSpine;
  int depth = 0;
  int spine_index = 0;  // kSpine
  int level = 0;        // kLimb: bones from the spine, for the bone's length
  int segment = 0;      // kLimb: 0 first bone (shoulder), 1 second (elbow), then it branches
  long long size = 0;   // kLimb
  int64_t offset_y = 0;
  int64_t centre[3] = {0, 0, 0};
};

void append_tree(std::string& out, long long n, uint64_t key) {
  // A spine of about log2(n) joints, the rest shared out among its 2·spine limbs.
  int spine = 1;
  while (spine < 62 && (1ll << spine) < n) ++spine;
  spine = int(std::min<long long>(spine, n));
  const long long limb_joints = n - spine, limbs = 2ll * spine;
  auto limb_size = [&](long long t) { return limb_joints / limbs + (t < limb_joints % limbs ? 1 : 0); };
  // Bones shrink by 0.85 a level down to 0.02.
  std::vector<int64_t> length_at_level;
  for (double len = 300; len >= 20; len *= 0.85) length_at_level.push_back(int64_t(len));
  auto bone_length = [&](int level) {
    return level < int(length_at_level.size()) ? length_at_level[size_t(level)] : int64_t{20};
  };
  constexpr int64_t kSpineLength = 250;

  std::vector<TreeItem> stack;
  stack.push_back({});
  long long next = 0;
  while (!stack.empty()) {
    const TreeItem item = stack.back();
    stack.pop_back();
    if (item.kind == TreeItem::kClose) {
      append_close(out, item.depth);
      continue;
    }
    Bone b;
    b.depth = item.depth;
    b.offset_y = item.offset_y;
    std::copy(item.centre, item.centre + 3, b.centre);
    if (item.kind == TreeItem::kSpine) {
      b.length = kSpineLength;
      b.half_width = 80;
      b.half_max = 200;
    } else {
      b.length = bone_length(item.level);
      b.half_width = std::max<int64_t>(5, b.length / 5);
      b.half_max = 300;
    }
    append_joint(out, next++, b, key);
    TreeItem close;
    close.kind = TreeItem::kClose;
    close.depth = item.depth;
    stack.push_back(close);

    // Children, pushed last first so that they are written in order.
    TreeItem child;
    child.kind = TreeItem::kLimb;
    child.depth = item.depth + 1;
    child.offset_y = b.length;
    if (item.kind == TreeItem::kSpine) {
      if (item.spine_index + 1 < spine) {
        TreeItem up;
        up.kind = TreeItem::kSpine;
        up.depth = item.depth + 1;
        up.spine_index = item.spine_index + 1;
        up.offset_y = b.length;
        stack.push_back(up);
      }
      for (int side = 1; side >= 0; --side) {
        child.size = limb_size(2ll * item.spine_index + side);
        if (child.size == 0) continue;
        // Arms out to the left and right, a little forward.
        child.centre[0] = 200;
        child.centre[2] = side == 0 ? 1300 : -1300;
        stack.push_back(child);
      }
      continue;
    }
    const long long rest = item.size - 1;
    if (rest == 0) continue;
    child.level = item.level + 1;
    if (item.segment == 0) {
      // The elbow: one child, bent forward.
      child.segment = 1;
      child.size = rest;
      child.centre[0] = 400;
      stack.push_back(child);
      continue;
    }
    // The hand: up to three smaller limbs fanned out, about z and x in turn.
    const long long branches = std::min<long long>(3, rest);
    for (long long i = branches - 1; i >= 0; --i) {
      child.segment = 0;
      child.size = rest / branches + (i < rest % branches ? 1 : 0);
      const int64_t spread = (2 * i - (branches - 1)) * 350;
      child.centre[0] = item.level % 2 ? spread : 0;
      child.centre[2] = item.level % 2 ? 0 : spread;
      stack.push_back(child);
    }
  }
}

}  // namespace

std::string validate(const GenerateOptions& o) {
  if (o.joints < 1 || o.joints > kMaxGeneratedJoints) {
    return "expected a joint count from 1 to " + std::to_string(kMaxGeneratedJoints) + ", found " +
           std::to_string(o.joints);
  }
  if (o.shape != "tree" && o.shape != "chain" && o.shape != "star") {
    return "expected a shape tree, chain or star, found '" + o.shape + "'";
  }
  return {};
}

std::string generate_skel(const GenerateOptions& o, std::string& error) {
  error = validate(o);
  if (!error.empty()) return {};
  const uint64_t key = splitmix64(0x736B656C72617900ull ^ o.seed);  // "skelray"
  std::string out;
  out.reserve(size_t(o.joints) * kBytesPerJoint);
  if (o.shape == "chain") append_chain(out, o.joints, key);
  else if (o.shape == "star") append_star(out, o.joints, key);
  else append_tree(out, o.joints, key);
  return out;
}

}  // namespace tracer
