// "did you mean ...?" for mistyped command-line options and commands.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace tracer {

// The name in `known` closest to `typed` (both without their leading
// dashes), or "" if none is close enough to be what was meant: a unique
// name that `typed` begins, else the nearest by edit distance (insertions,
// deletions, substitutions and swaps of neighbours) when that distance is
// at most a third of `typed`'s length, counted as at least 1 and at most 2.
std::string nearest_name(std::string_view typed, const std::vector<std::string>& known);

// Edit distance between `a` and `b` where a swap of two neighbouring
// characters counts one (optimal string alignment).
size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace tracer
