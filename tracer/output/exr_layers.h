// The multi-channel EXR skelray writes: which layers, their channel names and types, the header.
#pragma once

#include <array>
#include <cstddef>
#include <ctime>
#include <string>
#include <utility>
#include <vector>

#include "tracer/kernel/film.h"

namespace tracer {

// The AOV layers an EXR can carry besides RGBA, by the names --aov takes.
extern const std::vector<std::string> kAovNames;

// Parses a comma-separated --aov list ("all" = every layer but "samples"); empty string
// on success, else what was wrong.
std::string parse_aov_list(const std::string& text, std::vector<std::string>& out);

// Whether an EXR compression name is one OpenEXR knows, and whether it is
// lossless (Cryptomatte and the data layers need lossless).
bool is_exr_compression(const std::string& name);
bool is_lossless_exr_compression(const std::string& name);

// What goes into the EXR besides the pixels.
struct ExrOptions {
  bool full_float = false;             // RGBA as float32 (else half)
  std::string compression = "zip";     // OpenEXR compression name (lossless by default)
  std::vector<std::string> aovs = {};  // layers to write (from kAovNames); the film must have AOVs
  std::vector<std::pair<std::string, std::string>> strings = {};
  std::vector<std::pair<std::string, float>> floats = {};
  std::vector<std::pair<std::string, std::array<float, 16>>> matrices = {};  // M44f, as stored
  std::vector<std::string> crypto_names[2] = {};  // every name per Cryptomatte key, for manifests
};

// OpenEXR's capDate ("YYYY:MM:DD HH:MM:SS", local time) and utcOffset
// (seconds; UTC = local + utcOffset) of `now`. Where SOURCE_DATE_EPOCH (the
// reproducible-builds convention) holds a whole number of seconds, that
// time in UTC instead, so a rerun can stamp the same date.
struct ExrDate {
  std::string cap_date;
  float utc_offset = 0;
};
ExrDate exr_date(std::time_t now);

// The names of Cryptomatte layers per key.
constexpr const char* kCryptoLayerNames[2] = {"CryptoJoint", "CryptoLimb"};

}  // namespace tracer
