// Reads .skel text into its parse tree.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "skel/diagnostic.h"
#include "skel/fnv1a.h"
#include "skel/skel_file.h"

namespace skel {

// Parses .skel text (see SKEL_FORMAT.md) without recursion, so nesting depth
// is bounded only by memory. Recoverable oddities (unknown keywords, repeated
// keywords) are warnings in `diag`; anything unreadable is an error in `diag`
// that says what was expected and what was found, and the result is empty.
std::optional<SkelFile> parse_skel(std::string_view text, const std::string& path, Diagnostics& diag);

// Reads the file at `path` and parses it, recording the FNV-1a 64 of the
// bytes read; an unreadable file is an error about the whole file (kWholeFile).
std::optional<SkelFile> parse_skel_file(const std::string& path, Diagnostics& diag);

// Reads a whole file into `out` through skel::InputFile (so a FIFO or a
// device is refused, never waited on); false (and an error about the whole file in `diag`)
// if it cannot, or if it is larger than `max_bytes`.
bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag,
                    size_t max_bytes = size_t{1} << 30);

// The shape every text loader shares: reads `path`, parses the text with
// `parse(text, path, diag)` (which returns a std::optional), turns warnings
// into errors when `strict`, and returns nothing if any error was reported.
// The result's `source_hash` is the FNV-1a 64 of the bytes parsed.
template <typename Parse>
auto load_text_file(const std::string& path, bool strict, Diagnostics& diag, Parse parse)
    -> decltype(parse(std::string_view{}, path, diag)) {
  std::string text;
  decltype(parse(std::string_view{}, path, diag)) result;
  if (read_text_file(path, text, diag)) result = parse(text, path, diag);
  if (result) result->source_hash = fnv1a64(text);
  if (strict && !diag.warnings.empty()) diag.promote_warnings();
  if (!diag.ok()) return std::nullopt;
  return result;
}

}  // namespace skel
