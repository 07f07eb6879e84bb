#include "fvg/core/memory.h"

#include <cstdlib>
#include <cstring>
#include <mutex>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fvg {

void RetainFreedMemory() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* keep = std::getenv("FVG_KEEP_MALLOC_DEFAULTS");
    if (keep && std::strcmp(keep, "0") != 0 && *keep) return;
#if defined(__GLIBC__)
    // Both: either alone left the set-up as slow as the defaults (pipeline_bench).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
#endif
  });
}

}  // namespace fvg
