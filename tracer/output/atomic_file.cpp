// Atomic writes (O_TMPFILE or an O_EXCL random name, then link or rename), frame claims, stale temporaries.
#include "tracer/output/atomic_file.h"

#include <cctype>
#include <cerrno>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tracer/kernel/hash.h"

namespace tracer {
namespace {

constexpr const char* kTempPrefix = ".skelray-";
constexpr const char* kTempSuffix = ".tmp";
constexpr const char* kClaimPrefix = ".skelray-claim-";

std::string errno_text(int err) { return std::strerror(err); }

std::string folder_of(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  return dir.empty() ? std::string(".") : dir.string();
}

// 16 hex digits no other process can predict (the kernel's random source).
std::string random_hex() {
  uint64_t r = 0;
  if (::getrandom(&r, sizeof r, 0) != ssize_t(sizeof r)) {
    // No entropy source: still unique per process and call, and the file is
    // opened with O_EXCL, so a guessed name fails instead of being followed.
    static uint64_t counter = 0;
    r = hash_words(uint32_t(::getpid()), uint32_t(++counter), uint32_t(::time(nullptr)));
    r = (r << 32) ^ uint64_t(::clock());
  }
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(r));
  return hex;
}

// A fresh name of the temporary pattern in folder `dir`.
std::string temp_name(const std::string& dir) {
  return (std::filesystem::path(dir) / (kTempPrefix + random_hex() + kTempSuffix)).string();
}

// A whole-file write lock without waiting; false if another process holds one.
bool lock_whole_file(int fd) {
  struct flock lk {};
  lk.l_type = F_WRLCK;
  lk.l_whence = SEEK_SET;
  return ::fcntl(fd, F_SETLK, &lk) == 0;
}

bool has_temp_pattern(const std::string& name) {
  const size_t prefix = std::strlen(kTempPrefix), suffix = std::strlen(kTempSuffix);
  if (name.size() != prefix + 16 + suffix) return false;
  if (name.compare(0, prefix, kTempPrefix) != 0 || name.compare(name.size() - suffix, suffix, kTempSuffix) != 0)
    return false;
  for (size_t i = prefix; i < prefix + 16; ++i)
    if (!std::isxdigit(static_cast<unsigned char>(name[i]))) return false;
  return true;
}

}  // namespace

AtomicFile::AtomicFile(std::string target) : target_(std::move(target)) {
  const std::string dir = folder_of(target_);
#ifdef O_TMPFILE
  fd_ = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0666);
  if (fd_ >= 0) return;
#endif
  // No unnamed files here (NFS, some FUSE file systems): a named one, made
  // exclusively so a planted file or link is never written through.
  for (int attempt = 0; attempt < 16 && fd_ < 0; ++attempt) {
    temp_path_ = temp_name(dir);
    fd_ = ::open(temp_path_.c_str(), O_CREAT | O_EXCL | O_RDWR | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno != EEXIST) break;
  }
  if (fd_ < 0) {
    error_ = "cannot create a temporary file in '" + dir + "' for '" + target_ + "': " + errno_text(errno);
    temp_path_.clear();
    return;
  }
  lock_whole_file(fd_);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_path_.empty()) ::unlink(temp_path_.c_str());
  temp_path_.clear();
}

void AtomicFile::fail(const std::string& why) {
  if (error_.empty()) error_ = "cannot write '" + target_ + "': " + why;
}

bool AtomicFile::write_at(const void* data, size_t size, int64_t offset) {
  if (fd_ < 0 || !ok()) return false;
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::pwrite(fd_, p, size, off_t(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      fail(n < 0 ? errno_text(errno) : "no space written");
      return false;
    }
    p += n;
    size -= size_t(n);
    offset += n;
  }
  return true;
}

