// Input files opened without blocking: what is not a regular file is refused before a byte is read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "skel/diagnostic.h"

namespace skel {

// A regular file open for reading, closed with the object. Every input
// (text or image) is opened through it, so that a FIFO, a device or a
// folder named as one is refused at once instead of blocking in open() or
// being read forever.
class InputFile {
 public:
  // Opens `path` read-only and non-blocking (a FIFO with no writer opens at
  // once), then checks with fstat on that same descriptor that it is a
  // regular file. Otherwise returns nothing and one error about `path` as a whole
  // in `diag`: "expected a regular file, found a FIFO" (or a character
  // device, a block device, a socket), "expected a file, found a folder",
  // or "cannot open file: <reason>".
  static std::optional<InputFile> open(const std::string& path, Diagnostics& diag);

  InputFile(InputFile&& other) noexcept;
  InputFile& operator=(InputFile&& other) noexcept;
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  ~InputFile();

  // The file's size when it was opened, in bytes.
  uint64_t size() const { return size_; }

  // Reads the rest of the file into `out`; false (and an error about the whole file in
  // `diag`) on a read error or if it holds more than `max_bytes`.
  bool read_all(std::string& out, Diagnostics& diag, size_t max_bytes);

 private:
  InputFile(std::string path, int fd, uint64_t size) : path_(std::move(path)), fd_(fd), size_(size) {}
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

// Reads the whole file at `path` into `out` through InputFile (so a FIFO
// or a device is refused, never waited on); false, with an error about the
// whole file in `diag`, if it cannot or if it holds more than `max_bytes`.
bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag,
                    size_t max_bytes = size_t{1} << 30);

}  // namespace skel
