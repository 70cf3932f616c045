// The EXR layers: AOV names, their channels, and the lossless compressions.
#include "tracer/output/exr_layers.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <type_traits>
#include <sstream>


#include "tracer/output/cryptomatte.h"

namespace tracer {

const std::vector<std::string> kAovNames = {"Z",      "N",       "P",           "albedo",     "AO",
                                            "shadow", "jointId", "CryptoJoint", "CryptoLimb", "samples"};

std::string parse_aov_list(const std::string& text, std::vector<std::string>& out) {
  out.clear();
  std::stringstream ss(text);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name == "all") {
      // Every compositing layer; "samples" (a render statistic) only when named.
      for (const std::string& n : kAovNames)
        if (n != "samples" && std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
      continue;
    }
    if (name == "none" || name.empty()) continue;
    if (std::find(kAovNames.begin(), kAovNames.end(), name) == kAovNames.end()) {
      std::string known;
      for (const std::string& n : kAovNames) known += (known.empty() ? "" : ", ") + n;
      return "--aov expects a comma-separated list of " + known + " (or all, none), found '" + name + "'";
    }
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  return {};
}

bool is_exr_compression(const std::string& name) {
  const std::string base = name.substr(0, name.find(':'));  // "dwaa:45" carries a level
  for (const char* n : {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab", "htj2k"})
    if (base == n) return true;
  return false;
}

bool is_lossless_exr_compression(const std::string& name) {
  return name == "none" || name == "rle" || name == "zips" || name == "zip" || name == "piz";
}

ExrDate exr_date(std::time_t now) {
  std::tm tm{};
  ExrDate d;
  const char* env = std::getenv("SOURCE_DATE_EPOCH");
  char* end = nullptr;
  const long long fixed = env ? std::strtoll(env, &end, 10) : 0;
  if (env && *env && end && *end == '\0') {
    const std::time_t t = static_cast<std::time_t>(fixed);
    gmtime_r(&t, &tm);
  } else {
    localtime_r(&now, &tm);
    d.utc_offset = float(-tm.tm_gmtoff);
  }
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &tm);
  d.cap_date = buf;
  return d;
}

}  // namespace tracer
