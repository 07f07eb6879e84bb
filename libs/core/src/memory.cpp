#include "fvg/core/memory.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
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

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
}  // namespace

TableArena::TableArena(std::size_t capacity) {
  capacity_ = (std::max(capacity, std::size_t{1}) + kHugePage - 1) / kHugePage * kHugePage;
#if defined(__linux__)
  // Reserved with one huge page of slack so that the range can start on a 2 MB boundary (a
  // huge page needs an aligned 2 MB within the mapping). MAP_NORESERVE: only what is touched
  // counts.
  void* p = mmap(nullptr, capacity_ + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE,
                 -1, 0);
  if (p != MAP_FAILED) {
    auto* raw = static_cast<std::byte*>(p);
    const auto address = reinterpret_cast<std::uintptr_t>(raw);
    base_ = raw + ((kHugePage - address % kHugePage) % kHugePage);
    // The slack beyond the aligned range is given back.
    const std::size_t head = static_cast<std::size_t>(base_ - raw);
    if (head > 0) munmap(raw, head);
    munmap(base_ + capacity_, kHugePage - head);
#if defined(MADV_HUGEPAGE)
    huge_pages_ = madvise(base_, capacity_, MADV_HUGEPAGE) == 0;
#endif
    return;
  }
#endif
  // No reserved range (not Linux, or the mapping was refused, e.g. under strict overcommit):
  // an empty arena, whose users allocate on their own.
  capacity_ = 0;
}

TableArena::~TableArena() {
#if defined(__linux__)
  if (base_) munmap(base_, capacity_);
#endif
}

void* TableArena::Allocate(std::size_t bytes) {
  const std::size_t size = (std::max(bytes, std::size_t{1}) + kAlignment - 1) / kAlignment * kAlignment;
  std::size_t offset = used_.load(std::memory_order_relaxed);
  do {
    if (size > capacity_ - offset) return nullptr;
  } while (!used_.compare_exchange_weak(offset, offset + size, std::memory_order_relaxed));
  return base_ + offset;
}

// Arenas whose owners are gone, for the next Acquire (never destroyed: an arena released
// during static destruction still finds it).
struct TableArenaPool {
  std::mutex mutex;
  std::vector<std::unique_ptr<TableArena>> idle;
  static constexpr std::size_t kMaxIdle = 2;

  static TableArenaPool& Get() {
    static auto* pool = new TableArenaPool;
    return *pool;
  }
  std::unique_ptr<TableArena> Take(std::size_t capacity) {
    const std::lock_guard<std::mutex> lock(mutex);
    auto best = idle.end();
    for (auto it = idle.begin(); it != idle.end(); ++it)
      if ((*it)->capacity_ >= capacity && (best == idle.end() || (*it)->capacity_ < (*best)->capacity_)) best = it;
    if (best == idle.end()) return nullptr;
    std::unique_ptr<TableArena> arena = std::move(*best);
    idle.erase(best);
    arena->used_.store(0, std::memory_order_relaxed);
    return arena;
  }
  void Give(TableArena* arena) {
    std::unique_ptr<TableArena> owned(arena);
    if (owned->capacity_ == 0 || owned->capacity_ > TableArena::kMaxPooledBytes) return;
    const std::lock_guard<std::mutex> lock(mutex);
    if (idle.size() >= kMaxIdle) {
      // The smallest goes: the larger one serves more requests.
      auto smallest = std::min_element(idle.begin(), idle.end(),
                                       [](const auto& a, const auto& b) { return a->capacity_ < b->capacity_; });
      if ((*smallest)->capacity_ >= owned->capacity_) return;
      *smallest = std::move(owned);
      return;
    }
    idle.push_back(std::move(owned));
  }
};

std::shared_ptr<TableArena> TableArena::Acquire(std::size_t capacity) {
  TableArenaPool& pool = TableArenaPool::Get();
  std::unique_ptr<TableArena> arena = pool.Take(capacity);
  if (!arena) arena.reset(new TableArena(capacity));
  return std::shared_ptr<TableArena>(arena.release(), [](TableArena* a) { TableArenaPool::Get().Give(a); });
}

}  // namespace fvg
