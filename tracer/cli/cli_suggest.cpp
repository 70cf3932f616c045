// "did you mean ...?": the nearest known name by edit distance.
#include "tracer/cli/cli_suggest.h"

#include <algorithm>
#include <limits>

namespace tracer {

size_t edit_distance(std::string_view a, std::string_view b) {
  // Three rows of the dynamic programme: the swap looks two rows back.
  std::vector<size_t> before(b.size() + 1), previous(b.size() + 1), current(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        current[j] = std::min(current[j], before[j - 2] + 1);
    }
    std::swap(before, previous);
    std::swap(previous, current);
  }
  return previous[b.size()];
}

std::string nearest_name(std::string_view typed, const std::vector<std::string>& known) {
  if (typed.empty()) return {};
  const std::string* prefix_of = nullptr;
  int prefixes = 0;
  for (const std::string& k : known) {
    if (k.size() > typed.size() && k.compare(0, typed.size(), typed) == 0) {
      prefix_of = &k;
      ++prefixes;
    }
  }
  if (prefixes == 1) return *prefix_of;
  const std::string* best = nullptr;
  size_t best_distance = std::numeric_limits<size_t>::max();
  for (const std::string& k : known) {
    const size_t d = edit_distance(typed, k);
    if (d < best_distance) {
      best_distance = d;
      best = &k;
    }
  }
  if (best == nullptr || best_distance > std::clamp<size_t>(typed.size() / 3, 1, 2)) return {};
  return *best;
}

}  // namespace tracer
