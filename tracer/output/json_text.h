// Writing JSON text by hand (info --json, Cryptomatte manifests).
#pragma once

#include <string>

namespace tracer {

// `s` as a quoted JSON string: quotes, backslashes and control bytes escaped;
// other bytes (UTF-8) kept as they are.
std::string json_string(const std::string& s);

}  // namespace tracer
