#pragma once
// How the process gets and keeps memory: glibc malloc's treatment of freed memory, and arenas
// for large tables.
#include <atomic>
#include <cstddef>
#include <memory>

namespace fvg {

// Whether a sanitizer's allocator (AddressSanitizer, MemorySanitizer) replaces malloc in this
// build: it ignores malloc's parameters, and it guards each allocation of its own.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitizerAllocator = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
inline constexpr bool kSanitizerAllocator = true;
#else
inline constexpr bool kSanitizerAllocator = false;
#endif
#else
inline constexpr bool kSanitizerAllocator = false;
#endif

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

// Memory for large tables that are built once and then read many times (the hull test's
// per-view fields): one reserved address range handed out by a thread-safe bump allocator.
//  - On Linux the range asks for transparent huge pages (MADV_HUGEPAGE), so a new process
//    faults its tables in 2 MB at a time instead of 4 kB: on the 2-core VM this project is
//    measured on, first touching 32 MB took 30-44 ms that way against 86-112 ms, and the hull
//    test's tables are 15-20 MB for 13 views of 640x480. Where the kernel offers none, the
//    range is ordinary memory; where no range can be reserved (not Linux, strict overcommit)
//    the arena is empty (Capacity() 0) and its users allocate on their own.
//  - An arena whose owners are gone is kept (at most two, each up to kMaxPooledBytes) and handed
//    to the next Acquire that fits, whose tables then land on pages already in memory (as
//    RetainFreedMemory does for malloc): a loop of set-ups faults nothing in after the first.
// Memory is handed out, never given back one piece at a time: the arena is reused whole.
class TableArena {
 public:
  static constexpr std::size_t kAlignment = 64;
  static constexpr std::size_t kMaxPooledBytes = std::size_t{256} << 20;

  // An arena of at least `capacity` bytes (reserved, not touched), empty. Thread-safe.
  static std::shared_ptr<TableArena> Acquire(std::size_t capacity);

  // `bytes` aligned to kAlignment, or nullptr when the rest of the arena is too small (the
  // caller then allocates elsewhere). Thread-safe.
  void* Allocate(std::size_t bytes);
  template <class T>
  T* AllocateArray(std::size_t count) {
    return static_cast<T*>(Allocate(count * sizeof(T)));
  }

  std::size_t Capacity() const { return capacity_; }
  std::size_t Used() const { return used_.load(std::memory_order_relaxed); }
  // Whether the range asked the kernel for huge pages (and it accepted the request).
  bool HugePages() const { return huge_pages_; }

  TableArena(const TableArena&) = delete;
  TableArena& operator=(const TableArena&) = delete;
  ~TableArena();

 private:
  explicit TableArena(std::size_t capacity);
  friend struct TableArenaPool;
  std::byte* base_ = nullptr;  // the mapped range (none: the arena is empty)
  std::size_t capacity_ = 0;
  bool huge_pages_ = false;
  std::atomic<std::size_t> used_{0};
};

}  // namespace fvg
