// Allocator settings for big builds.  glibc returns every large block to the
// kernel on free and page-faults it in again on the next allocation; a build
// allocates and frees arrays of hundreds of MB in turn, so on virtual machines
// those faults cost more than the work (measured: city 1M segments, 29.5 s ->
// 24.6 s wall, system time 6.0 s -> 3.9 s).  Keeping freed memory in the heap
// does not raise the peak, which is what limits a build.
#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace tecm::cli {

inline void tune_allocator() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 1 << 30);  // large blocks come from the heap...
  mallopt(M_TRIM_THRESHOLD, -1);       // ...and stay there when freed
  mallopt(M_TOP_PAD, 256 << 20);
#endif
}

/// Gives the free memory inside the heap back to the kernel.  Called between
/// build stages: each stage's temporaries (normalization's, the tiles', the
/// merge's) are freed by then, and keeping them resident would add them to
/// the next stage's peak.  Within a stage, freed blocks are reused as above.
inline void trim_heap() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace tecm::cli
