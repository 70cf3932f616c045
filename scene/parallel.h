// scene::parallel_for: tbb::parallel_for over a range, with its hand-offs
// between threads made visible to ThreadSanitizer.
#pragma once

#include <atomic>

#include <tbb/parallel_for.h>

namespace scene {

#if defined(__SANITIZE_THREAD__)
#define SKELRAY_TSAN_HANDOFFS 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SKELRAY_TSAN_HANDOFFS 1
#endif
#endif

#if defined(SKELRAY_TSAN_HANDOFFS)
namespace detail {

// TBB passes a loop's chunks between threads inside libtbb.so.12, which is
// not built with -fsanitize=thread, so TSan sees no order between the
// caller's writes and a worker's reads, between the thread that splits a
// chunk off (copying the body) and the one that runs it, or between a
// worker's last writes and the caller after the loop: it reports races on
// every piece of data a loop shares. Here each of those steps is a release
// or an acquire on one atomic, in instrumented code: the order TBB already
// gives, written where TSan sees it. Only in TSan builds.
inline std::atomic<unsigned> tsan_handoff{0};

inline void handoff_release() { tsan_handoff.fetch_add(1, std::memory_order_release); }
inline void handoff_acquire() { (void)tsan_handoff.load(std::memory_order_acquire); }

template <typename Body>
struct HandoffBody {
  Body body;
  explicit HandoffBody(const Body& b) : body(b) {}
  HandoffBody(const HandoffBody& other) : body(other.body) { handoff_release(); }  // a split: then a spawn
  HandoffBody& operator=(const HandoffBody&) = delete;
  template <typename Range>
  void operator()(const Range& r) const {
    handoff_acquire();
    body(r);
    handoff_release();
  }
};

}  // namespace detail
#endif

// Runs body(sub-range) over `range` in parallel, as tbb::parallel_for does.
template <typename Range, typename Body>
void parallel_for(const Range& range, const Body& body) {
#if defined(SKELRAY_TSAN_HANDOFFS)
  detail::handoff_release();
  tbb::parallel_for(range, detail::HandoffBody<Body>(body));
  detail::handoff_acquire();
#else
  tbb::parallel_for(range, body);
#endif
}

}  // namespace scene
