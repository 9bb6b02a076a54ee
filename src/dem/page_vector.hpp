#pragma once
// Vectors for the DEM's large arrays that are remade while a run goes on (the neighbour list and
// its histories, a rebuild's per-part arrays, the thread buffers, the reorder's buffers): an
// allocation of at least kPageAllocMin bytes is its own anonymous memory map, given back to the
// system when freed. With malloc alone, a freed large block raises glibc's mmap threshold to its
// size, so that the later, smaller arrays come from the heap (one per thread) and their freed
// space stays resident: a 2-thread run at 200k particles peaked at 694 bytes a particle, 600 with
// the threshold fixed (MALLOC_MMAP_THRESHOLD_=131072).

#include <cstddef>
#include <new>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <sys/mman.h>
#define SCREWFLOW_PAGE_ALLOC 1
#endif

namespace screwflow::dem {

inline constexpr std::size_t kPageAllocMin = std::size_t{1} << 18;  // 256 KiB

template <class T>
struct PageAllocator {
  using value_type = T;
  PageAllocator() = default;
  template <class U>
  PageAllocator(const PageAllocator<U>&) {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    const std::size_t bytes = n * sizeof(T);
#ifdef SCREWFLOW_PAGE_ALLOC
    if (bytes >= kPageAllocMin) {
      void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      return static_cast<T*>(p);
    }
#endif
    return static_cast<T*>(::operator new(bytes));
  }
  void deallocate(T* p, std::size_t n) {
#ifdef SCREWFLOW_PAGE_ALLOC
    if (n * sizeof(T) >= kPageAllocMin) {
      munmap(p, n * sizeof(T));
      return;
    }
#endif
    ::operator delete(p);
  }
  template <class U>
  bool operator==(const PageAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const PageAllocator<U>&) const {
    return false;
  }
};

template <class T>
using PageVector = std::vector<T, PageAllocator<T>>;

}  // namespace screwflow::dem

#undef SCREWFLOW_PAGE_ALLOC
