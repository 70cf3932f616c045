// Input files opened without blocking, and whole text files read through them.
#include "skel/input_file.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace skel {
namespace {

// What a file of mode `mode` is, for "expected a regular file, found ...".
const char* file_kind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "something that is not a file";
}

}  // namespace

std::optional<InputFile> InputFile::open(const std::string& path, Diagnostics& diag) {
  // O_NONBLOCK: opening a FIFO would otherwise wait for a writer; O_NOCTTY:
  // a terminal named as input must not become the controlling one.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int e = errno;
    // A socket cannot be opened at all (ENXIO): say what it is.
    struct stat st{};
    if (e == ENXIO && ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode)) {
      diag.error(path, kWholeFile, "expected a regular file, found a socket");
    } else {
      diag.error(path, kWholeFile, std::string("cannot open file: ") + std::strerror(e));
    }
    return std::nullopt;
  }
  struct stat st{};
  if (::fstat(fd, &st) != 0) {
    diag.error(path, kWholeFile, std::string("cannot open file: ") + std::strerror(errno));
    ::close(fd);
    return std::nullopt;
  }
  if (!S_ISREG(st.st_mode)) {
    diag.error(path, kWholeFile,
               S_ISDIR(st.st_mode) ? std::string("expected a file, found a folder")
                                   : std::string("expected a regular file, found ") + file_kind(st.st_mode));
    ::close(fd);
    return std::nullopt;
  }
  return InputFile(path, fd, uint64_t(st.st_size));
}

InputFile::InputFile(InputFile&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)), size_(other.size_) {}

InputFile& InputFile::operator=(InputFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
  }
  return *this;
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool InputFile::read_all(std::string& out, Diagnostics& diag, size_t max_bytes) {
  auto too_large = [&](uint64_t found) {
    diag.error(path_, kWholeFile, "expected a file of at most " + std::to_string(max_bytes >> 20) + " MiB, found " +
                                  std::to_string(found >> 20) + " MiB");
    return false;
  };
  if (size_ > max_bytes) return too_large(size_);
  // The size is where reading starts, not a promise: a file that grows (or
  // one in /proc that reports 0) is read to its end, bounded by max_bytes.
  out.assign(size_t(size_), '\0');
  size_t have = 0;
  while (true) {
    ssize_t n;
    if (have < out.size()) {
      n = ::read(fd_, out.data() + have, out.size() - have);
    } else {
      // Past the size fstat gave: small reads, so that the usual end of
      // file costs no larger buffer.
      char more[4096];
      n = ::read(fd_, more, sizeof more);
      if (n > 0) {
        if (have + size_t(n) > max_bytes) return too_large(uint64_t(have) + uint64_t(n));
        out.append(more, size_t(n));
      }
    }
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      diag.error(path_, kWholeFile, std::string("cannot read file: ") + std::strerror(errno));
      return false;
    }
    have += size_t(n);
  }
  out.resize(have);
  return true;
}

bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag, size_t max_bytes) {
  std::optional<InputFile> file = InputFile::open(path, diag);
  return file && file->read_all(out, diag, max_bytes);
}

}  // namespace skel