size_t AtomicFile::read_at(void* data, size_t size, int64_t offset) {
  if (fd_ < 0) return 0;
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(fd_, static_cast<char*>(data) + done, size - done, off_t(offset) + off_t(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += size_t(n);
  }
  return done;
}

int64_t AtomicFile::size() const {
  struct stat st {};
  return fd_ >= 0 && ::fstat(fd_, &st) == 0 ? int64_t(st.st_size) : 0;
}

std::string AtomicFile::commit() {
  if (!ok()) {
    discard();
    return error_;
  }
  // Data first: on file systems that allocate late (ext4, XFS, NFS) a full
  // disk shows only here, and a rename before the data is durable could
  // leave an empty file after a crash.
  if (::fsync(fd_) != 0) fail(errno_text(errno));
  if (ok() && temp_path_.empty()) {
    // Give the unnamed file a name of the temporary pattern, then rename it
    // over the target (linkat cannot replace an existing file).
    const std::string proc = "/proc/self/fd/" + std::to_string(fd_);
    for (int attempt = 0; attempt < 16; ++attempt) {
      const std::string name = temp_name(folder_of(target_));
      if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0) {
        temp_path_ = name;
        break;
      }
      if (errno != EEXIST) {
        fail("cannot name the finished file: " + errno_text(errno));
        break;
      }
    }
    if (ok() && temp_path_.empty()) fail("cannot name the finished file");
  }
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(errno_text(errno));
  if (ok() && ::rename(temp_path_.c_str(), target_.c_str()) != 0)
    error_ = "cannot rename the finished file to '" + target_ + "': " + errno_text(errno);
  if (!ok()) {
    // Removed now, not when this object goes, so that a failed commit
    // leaves nothing behind however long its caller keeps the object.
    discard();
    return error_;
  }
  committed_ = true;
  return {};
}

std::string write_file_atomically(const std::string& target, const std::string& bytes) {
  AtomicFile file(target);
  if (!file.ok()) return file.error();
  file.write_at(bytes.data(), bytes.size(), 0);
  return file.commit();
}

int remove_stale_temporaries(const std::string& folder, int64_t before) {
  int removed = 0;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(folder.empty() ? "." : folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!has_temp_pattern(name)) continue;
    const std::string path = it->path().string();
    const int fd = ::open(path.c_str(), O_RDWR | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) continue;
    struct stat st {};
    // A live writer holds the lock; a file changed since the run began may
    // belong to a writer that has not taken it yet.
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && int64_t(st.st_mtime) < before && lock_whole_file(fd) &&
        ::unlink(path.c_str()) == 0)
      ++removed;
    ::close(fd);
  }
  return removed;
}

FrameClaim::Result FrameClaim::claim(const std::string& frame_path, std::string& why) {
  release();
  const std::string name = std::filesystem::path(frame_path).filename().string();
  char hex[20];
  // 64 bits of the name, so claims of names up to NAME_MAX stay short.
  std::snprintf(hex, sizeof hex, "%08x%08x", unsigned(murmur3_32(name, 0)), unsigned(murmur3_32(name, 1)));
  const std::string path = (std::filesystem::path(folder_of(frame_path)) / (kClaimPrefix + std::string(hex))).string();
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
    if (fd < 0) {
      why = "cannot claim '" + frame_path + "' with '" + path + "': " + errno_text(errno);
      return Result::kFailed;
    }
    if (!lock_whole_file(fd)) {
      const int err = errno;
      ::close(fd);
      if (err == EAGAIN || err == EACCES) return Result::kHeldElsewhere;
      why = "cannot lock '" + path + "': " + errno_text(err);
      return Result::kFailed;
    }
    // The holder before us may have removed the file after we opened it:
    // a lock on a file no longer at the path claims nothing.
    struct stat held {}, now {};
    if (::fstat(fd, &held) != 0 || ::stat(path.c_str(), &now) != 0 || held.st_ino != now.st_ino ||
        held.st_dev != now.st_dev) {
      ::close(fd);
      continue;
    }
    char host[256] = "";
    ::gethostname(host, sizeof host - 1);
    const std::string who = std::string(host) + " " + std::to_string(::getpid()) + " " + name + "\n";
    if (::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, who.data(), who.size(), 0);
    path_ = path;
    fd_ = fd;
    return Result::kClaimed;
  }
  why = "cannot claim '" + frame_path + "': its claim file keeps changing";
  return Result::kFailed;
}

void FrameClaim::release() {
  if (fd_ < 0) return;
  // Remove while still holding the lock, so nobody locks a file that is
  // about to go (they check the path still names what they locked).
  ::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
  path_.clear();
}

}  // namespace tracer
