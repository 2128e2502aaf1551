#include "tiled_ecm/src/memory.h"

#include <atomic>

namespace tecm {
namespace {
std::atomic<ReleaseHook> g_hook{nullptr};
}  // namespace

void set_release_hook(ReleaseHook hook) { g_hook.store(hook); }

void release_free_memory() {
  if (ReleaseHook h = g_hook.load()) h();
}

}  // namespace tecm
