// Memory checkpoints: places in a build where a stage's temporaries have been
// freed and a large allocation follows.  The program (src/cli) installs a hook
// that gives the heap's free memory back to the kernel there (glibc's
// malloc_trim); a library user without one loses nothing.  Without it, an
// allocator that keeps freed memory (the binary's setting, src/cli/memory.h)
// would keep the freed temporaries resident beside the next stage's arrays.
#pragma once

namespace tecm {

using ReleaseHook = void (*)();

/// Installs the hook (nullptr: none).
void set_release_hook(ReleaseHook hook);

/// Calls the hook, if any.
void release_free_memory();

/// This process's peak resident memory so far, and its resident memory now,
/// in MiB (Linux: getrusage and /proc/self/statm; 0 where unknown).
double peak_rss_mib();
double current_rss_mib();

}  // namespace tecm
