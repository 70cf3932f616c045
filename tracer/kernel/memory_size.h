// Memory sizes: the default --max-memory, reading "512M", and sizes and refusals for people.
#pragma once

#include <cstdint>
#include <string>

namespace tracer {

// The default --max-memory: three quarters of the physical memory.
uint64_t default_max_memory();

// Parses "512M", "8G", "1.5G", "1000000" (bytes); false if not a positive size.
bool parse_memory_size(const std::string& text, uint64_t& out);

// `bytes` for people: "512 B", "48 KiB", "1.5 MiB", "8 GiB" (one decimal
// under 10, else whole units).
std::string memory_text(uint64_t bytes);

// "WHAT needs about NEED, more than --max-memory MAX": the refusal of a job
// too large, with exact byte counts where the rounded sizes would read alike.
std::string memory_refusal(const std::string& what, uint64_t need, uint64_t max_memory);

}  // namespace tracer
