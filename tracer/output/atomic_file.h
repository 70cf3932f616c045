// Files written whole or not at all, and frames claimed by one process at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace tracer {

// A file being written that appears at its path only once complete. The
// bytes go to a temporary file in the target's folder: an unnamed one
// (O_TMPFILE) where the file system has them, so a killed process leaves
// nothing behind; elsewhere one created exclusively (O_EXCL, O_NOFOLLOW)
// under an unguessable name `.skelray-<16 hex>.tmp`, write-locked while it
// is written so that `remove_stale_temporaries` can tell a dead writer's
// file from a live one's. Every write is checked and the first failure
// kept; `commit` flushes the data to disk (fsync) and renames it over the
// target, so a full disk or a file size limit is an error, never a
// truncated image.
class AtomicFile {
 public:
  // Creates the temporary file beside `target`; `ok()` says whether it could.
  explicit AtomicFile(std::string target);
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  bool ok() const { return error_.empty(); }
  // The first failure ("" while none), naming the target.
  const std::string& error() const { return error_; }
  int fd() const { return fd_; }
  const std::string& target() const { return target_; }

  // Writes `size` bytes at `offset`, all of them or a recorded failure.
  bool write_at(const void* data, size_t size, int64_t offset);
  // Reads up to `size` bytes at `offset` (some writers read back); the count.
  size_t read_at(void* data, size_t size, int64_t offset);
  // The file's size so far.
  int64_t size() const;
  // Records a failure found by whoever writes through this file.
  void fail(const std::string& why);

  // Syncs, closes and renames the file over the target. "" or why not (the
  // temporary file is then already removed and the target left as it was).
  std::string commit();

 private:
  // Closes and removes the temporary file.
  void discard();

  std::string target_;
  std::string temp_path_;  // "" while the file is unnamed (O_TMPFILE)
  int fd_ = -1;
  std::string error_;
  bool committed_ = false;
};

// Writes `bytes` to `target` atomically, as AtomicFile does; "" or why not.
std::string write_file_atomically(const std::string& target, const std::string& bytes);

// Removes temporary files of AtomicFile's pattern from `folder` whose
// writer is gone (no lock held on them) and that were last changed before
// `before` (seconds since the epoch). Returns how many it removed.
int remove_stale_temporaries(const std::string& folder, int64_t before);

// One process's claim on one frame of a sequence, so that several renders
// into one folder (two shells, or the tasks of a farm) share its frames
// instead of each rendering all of them. A claim is a write lock (fcntl)
// on `.skelray-claim-<hash of the frame's name>` beside the frame, holding
// who took it; the kernel drops it when its process ends however it ends,
// so a killed render never leaves a frame claimed.
class FrameClaim {
 public:
  FrameClaim() = default;
  ~FrameClaim() { release(); }
  FrameClaim(const FrameClaim&) = delete;
  FrameClaim& operator=(const FrameClaim&) = delete;

  enum class Result { kClaimed, kHeldElsewhere, kFailed };
  // Tries to claim the frame written to `frame_path`; on kFailed, `why` says why.
  Result claim(const std::string& frame_path, std::string& why);
  // Gives the claim up (the frame is written, or abandoned).
  void release();

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace tracer
