#include "tiled_ecm/src/memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace tecm {
namespace {
std::atomic<ReleaseHook> g_hook{nullptr};
}  // namespace

void set_release_hook(ReleaseHook hook) { g_hook.store(hook); }

void release_free_memory() {
  if (ReleaseHook h = g_hook.load()) h();
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double current_rss_mib() {
  long pages = 0, resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

}  // namespace tecm
