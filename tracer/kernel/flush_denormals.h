// FlushDenormals: flush-to-zero and denormals-are-zero on this thread for the life of the object.
#pragma once

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#endif

namespace tracer {

// Embree asks it of every thread that calls it (denormals make its
// traversal slow), and the render's tiles and the denoiser's rows run
// under it on whichever thread, so tiny values round alike everywhere and
// the pixels do not depend on the schedule. The thread's previous mode
// comes back after.
struct FlushDenormals {
#if defined(__SSE__) || defined(__x86_64__)
  FlushDenormals() : saved(_mm_getcsr()) { _mm_setcsr(saved | kFlushToZero | kDenormalsAreZero); }
  ~FlushDenormals() { _mm_setcsr(saved); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;
  static constexpr unsigned kFlushToZero = 0x8000, kDenormalsAreZero = 0x0040;
  unsigned saved;
#endif
};

}  // namespace tracer
