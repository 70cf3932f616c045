// Reads .skel text into its parse tree.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "skel/diagnostic.h"
#include "skel/skel_file.h"

namespace skel {

// Parses .skel text (see SKEL_FORMAT.md) without recursion, so nesting depth
// is bounded only by memory. Recoverable oddities (unknown keywords, repeated
// keywords) are warnings in `diag`; anything unreadable is an error in `diag`
// that says what was expected and what was found, and the result is empty.
std::optional<SkelFile> parse_skel(std::string_view text, const std::string& path, Diagnostics& diag);

// Reads the file at `path` and parses it (parse_text_file), recording the
// FNV-1a 64 of the bytes read; an unreadable file is an error about the
// whole file (kWholeFile).
std::optional<SkelFile> parse_skel_file(const std::string& path, Diagnostics& diag);

}  // namespace skel
