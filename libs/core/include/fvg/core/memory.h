#pragma once
// How the process's heap treats freed memory (glibc malloc).

namespace fvg {

// Keeps freed memory in the process for the next allocation instead of handing it back to the
// kernel: allocations up to 32 MB come from the heap (not a mapping of their own, unmapped on
// free), and a heap is trimmed only when more than 128 MB at its top are free. The hull test
// allocates and frees some tens of MB per set-up (every view's tables); with glibc's defaults
// each set-up page-faults them in again, which took 3-4x the work itself (fvg-run's set-up
// 56-69 ms against 16-18 ms, pipeline_bench, 13 views 640x480). Called once per process by the
// hull test and the apps; idempotent and thread-safe. FVG_KEEP_MALLOC_DEFAULTS=1 in the
// environment leaves malloc as it is. Without glibc it does nothing. Returns whether the
// settings are in effect (glibc, and not left as they are).
bool RetainFreedMemory();

}  // namespace fvg
