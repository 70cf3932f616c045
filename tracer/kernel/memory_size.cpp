// Memory sizes: the physical memory, "512M" read, bytes written for people.
#include "tracer/kernel/memory_size.h"

#include <cstdio>

#include <unistd.h>

#include "skel/text_lexer.h"

namespace tracer {

uint64_t default_max_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return uint64_t{8} << 30;
  return uint64_t(pages) * uint64_t(page) / 4 * 3;
}

bool parse_memory_size(const std::string& text, uint64_t& out) {
  if (text.empty()) return false;
  double scale = 1;
  std::string number = text;
  switch (text.back()) {
    case 'K': case 'k': scale = 1024.0; break;
    case 'M': case 'm': scale = 1024.0 * 1024; break;
    case 'G': case 'g': scale = 1024.0 * 1024 * 1024; break;
    case 'T': case 't': scale = 1024.0 * 1024 * 1024 * 1024; break;
    default: break;
  }
  if (scale != 1) number.pop_back();
  double v;
  if (skel::parse_number(number, v) != skel::NumberParse::kOk || !(v > 0) || v * scale > 1.8e19) return false;
  out = uint64_t(v * scale);
  return out > 0;
}

std::string memory_text(uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " B";
  static const char* const kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = double(bytes) / 1024.0;
  int unit = 0;
  while (v >= 1024.0 && unit < 5) {
    v /= 1024.0;
    ++unit;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 9.95 ? "%.1f %s" : "%.0f %s", v, kUnits[unit]);
  std::string text = buf;
  if (const size_t p = text.find(".0 "); p != std::string::npos) text.erase(p, 2);
  return text;
}

std::string memory_refusal(const std::string& what, uint64_t need, uint64_t max_memory) {
  std::string n = memory_text(need), m = memory_text(max_memory);
  if (n == m) {
    n = std::to_string(need) + " bytes";
    m = std::to_string(max_memory) + " bytes";
  }
  return what + " needs about " + n + ", more than --max-memory " + m;
}

}  // namespace tracer
