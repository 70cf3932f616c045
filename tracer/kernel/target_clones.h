// SKELRAY_TARGET_CLONES(...): GCC's target_clones (one build of a function
// per ISA, chosen at load time), left out under ThreadSanitizer.
#pragma once

// The clones are chosen by an ifunc resolver that the dynamic loader runs
// while relocating the program, before the TSan runtime is initialized; an
// instrumented resolver then crashes before main. Under TSan every function
// is built once, for the baseline: the clones compute the same bits
// (-ffp-contract=off, no -ffast-math), so only speed differs.
#if defined(__SANITIZE_THREAD__)
#define SKELRAY_NO_TARGET_CLONES 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SKELRAY_NO_TARGET_CLONES 1
#endif
#endif

#if defined(SKELRAY_NO_TARGET_CLONES)
#define SKELRAY_TARGET_CLONES(...)
#else
#define SKELRAY_TARGET_CLONES(...) __attribute__((target_clones(__VA_ARGS__)))
#endif
