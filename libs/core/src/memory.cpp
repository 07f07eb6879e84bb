#include "fvg/core/memory.h"

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fvg {

bool RetainFreedMemory() {
  static const bool applied = [] {
    const char* keep = std::getenv("FVG_KEEP_MALLOC_DEFAULTS");
    if (keep && *keep && std::strcmp(keep, "0") != 0) return false;
#if defined(__GLIBC__)
    // Both: either alone left the set-up as slow as the defaults (pipeline_bench).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    return true;
#else
    return false;
#endif
  }();
  return applied;
}

}  // namespace fvg
