// scene::parallel_for: tbb::parallel_for over a range, with its hand-offs
// between threads made visible to ThreadSanitizer.
#pragma once

#include <tbb/parallel_for.h>

#if defined(__SANITIZE_THREAD__)
#define SKELRAY_TSAN_HANDOFFS 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SKELRAY_TSAN_HANDOFFS 1
#endif
#endif

#if defined(SKELRAY_TSAN_HANDOFFS)
#include <sanitizer/tsan_interface.h>
#endif

namespace scene {

#if defined(SKELRAY_TSAN_HANDOFFS)
namespace detail {

// TBB passes a loop's chunks between threads inside libtbb.so.12, which is
// not built with -fsanitize=thread, so TSan sees no order between the
// thread that makes a task (the caller, or a worker splitting a range off,
// copying the body) and the thread that runs it, nor between a worker's
// last writes and the caller after the loop: it reports races on every
// piece of data a loop shares. Those two orders, which TBB gives, are told
// to TSan with its annotations (they touch no memory): a body copy
// releases on its own address and whoever runs it acquires there first;
// each chunk releases on the loop's `done` when it ends, and only the
// caller acquires that. No order is made between two chunks, so a race
// between chunks is still reported. Only in TSan builds.
template <typename Body>
struct HandoffBody {
  Body body;
  int* done;
  HandoffBody(const Body& b, int* d) : body(b), done(d) {}
  HandoffBody(const HandoffBody& other) : body(other.body), done(other.done) { __tsan_release(this); }
  HandoffBody& operator=(const HandoffBody&) = delete;
  template <typename Range>
  void operator()(const Range& r) const {
    __tsan_acquire(const_cast<HandoffBody*>(this));
    body(r);
    __tsan_release(done);
  }
};

}  // namespace detail
#endif

// Runs body(sub-range) over `range` in parallel, as tbb::parallel_for does.
template <typename Range, typename Body>
void parallel_for(const Range& range, const Body& body) {
#if defined(SKELRAY_TSAN_HANDOFFS)
  int done = 0;  // only its address is used: the chunks' hand-off to the caller
  tbb::parallel_for(range, detail::HandoffBody<Body>(body, &done));
  __tsan_acquire(&done);
#else
  tbb::parallel_for(range, body);
#endif
}

}  // namespace scene
