#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace ella {

/// For processes that build and drop large buffers every frame (the agent, the simulator, the
/// memory server): glibc by default maps large blocks afresh and returns the top of the heap to
/// the system on free, so every frame page-faults its buffers in again (a fifth of a community
/// run's CPU was that). Keeping up to 256 MiB of freed memory for reuse avoids it. These
/// processes link jemalloc where it is installed, which keeps freed pages itself; the settings
/// then only apply to builds on glibc's allocator (the sanitizer builds, machines without it).
inline void KeepFreedMemoryForReuse() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace ella
